"""The package from its catkin install space, as the robot's computer is deployed (docs/install.md).

The checkout is copied into a new catkin workspace, with the driver message
stand-ins linked beside it where the real packages are missing (as
docs/install.md says), and built with ``catkin_make install`` in an
environment with no ROS workspace in it (messages for Python only,
``ROS_LANG_DISABLE``, as docs/install.md offers). Then everything runs in the
environment that ``install/setup.bash`` alone gives: no devel space, no
checkout on any path, ``LFD_ACTIONS_ROOT`` unset, working directory outside
the checkout. The interpreter is the one ``make build`` configured catkin with
(the venv's, holding numba and pybullet as pip would on the robot's computer).

The workspace is built once per ``make test`` run: the first pytest worker to
need it builds it while the others wait on a lock, and all use the same one.
"""
import fcntl
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time

import pytest
from rosmaster import free_port

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))
PYTHON = sys.executable
DRIVER_MESSAGES = ('jaco_msgs', 'kinova_msgs')
OTHER_MESSAGE_LANGUAGES = 'gencpp:geneus:genlisp:gennodejs'


def _modules_in_checkout():
    """Every module of src/lfd_actions, by its dotted name."""
    found = []
    source = os.path.join(ROOT, 'src')
    for folder, folders, files in os.walk(os.path.join(source, 'lfd_actions')):
        folders[:] = [name for name in folders if name != '__pycache__']
        package = os.path.relpath(folder, source).replace(os.sep, '.')
        for name in files:
            if name.endswith('.py'):
                found.append(package if name == '__init__.py' else f'{package}.{name[:-3]}')
    return sorted(found)


def _bare_environment(**extra):
    """What a fresh login on the robot's computer has, with the interpreter's venv on PATH."""
    keep = {name: os.environ[name] for name in ('HOME', 'USER', 'LOGNAME', 'XDG_CACHE_HOME', 'NUMBA_CACHE_DIR')
            if name in os.environ}
    return dict(keep, LANG='C.UTF-8', PATH=f'{os.path.dirname(PYTHON)}:/usr/bin:/bin', **extra)


def _build(workspace):
    """A new workspace holding a copy of the checkout; catkin_make install. Returns a summary."""
    source = os.path.join(workspace, 'src')
    package = os.path.join(source, 'lfd_actions')
    os.makedirs(package)
    ignore = shutil.ignore_patterns('__pycache__', '*.pyc')
    for name in sorted(os.listdir(ROOT)):
        path = os.path.join(ROOT, name)
        if name.startswith('.'):
            continue  # .git, .venv, .ws, .build: not part of a user's package
        if os.path.isdir(path):
            shutil.copytree(path, os.path.join(package, name), symlinks=True, ignore=ignore)
        else:
            shutil.copy2(path, package)
    environment = _bare_environment()
    for name in DRIVER_MESSAGES:
        if subprocess.run(['rospack', 'find', name], env=environment, capture_output=True).returncode != 0:
            os.symlink(os.path.join('lfd_actions', 'compat', name), os.path.join(source, name))
    started, before = time.monotonic(), resource.getrusage(resource.RUSAGE_CHILDREN)
    # Python messages only, all the package uses: half the build's CPU (docs/install.md)
    result = subprocess.run(['catkin_make', 'install', f'-DPYTHON_EXECUTABLE={PYTHON}', '-j2'],
                            cwd=workspace, env=dict(environment, ROS_LANG_DISABLE=OTHER_MESSAGE_LANGUAGES),
                            capture_output=True, text=True, timeout=900)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {'ok': result.returncode == 0, 'log': (result.stdout + result.stderr)[-4000:],
            'wall_s': round(time.monotonic() - started, 1),
            'cpu_s': round(after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime, 1)}


