"""The README's "A session in the lab", run as written against the simulator.

The commands between ``<!-- walkthrough -->`` and ``<!-- /walkthrough -->`` (the
```` ```bash ```` blocks there, one command a line, ``#`` lines skipped) run in
their order, each with ``bash -c``, against a private ROS master and with a
fresh ``HOME``: a ``roslaunch`` line is started in the background (its own
terminal in the README) and must still be running at the end; every other line
runs to completion and must exit 0. Before a command the test waits, as a
person waits for a terminal to come up, for what the command uses: the service
of ``rosservice call``, a subscriber on the topic of ``rostopic pub`` (``pad``
waits for its listeners itself). No sleeps.

Then the answers must make sense: no service answers ``success: False``; the
classifier names a demonstration as it was saved; a confirmation adds one line
to the classifier's dataset file; ``classify_action -g`` gets every labelled
recording's sequence right, a group recording among them; the recorder's file
holds what was saved, and the hand rose in each demonstration with a lift.
"""
import os
import re
import shlex
import signal
import subprocess
import time

import pytest
import yaml

from lfd_actions.dataset import read_dataset
from rosmaster import PrivateMaster

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
README = os.path.join(ROOT, 'README.md')
BLOCK = re.compile(r'<!-- walkthrough -->\n(.*?)<!-- /walkthrough -->', re.S)
FENCE = re.compile(r'^```bash\n(.*?)^```', re.S | re.M)
# A busy machine is slow, never wrong: generous bounds that only catch a hang.
WAIT = 120.0
COMMAND_TIMEOUT = 180.0
GROUP_COMMAND = r'classify_action .*-g\b'
RISE = 0.1  # m: 3 s of LT lifts the simulated hand about 0.33 m
GROUP_LINE = re.compile(r'^(\S+):(\d+): (\S*) +\(true (\S+): (ok|BAD)\)', re.M)


def walkthrough_commands(text):
    """The walkthrough's command lines, in order (a trailing backslash continues a line)."""
    found = BLOCK.findall(text)
    assert len(found) == 1, 'README needs exactly one <!-- walkthrough --> ... <!-- /walkthrough -->'
    commands = []
    for block in FENCE.findall(found[0]):
        for line in block.replace('\\\n', ' ').splitlines():
            line = line.strip()
            if line and not line.startswith('#'):
                commands.append(line)
    return commands


def test_the_walkthrough_has_the_steps_of_a_session():
    with open(README) as handle:
        commands = walkthrough_commands(handle.read())
    joined = '\n'.join(commands)
    for step in ('roslaunch lfd_actions sim.launch', 'roslaunch lfd_actions teleop.launch',
                 'roslaunch lfd_actions record.launch', 'rosrun lfd_actions pad', 'classify_action -d'):
        assert step in joined, f'the walkthrough lacks {step!r}'
    services = {service_of(command) for command in commands}
    assert {'/record_demonstration/start', '/record_demonstration/stop',
            '/record_demonstration/save', '/classify_action', '/confirm_action'} <= services
    assert any(re.search(GROUP_COMMAND, command) for command in commands)


def service_of(command):
    return words_after(shlex.split(command), 'rosservice', 'call', ())


def words_after(tokens, program, subcommand, options_with_value):
    """The first argument after ``program subcommand`` that is not an option."""
    for index in range(len(tokens) - 1):
        if tokens[index] == program and tokens[index + 1] == subcommand:
            rest = iter(tokens[index + 2:])
            for token in rest:
                if token in options_with_value:
                    next(rest, None)
                elif not token.startswith('-'):
                    return token
    return None


class Session:
    """The terminals of the walkthrough: background launches and foreground commands."""

    def __init__(self, master, home, logs):
        import rosgraph
        self.master = master
        self.graph = rosgraph.Master('/readme_walkthrough', master_uri=master.env['ROS_MASTER_URI'])
        self.env = dict(master.env, HOME=home)
        # The compiled kernels stay where make build put them, not in the fresh HOME.
        self.env.setdefault('XDG_CACHE_HOME', os.path.join(os.path.expanduser('~'), '.cache'))
        self.home, self.logs = home, logs
        self.launches = []
        self.transcript = []

    def wait_for(self, what, ready):
        deadline = time.monotonic() + WAIT
        while not ready():
            if time.monotonic() > deadline:
                raise AssertionError(f'{what} did not appear within {WAIT:.0f} s\n' + self.tails())
            self.check_launches()
            time.sleep(0.2)

    def has_service(self, name):
        _, _, services = self.graph.getSystemState()
        return any(service == name for service, _ in services)

    def has_subscriber(self, topic):
        _, subscribers, _ = self.graph.getSystemState()
        return any(name == topic and nodes for name, nodes in subscribers)

    def check_launches(self):
        for command, process, _ in self.launches:
            assert process.poll() is None, f'{command!r} ended ({process.returncode})\n' + self.tails()

    def pace(self):
        """What the simulator said of its pace (it warns when it falls behind the wall clock)."""
        said = []
        for folder, _, names in os.walk(os.path.join(self.home, '.ros', 'log')):
            for name in sorted(names):
                if name.endswith('.log'):
                    with open(os.path.join(folder, name), errors='replace') as handle:
                        said += [line.strip() for line in handle if 'real time' in line]
        return '\n'.join(said) or 'the simulator never said it fell behind real time'

    def tails(self):
        text = []
        for command, _, log in self.launches:
            with open(log, errors='replace') as handle:
                text.append(f'--- {command}\n' + handle.read()[-3000:])
        return '\n'.join(text)

    def background(self, command):
        log = os.path.join(self.logs, f'launch{len(self.launches) + 1}.log')
        with open(log, 'w') as output:
            process = subprocess.Popen(['bash', '-c', command], env=self.env, cwd=self.home,
                                       stdout=output, stderr=subprocess.STDOUT,
                                       stdin=subprocess.DEVNULL, start_new_session=True)
        self.launches.append((command, process, log))

    def run(self, command):
        tokens = shlex.split(command)
        service = service_of(command)
        topic = words_after(tokens, 'rostopic', 'pub', ('-r', '--rate', '-f', '--file'))
        if service:
            self.wait_for(f'the service {service}', lambda: self.has_service(service))
        if topic:
            self.wait_for(f'a subscriber on {topic}', lambda: self.has_subscriber(topic))
        result = subprocess.run(['bash', '-c', command], env=self.env, cwd=self.home,
                                capture_output=True, text=True, timeout=COMMAND_TIMEOUT,
                                stdin=subprocess.DEVNULL)
        self.transcript.append(f'$ {command}\n{result.stdout}{result.stderr}')
        assert result.returncode == 0, (f'{command!r} exited {result.returncode}:\n'
                                        f'{result.stdout}{result.stderr}\n' + self.tails())
        return result.stdout

    def stop(self):
        # Ctrl-C in each terminal, last one first, as a person ends the session.
        for _, process, _ in reversed(self.launches):
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
        for _, process, _ in self.launches:
            try:
                process.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
        # A node that outlived a killed launch (each runs in a session of its
        # own) is found by its log, under this session's home.
        subprocess.run(['pkill', '-KILL', '-f', f'__log:={self.home}/.ros/log/'], check=False)


