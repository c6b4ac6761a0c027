"""The main job end to end: ``make demo`` as a new lab member runs it (its defaults: two of each primitive,
seed 7), and with another demonstrator seed (``DEMO_SEED``; ``benchmarks/bench_demo.py`` runs seeds 1 to 5)."""
import os
import re
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
PRIMITIVES = ('lift', 'push', 'sweep', 'grasp')


def make_demo(seed=None):
    """``make demo`` (``DEMO_SEED=seed make demo``), nothing else of the caller's demo settings passed on."""
    env = {name: value for name, value in os.environ.items() if not name.startswith('DEMO_')}
    if seed is not None:
        env['DEMO_SEED'] = str(seed)
    return subprocess.run(['make', '-s', '-C', ROOT, 'demo'], capture_output=True, text=True, timeout=900, env=env)


def check_demo(result, count=2):
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    out = result.stdout
    assert f'the scripted demonstrator ({count} of each primitive)' in out
    for primitive in PRIMITIVES:
        assert f'  {primitive:<10}' in out
    assert f'of {4 * count} classified as performed' in out
    with open(os.path.join(ROOT, 'data', 'default_demonstrations.csv'), 'rb') as handle:
        stored = sum(1 for _ in handle)
    assert f'{stored} -> {stored + 1} lines' in out
    assert 'Classified again with k = 1: nudge' in out
    assert 'Live recognition while the demonstrator performs a chain' in out
    assert 'Final partition: ' in out and 'Performed (on the times above' in out
    # the last step: each primitive performed back from wherever the demonstrator left the arm, and named as
    # asked (a primitive that does not fit from there is performed after a move to where it does)
    for primitive in PRIMITIVES:
        line = next((line for line in out.splitlines() if line.startswith(f'{primitive:<10} performed')), '')
        assert f'(recognized {primitive})' in line, out[-3000:]
    assert 'everything stopped' in out
    # Nothing of this demo is left (other tests may run launches of their own meanwhile).
    port = re.search(r'ROS master on port (\d+)', out).group(1)
    leftovers = subprocess.run(['pgrep', '-f', f'roslaunch -p {port} '], capture_output=True, text=True)
    assert leftovers.stdout.strip() == ''
    # nor any node or master it started (each is given a log under the demo's directory;
    # once a simulated arm stuck in its shutdown outlived the launch)
    work = os.path.dirname(re.search(r"the launch's log: (\S+)", out).group(1))
    nodes = subprocess.run(['pgrep', '-af', f'__log:={work}/log/'], capture_output=True, text=True)
    assert nodes.stdout.strip() == '', nodes.stdout
    return out


def test_make_demo_with_its_defaults_classifies_learns_a_correction_and_performs_each_primitive(ros_workspace):
    check_demo(make_demo())


@pytest.mark.parametrize('seed', [3])
def test_make_demo_with_another_demonstrator_seed(ros_workspace, seed):
    check_demo(make_demo(seed))