@pytest.fixture(scope='session')
def install_space(ros_workspace, tmp_path_factory):
    """(workspace, the environment install/setup.bash gives), built once for all workers."""
    shared = tmp_path_factory.getbasetemp()
    if os.environ.get('PYTEST_XDIST_WORKER'):
        shared = shared.parent  # the run's directory, common to its workers
    workspace = str(shared / 'install_space_ws')
    with open(str(shared / 'install_space.lock'), 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        summary_path = os.path.join(str(shared), 'install_space.json')
        if not os.path.exists(summary_path):
            try:
                summary = _build(workspace)
            except Exception as error:  # the other workers must not build again
                summary = {'ok': False, 'log': repr(error)}
            with open(summary_path + '.part', 'w') as handle:
                json.dump(summary, handle)
            os.replace(summary_path + '.part', summary_path)
        with open(summary_path) as handle:
            summary = json.load(handle)
    if not summary['ok']:
        pytest.fail('catkin_make install failed:\n' + summary['log'])
    print(f"install space built in {summary['wall_s']} s ({summary['cpu_s']} s of CPU)")
    sourced = subprocess.run(['bash', '-c', 'set --; source install/setup.bash && env -0'], cwd=workspace,
                             env=_bare_environment(), capture_output=True, check=True).stdout
    environment = dict(entry.split('=', 1) for entry in sourced.decode().split('\0') if '=' in entry)
    return workspace, environment


def run(install_space, *command, timeout=300, **kwargs):
    workspace, environment = install_space
    home = os.path.join(workspace, 'run')
    os.makedirs(home, exist_ok=True)
    return subprocess.run(list(command), cwd=home, env=dict(environment, **kwargs.pop('env', {})),
                          capture_output=True, text=True, timeout=timeout, **kwargs)


def test_nothing_points_back_at_the_checkout_or_the_build(install_space):
    workspace, environment = install_space
    assert 'LFD_ACTIONS_ROOT' not in environment
    for variable in ('PATH', 'PYTHONPATH', 'ROS_PACKAGE_PATH', 'CMAKE_PREFIX_PATH', 'LD_LIBRARY_PATH'):
        for entry in filter(None, environment.get(variable, '').split(':')):
            assert not entry.startswith(os.path.join(workspace, 'src')), (variable, entry)
            assert not entry.startswith(os.path.join(workspace, 'devel')), (variable, entry)
            assert entry == os.path.dirname(PYTHON) or not entry.startswith(ROOT + os.sep), (variable, entry)
    found = run(install_space, 'python', '-c', 'import sys, lfd_actions; print(lfd_actions.__file__); '
                'print("\\n".join(sys.path))')
    assert found.returncode == 0, found.stderr
    where, *path = found.stdout.splitlines()
    assert where == os.path.join(workspace, 'install', 'lib', 'python3', 'dist-packages', 'lfd_actions',
                                 '__init__.py')
    venv = os.path.dirname(os.path.dirname(PYTHON))
    assert [entry for entry in path if entry.startswith(ROOT) and not entry.startswith(venv + os.sep)] == []
    # no installed file names the checkout or the workspace's sources, build or devel space
    # (only a shebang may name the configured interpreter; byte code, which keeps the name of
    # the file it was compiled from for tracebacks, is not read)
    places = [ROOT + os.sep] + [os.path.join(workspace, name) for name in ('src', 'build', 'devel')]
    places = re.compile('|'.join(re.escape(place) for place in places))
    for folder, folders, files in os.walk(os.path.join(workspace, 'install')):
        folders[:] = [name for name in folders if name != '__pycache__']
        for name in files:
            path = os.path.join(folder, name)
            assert not os.path.islink(path), path
            with open(path, 'rb') as handle:
                text = handle.read().decode('utf-8', 'replace')
            for match in places.finditer(text):
                line = text[text.rfind('\n', 0, match.start()) + 1:text.find('\n', match.start())]
                assert line == f'#!{PYTHON}', (path, line)


def test_every_program_launch_file_and_data_file_is_installed(install_space):
    workspace, _ = install_space
    for folder, destination in (('scripts', 'lib'), ('launch', 'share'), ('config', 'share'), ('urdf', 'share'),
                                ('data', 'share'), ('msg', 'share'), ('srv', 'share'), ('action', 'share')):
        top = os.path.join(ROOT, folder)
        names = sorted(os.path.relpath(os.path.join(where, name), top)
                       for where, _, files in os.walk(top) for name in files)
        assert names, folder
        for name in names:
            installed = os.path.join(workspace, 'install', destination, 'lfd_actions',
                                     '' if folder == 'scripts' else folder, name)
            assert os.path.isfile(installed), installed
            if folder == 'scripts':
                assert os.access(installed, os.X_OK), installed
    assert run(install_space, 'rosrun', 'lfd_actions', 'capture_all.sh', '--help').returncode == 0


def test_every_module_imports_from_the_install_space(install_space):
    workspace, _ = install_space
    expected = _modules_in_checkout()
    script = ('import importlib, json, pkgutil, sys, lfd_actions\n'
              'names = set(json.loads(sys.argv[1])) | {"lfd_actions"} | {m.name for m in '
              'pkgutil.walk_packages(lfd_actions.__path__, "lfd_actions.")}\n'
              'places, failed = {}, {}\n'
              'for name in sorted(names):\n'
              '    try:\n'
              '        places[name] = importlib.import_module(name).__file__\n'
              '    except Exception as error:\n'
              '        failed[name] = repr(error)\n'
              'print(json.dumps({"places": places, "failed": failed}))\n')
    result = run(install_space, 'python', '-c', script, json.dumps(expected))
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout.splitlines()[-1])
    assert report['failed'] == {}
    installed = os.path.join(workspace, 'install', 'lib', 'python3', 'dist-packages') + os.sep
    assert set(expected) <= set(report['places'])
    assert {name: place for name, place in report['places'].items() if not place.startswith(installed)} == {}
    # the generated messages, services and actions are modules of the package too
    assert {'lfd_actions.msg', 'lfd_actions.srv'} <= set(report['places'])