def line_count(path):
    with open(path, 'rb') as handle:
        return sum(1 for _ in handle)


def test_the_walkthrough_runs_against_the_simulator(ros_workspace, tmp_path):
    with open(README) as handle:
        commands = walkthrough_commands(handle.read())
    home = tmp_path / 'home'
    home.mkdir()
    master = PrivateMaster()
    session = Session(master, str(home), str(tmp_path))
    saved, classified, checked_groups = [], None, False
    started = time.monotonic()
    try:
        for command in commands:
            if command.startswith('roslaunch '):
                session.background(command)
                continue
            dataset, service = None, service_of(command)
            if service == '/confirm_action':
                # The classifier's own dataset file, as its node was given it.
                dataset = session.graph.getParam('/classify_action/dataset')
                lines_before = line_count(dataset)
            output = session.run(command)
            if service:
                answer = yaml.safe_load(output)
                assert answer.get('success', True) is True, f'{command!r} answered:\n{output}'
            if service == '/record_demonstration/save':
                saved.append((answer['path'], yaml.safe_load(shlex.split(command)[-1])['label']))
            elif service == '/classify_action':
                assert saved, 'the walkthrough classifies before saving anything'
                assert answer['label'] == saved[-1][1], f'{saved[-1][1]} classified as:\n{output}'
                assert answer['confidence'] > 0.5 and answer['id'] > 0
                classified = answer
            elif dataset is not None:
                assert classified, 'the walkthrough confirms before classifying'
                assert answer['id'] == classified['id']
                assert answer['dataset_size'] == classified['dataset_size'] + 1
                assert line_count(dataset) == lines_before + 1, f'{dataset} did not grow by one line'
            elif re.search(GROUP_COMMAND, command):
                found = GROUP_LINE.findall(output)
                assert found, f'no segmented recording in:\n{output}'
                # The pad plays in wall-clock seconds: a simulator far behind the wall
                # clock shortens the rest between the grasp's closing and the lift.
                assert all(verdict == 'ok' for *_, verdict in found), output + session.pace()
                assert any('|' in true for _, _, _, true, _ in found), output
                checked_groups = True
        session.check_launches()
    finally:
        session.stop()
        master.stop()
        with open(tmp_path / 'transcript.txt', 'w') as handle:
            handle.write('\n'.join(session.transcript))
    print(f'walkthrough: {len(commands)} commands in {time.monotonic() - started:.1f} s')
    assert checked_groups, 'the walkthrough never ran classify_action -g'
    assert saved, 'the walkthrough saved no demonstration'
    path = saved[0][0]
    assert all(p == path for p, _ in saved)
    with open(path) as handle:
        labels = [line.rstrip('\n').rsplit(',', 1)[-1] for line in handle]
    assert labels == [label for _, label in saved]
    # "hold LT for 3 s (the hand rises)": each held trigger reached the arm (on a
    # busy machine, rostopic pub's holds once delivered nothing: it waits 5 s at most).
    for demo in read_dataset(path):
        if 'lift' in demo.label.split('|'):
            rise = demo.tool_positions[-1, 2] - demo.tool_positions[0, 2]
            assert rise > RISE, f'the {demo.label} demonstration rose {rise:.3f} m, not over {RISE} m'


@pytest.mark.parametrize('command, program, subcommand, expected', [
    ('rosservice call /a/b "{}"', 'rosservice', 'call', '/a/b'),
    ('rosservice call --wait /a "{}"', 'rosservice', 'call', '/a'),
    ("printf '%.0s{}\\n---\\n' {1..60} | rostopic pub -r 20 /joy sensor_msgs/Joy", 'rostopic', 'pub', '/joy'),
    ("rostopic pub -1 /joy sensor_msgs/Joy '{}'", 'rostopic', 'pub', '/joy'),
    ('rostopic echo -n 1 /x', 'rostopic', 'pub', None),
])
def test_what_a_command_waits_for(command, program, subcommand, expected):
    options = ('-r', '--rate', '-f', '--file') if program == 'rostopic' else ()
    assert words_after(shlex.split(command), program, subcommand, options) == expected
