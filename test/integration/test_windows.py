"""What a person sees: RViz for each driver generation, and the PyBullet window, on a virtual screen.

The launches run as the docs give them (``sim.launch driver:=... rviz:=true``,
``sim.launch gui:=true``), with live recognition beside RViz so that every
display of the configuration has its topic. Then screenshots are taken until
they show, or a minute passes: in RViz, the arm's dark links standing up
(an unknown fixed frame draws them white, in a heap), the scene's red
blocks and brown table (markers are not drawn without their frame), the
driver's tool pose (a magenta arrow), and no error or warning status in the
Displays panel; in the PyBullet window, the arm, the table and the blocks
large enough to see. Screenshots stay in the test's tmp_path.
"""
import os
import signal
import subprocess
import time

import pytest

from lfd_actions.arm.rviz_config import displayed_topics
from rosmaster import PrivateMaster
from xscreen import Screen, extent, near, need_tools, wait_for

LOOK_FOR = 90.0  # s: RViz and the simulator start within this on a busy machine
# RViz's colours here: the arm's carbon links lit, the blocks' red, the table's brown, the status
# colours of an error (text and icon) and of a warning.
ERROR_RED, WARNING_ORANGE = (192, 32, 32), (192, 128, 0)


def start(master, screen, log, *arguments):
    return subprocess.Popen(['roslaunch', 'lfd_actions', *arguments], env=screen.env(master.env),
                            stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def stop(*processes):
    for process in processes:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGINT)
    for process in processes:
        try:
            process.wait(30)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()


def published(master):
    result = subprocess.run(['rostopic', 'list', '-p'], env=master.env, capture_output=True, text=True)
    return set(result.stdout.split())


def rviz_problems(pixels):
    """'' if the screenshot shows the arm, its tool pose and the scene with no bad status, else what is missing."""
    view, panel = pixels[62:690, 360:1185], pixels[85:400, 0:340]
    arm = (view.max(axis=2) <= 42) & (view.min(axis=2) >= 15) & (view[..., 2] >= view[..., 0])
    blocks = (view[..., 0] >= 100) & (view[..., 1] <= 60) & (view[..., 2] <= 60)
    table = (view[..., 0] - view[..., 2] >= 25) & (view[..., 0] > view[..., 1]) & (view[..., 1] > view[..., 2]) \
        & (view[..., 0] >= 55) & ~blocks
    tool = (view[..., 0] >= 150) & (view[..., 2] >= 150) & (view[..., 1] <= 90)
    problems = []
    if arm.sum() < 3000 or extent(arm) < 150:
        problems.append(f'the arm ({arm.sum()} dark pixels over {extent(arm)} rows)')
    if blocks.sum() < 300:
        problems.append(f'the blocks ({blocks.sum()} red pixels)')
    if table.sum() < 20000:
        problems.append(f'the table ({table.sum()} brown pixels)')
    if tool.sum() < 40:
        problems.append(f'the tool pose ({tool.sum()} magenta pixels)')
    errors, warnings = near(panel, ERROR_RED, 16).sum(), near(panel, WARNING_ORANGE, 20).sum()
    if errors >= 60 or warnings >= 20:
        problems.append(f'a clean status ({errors} error-red, {warnings} warning-orange pixels in Displays)')
    return ', '.join(problems)


@pytest.mark.parametrize('driver', ['jaco', 'kinova'])
def test_rviz_shows_the_arm_its_tool_pose_and_the_scene(ros_workspace, tmp_path, driver):
    need_tools('rviz')
    screen, master = Screen(), PrivateMaster()
    log = open(tmp_path / 'launch.log', 'w')
    launches = []
    try:
        launches.append(start(master, screen, log, 'sim.launch', f'driver:={driver}', 'rviz:=true'))
        launches.append(start(master, screen, log, 'recognize_live.launch', f'driver:={driver}'))
        wanted = {topic for _, topic in displayed_topics(driver)}
        missing = wait_for(lambda: ', '.join(sorted(wanted - published(master))), LOOK_FOR)
        assert not missing, f'displayed but not published: {missing} (log {log.name})'
        shot = tmp_path / f'rviz_{driver}.png'
        problem = wait_for(lambda: rviz_problems(screen.shot(shot)), LOOK_FOR)
        assert not problem, f'RViz ({driver}) does not show {problem}: look at {shot}'
    finally:
        stop(*launches)
        log.close()
        master.stop()
        screen.close()


