"""Safety across two computers: after a network outage, nothing the operator no longer means runs.

Two network namespaces stand for the robot's computer (master, mico_sim,
command_guard) and the operator's laptop (xbox_teleop and the pad), each
with its own ROS_IP. The sequence (``outage.run_outage``): the stick held,
the link cut, the stick released and the fingers and home asked for during
the outage, the link back, weak at first. Without the guard the same
sequence moved the tool by 0.28-0.29 m after the link returned, opened the
fingers and homed the arm, seconds after the operator had let go
(``benchmarks/bench_guard.py`` prints it beside the guarded runs).
"""
import pytest

import two_hosts
from outage import run_cut, run_outage

REASON = two_hosts.unavailable()
FRESH_DELAY = 2.0  # s: a guard that held fresh input back after an outage would take longer


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
@pytest.mark.parametrize('driver', ['jaco', 'kinova'])
def test_after_an_outage_only_fresh_input_moves_the_arm(ros_workspace, tmp_path, driver):
    with two_hosts.TwoHosts() as hosts:
        figures = run_outage(hosts, driver, logs=str(tmp_path))
    logs = f'(node logs in {tmp_path})'
    print(driver, figures)
    # the stick drove the arm before the cut: the link and the guard pass fresh commands
    assert figures['travel_before_cut'] > 0.1, (figures, logs)
    # the link down, the stick still held: the guard's timeout stopped the arm
    assert figures['travel_during_outage'] < 0.003, (figures, logs)
    # after the link is back, with the stick released: still, and the late finger goal not run
    assert figures['travel_after_restore'] < 0.003, (figures, logs)
    assert figures['late_moving_commands'] == 0, (figures, logs)
    assert figures['fingers_before_fresh'] == pytest.approx(figures['fingers_at_cut'], abs=50), \
        (figures, logs)
    # fresh input moves the arm again at once, and a fresh D-pad up opens the fingers: within
    # 0.5 s on an idle machine (0.23-0.26 s, benchmarks/bench_guard.py), 2 s under make test's load
    assert figures['fresh_delay'] <= FRESH_DELAY, (figures, logs)
    assert figures['fresh_travel'] > 0.02, (figures, logs)
    assert abs(figures['fingers_at_end'] - figures['fingers_at_cut']) > 3000, (figures, logs)


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
def test_a_cut_link_with_the_stick_held_stops_the_arm_without_a_guard(ros_workspace, tmp_path):
    """No command_guard: nothing more reaches the driver, whose own timeout (0.25 s) stops it."""
    with two_hosts.TwoHosts() as hosts:
        figures = run_cut(hosts, 'jaco', logs=str(tmp_path))
    print(figures)
    assert figures['travel_before_cut'] > 0.05, (figures, tmp_path)
    assert 0.0 <= figures['delivery_median'] < 1.0, (figures, tmp_path)  # stamped when sent
    assert figures['commands_after_cut'] == 0, (figures, tmp_path)
    assert figures['travel_during_outage'] < 0.003, (figures, tmp_path)