def test_every_launch_file_resolves(install_space):
    names = sorted(name for name in os.listdir(os.path.join(ROOT, 'launch')) if name.endswith('.launch'))
    # What roslaunch --nodes and roslaunch-check do for each installed launch file, in one
    # process (one roslaunch each cost about 2 s of CPU): every $(find), $(arg), include and
    # node's package and executable resolves.
    check = run(install_space, 'python', '-c', 'import glob, json, os, rospkg, roslaunch.config, roslaunch.node_args, '
                'roslaunch.rlutil, roslaunch.xmlloader\n'
                'share = rospkg.RosPack().get_path("lfd_actions")\n'
                'report = {}\n'
                'for path in sorted(glob.glob(share + "/launch/*.launch")):\n'
                '    try:\n'
                '        loader = roslaunch.xmlloader.XmlLoader(resolve_anon=False)\n'
                '        config = roslaunch.config.load_config_default([path], None, loader=loader, verbose=False, '
                'assign_machines=False)\n'
                '        nodes = roslaunch.node_args.get_node_list(config)\n'
                '    except Exception as error:\n'
                '        nodes = repr(error)\n'
                '    report[os.path.basename(path)] = [nodes, roslaunch.rlutil.check_roslaunch(path)]\n'
                'print(json.dumps(report))\n')
    assert check.returncode == 0, check.stderr
    report = json.loads(check.stdout.splitlines()[-1])
    assert sorted(report) == names
    for name, (nodes, problem) in report.items():
        assert isinstance(nodes, list) and nodes, (name, nodes)
        assert problem is None, (name, problem)


def test_classify_action_cross_validates_the_installed_default_dataset(install_space):
    workspace, _ = install_space
    found = run(install_space, 'rospack', 'find', 'lfd_actions')
    assert found.stdout.strip() == os.path.join(workspace, 'install', 'share', 'lfd_actions')
    dataset = os.path.join(found.stdout.strip(), 'data', 'default_demonstrations.csv')
    result = run(install_space, 'rosrun', 'lfd_actions', 'classify_action', '-d', dataset, '--cross-validate',
                 '--json')
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    with open(os.path.join(ROOT, 'data', 'default_demonstrations.csv'), 'rb') as handle:
        assert report['total'] == sum(1 for _ in handle)
    assert report['accuracy'] > 0.9