def window_processes(master):
    """Window processes (python -m lfd_actions.arm.window) that talk to this master."""
    found = []
    for pid in filter(str.isdigit, os.listdir('/proc')):
        try:
            with open(f'/proc/{pid}/cmdline', 'rb') as handle:
                command = handle.read().split(b'\0')
            with open(f'/proc/{pid}/environ', 'rb') as handle:
                environment = handle.read().split(b'\0')
        except OSError:
            continue
        if b'lfd_actions.arm.window' in command and \
                f'ROS_MASTER_URI={master.env["ROS_MASTER_URI"]}'.encode() in environment:
            found.append(int(pid))
    return found


def window_problems(pixels):
    window = pixels[0:768, 0:1024]
    arm = window.max(axis=2) <= 60
    blocks = (window[..., 0] >= 150) & (window[..., 1] <= 80) & (window[..., 2] <= 80)
    table = (window[..., 0] - window[..., 2] >= 40) & (window[..., 0] > window[..., 1]) \
        & (window[..., 1] > window[..., 2]) & ~blocks
    problems = []
    if arm.sum() < 20000 or extent(arm) < 250:
        problems.append(f'the arm large ({arm.sum()} dark pixels over {extent(arm)} rows)')
    if blocks.sum() < 500:
        problems.append(f'the blocks ({blocks.sum()} red pixels)')
    if table.sum() < 50000:
        problems.append(f'the table ({table.sum()} brown pixels)')
    return ', '.join(problems)


def test_the_pybullet_window_shows_the_workspace_and_ends_with_the_simulator(ros_workspace, tmp_path):
    need_tools()
    screen, master = Screen(), PrivateMaster()
    log = open(tmp_path / 'launch.log', 'w')
    launch = None
    try:
        launch = start(master, screen, log, 'sim.launch', 'gui:=true')
        ready = subprocess.run(['rostopic', 'echo', '-n', '1', '/mico_arm_driver/out/tool_position'],
                               env=master.env, capture_output=True, timeout=LOOK_FOR)
        assert ready.returncode == 0, f'no tool pose with the window open (log {log.name})'
        shot = tmp_path / 'pybullet.png'
        problem = wait_for(lambda: window_problems(screen.shot(shot)), LOOK_FOR)
        assert not problem, f'the PyBullet window does not show {problem}: look at {shot}'
        assert len(window_processes(master)) == 1
    finally:
        if launch is not None:
            stop(launch)
        log.close()
    try:
        deadline = time.monotonic() + 10
        while window_processes(master) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert window_processes(master) == [], 'the window outlived its simulator'
    finally:
        master.stop()
        screen.close()


def test_no_display_is_said_and_the_simulation_goes_on(ros_workspace):
    """gui:=true where there is no screen: the window's process ends at once, and says why."""
    from lfd_actions.arm.scene import Scene
    from lfd_actions.arm.window import Window
    urdf = os.path.join(os.path.dirname(__file__), '..', '..', 'urdf', 'mico.urdf')
    saved = os.environ.pop('DISPLAY', None)
    try:
        window = Window(urdf, Scene(), 0, ['block_1', 'block_2', 'bowl'])
        window.process.wait(60)
        assert not window.alive and 'could not open' in window.why_gone() and 'no display' in window.why_gone()
        window.show([0.0] * 8, {n: ((0, 0, 0), (0, 0, 0, 1)) for n in ('block_1', 'block_2', 'bowl')})
        window.close()
    finally:
        if saved is not None:
            os.environ['DISPLAY'] = saved