def test_the_demo_runs_on_the_simulator(install_space, tmp_path):
    """make demo's main part: demo.launch, demo_report, then perform, all from the install space.

    What the nodes do is make demo's test's (test_make_demo.py, from the checkout); here it is
    that they run from the install space, so two primitives (a move and the fingers) and the
    simulation at twice real time: at make demo's four times, on a machine as busy as make test
    makes it, the demonstrator fell behind and made each demonstration again until the report
    gave up (CI, stop 35).
    """
    workspace, _ = install_space
    share = os.path.join(workspace, 'install', 'share', 'lfd_actions')
    shutil.copy(os.path.join(share, 'data', 'default_demonstrations.csv'), str(tmp_path / 'dataset.csv'))
    port = free_port()
    log_dir = str(tmp_path / 'log')
    ros = {'ROS_MASTER_URI': f'http://localhost:{port}', 'ROS_LOG_DIR': log_dir, 'ROS_HOME': str(tmp_path)}
    _, environment = install_space
    with open(str(tmp_path / 'launch.log'), 'w') as launch_log:
        launch = subprocess.Popen(['roslaunch', '-p', str(port), 'lfd_actions', 'demo.launch',
                                   f'dataset:={tmp_path}/dataset.csv', f'performed:={tmp_path}/performed.csv',
                                   'count:=1', 'primitives:=lift,grasp', 'real_time_factor:=2.0',
                                   'end_with_demonstrator:=false'],
                                  cwd=str(tmp_path), env=dict(environment, **ros), stdout=launch_log,
                                  stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 300  # a busy machine is slow, never wrong: a hang catcher
        while run(install_space, 'rostopic', 'list', env=ros, timeout=120).returncode != 0:
            assert launch.poll() is None and time.monotonic() < deadline, (tmp_path / 'launch.log').read_text()
            time.sleep(0.3)
        report = run(install_space, 'rosrun', 'lfd_actions', 'demo_report', f'_performed:={tmp_path}/performed.csv',
                     f'_dataset:={tmp_path}/dataset.csv', '_expected:=2', '_timeout:=300.0',
                     '__name:=demo_report', env=ros, timeout=900)
        assert report.returncode == 0, report.stdout[-3000:] + report.stderr[-3000:]
        assert '2 of 2 classified as performed' in report.stdout
        assert 'Classified again with k = 1: nudge' in report.stdout
        performed = run(install_space, 'rosrun', 'lfd_actions', 'perform', 'lift', 'grasp',
                        '--require-recognized', '--timeout', '60', env=ros)
        assert performed.returncode == 0, performed.stdout + performed.stderr
        for primitive in ('lift', 'grasp'):
            assert f'(recognized {primitive})' in performed.stdout, performed.stdout
    finally:
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
            try:
                launch.wait(20)
            except subprocess.TimeoutExpired:
                os.killpg(launch.pid, signal.SIGKILL)
                launch.wait()
        # roslaunch gives each node a session of its own: what it left is found by its log directory
        left = subprocess.run(['pgrep', '-f', f'__log:={log_dir}/'], capture_output=True, text=True).stdout.split()
        for pid in left:
            try:
                os.kill(int(pid), signal.SIGKILL)
            except ProcessLookupError:
                pass
    assert left == [], 'nodes outlived the launch'
    # and roslaunch started every node of the package from the install space
    started = {}
    for folder, _, names in os.walk(log_dir):
        for name in (name for name in names if name.startswith('roslaunch-')):
            with open(os.path.join(folder, name)) as handle:
                started.update(re.findall(r"process\[(\w+)-\d+\]: start w/ args \[\['([^']+)'", handle.read()))
    assert set(started) >= {'mico_arm_driver', 'classify_action', 'demonstrator', 'perform_action'}, started
    executables = os.path.join(workspace, 'install', 'lib', 'lfd_actions') + os.sep
    assert {node: path for node, path in started.items()
            if node != 'rosout' and not path.startswith(executables)} == {}
