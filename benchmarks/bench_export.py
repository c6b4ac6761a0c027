#!/usr/bin/env python3
"""export_dataset: how long 100 demonstrations take, and LeRobot's own reader on what it writes.

Timing: ``rosrun lfd_actions export_dataset FILE --format lerobot -o DIR``
on 100 demonstrations (the first 100 of the real files, where present; else
100 stand-ins), a fresh process each time, timed from outside (wall and
CPU), beside LeRobot's own writer (``lerobot_reader.py write``: create,
add_frame, save_episode) on the same frames, the two taking turns for
``--repeats`` rounds. The target: under 10 s.

Reader check: four exports, each loaded by ``LeRobotDataset`` (lerobot
0.4.4 in .venv-lerobot, offline, video through PyAV) and every frame
compared with what it must hold, worked out from the sources by the plain
references of the tests (``export_reference``, ``capture_bags``), not by
the exporter: the real files (103 demonstrations), the real group
recordings with ``--segment`` (each frame's subtask against the
segmentation computed here), a capture_all.sh bag of the simulated arm
driven meanwhile (action: the commands), and a bag with capture_all's
topics and a camera (the video, pixel for pixel).

Usage: ./env.sh python benchmarks/bench_export.py [--output results.json] [--repeats 3]
(make bench installs .venv-lerobot first; LEROBOT_VENV names another.)
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import resource
import signal
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, '..'))
sys.path[:0] = [os.path.join(ROOT, 'test', 'unit'), os.path.join(ROOT, 'test', 'integration')]
REAL_DATA = os.environ.get('LFD_REAL_DATA', os.path.join(ROOT, '..', 'shared', 'data', 'real'))
READER = os.path.join(os.environ.get('LEROBOT_VENV', os.path.join(ROOT, '.venv-lerobot')), 'bin', 'python')
LABELLED = ('test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv')
GROUPS = 'actions_group_test.csv'
TARGET = 10.0  # s for 100 demonstrations
# The state's differences, worked out by other arithmetic (rotation matrices): equal within this
# (relative and absolute, in float32); everything copied from a source must be equal exactly.
ACTION_TOLERANCE = 2e-6


def run(command, **kwargs):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, **kwargs)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f'{" ".join(command[:3])} failed: {done.stderr.strip()[-500:]}')
    return done, wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def export(*arguments):
    return run(['rosrun', 'lfd_actions', 'export_dataset', *arguments])


def hundred(directory):
    """A dataset file of 100 demonstrations: the real ones where present, else stand-ins."""
    from lfd_actions.classify.synthetic import make_dataset
    from lfd_actions.dataset import read_dataset, write_dataset
    if os.path.exists(os.path.join(REAL_DATA, LABELLED[0])):
        demos = [d for name in LABELLED for d in read_dataset(os.path.join(REAL_DATA, name))][:100]
        kind = 'the first 100 real demonstrations'
    else:
        demos, kind = make_dataset(25, seed=0), '100 stand-ins (no real data here)'
    path = os.path.join(directory, 'hundred.csv')
    write_dataset(path, demos)
    return path, kind, sum(len(d) for d in demos)


def timing(directory, repeats):
    source, kind, samples = hundred(directory)
    ours, peer = [], []
    for round_ in range(repeats):
        out = os.path.join(directory, f'timed{round_}')
        done, wall, cpu = export(source, '--format', 'lerobot', '-o', out)
        ours.append((wall, cpu))
        if os.path.exists(READER):
            done, wall, cpu = run([READER, os.path.join(HERE, 'lerobot_reader.py'), 'write', out,
                                   os.path.join(directory, f'peer{round_}')])
            peer.append((wall, cpu, json.loads(done.stdout.strip().splitlines()[-1])['seconds']))
    frames = json.load(open(os.path.join(directory, 'timed0', 'meta', 'info.json')))['total_frames']
    result = {'source': kind, 'samples': samples, 'frames': frames,
              'export_wall': statistics.median(w for w, _ in ours), 'export_cpu': statistics.median(c for _, c in ours),
              'export_walls': [round(w, 3) for w, _ in ours], 'target': TARGET}
    if peer:
        result.update({'lerobot_writer_wall': statistics.median(w for w, _, _ in peer),
                       'lerobot_writer_inside': statistics.median(s for _, _, s in peer)})
    return result


def expected_file(directory, name, index, state, action, episode, task, subtask=None, images=None, fps=40,
                  tolerance=0.0):
    arrays = {'action_tolerance': np.array(tolerance), 'sample_index': np.concatenate(index),
              'state': np.concatenate(state), 'action': np.concatenate(action),
              'episode_index': np.concatenate([np.full(len(i), e) for i, e in zip(index, episode)]),
              'timestamp': np.concatenate([np.arange(len(i)) / fps for i in index]).astype(np.float32),
              'task': np.array([t for i, t in zip(index, task) for _ in i])}
    if subtask is not None:
        arrays['subtask'] = np.array([s for part in subtask for s in part])
    for key, frames in (images or {}).items():
        arrays['image.' + key] = frames
    path = os.path.join(directory, name + '.npz')
    np.savez(path, **arrays)
    return path


def check(directory, name, out, expected):
    done, wall, _ = run([READER, os.path.join(HERE, 'lerobot_reader.py'), 'check', out, expected],
                        env=dict(os.environ, HF_HUB_OFFLINE='1'))
    result = json.loads(done.stdout.strip().splitlines()[-1])
    result.update({'source': name, 'process_wall': round(wall, 2)})
    return result


def real_files(directory):
    from export_reference import expected_episode
    from lfd_actions.dataset import read_dataset
    paths = [os.path.join(REAL_DATA, n) for n in LABELLED]
    out = os.path.join(directory, 'real')
    export(*paths, '--format', 'lerobot', '-o', out)
    demos = [d for p in paths for d in read_dataset(p)]
    parts = [expected_episode(d.samples, 40) for d in demos]
    expected = expected_file(directory, 'real', [p[0] for p in parts], [p[1] for p in parts], [p[2] for p in parts],
                             range(len(demos)), [d.label for d in demos], tolerance=ACTION_TOLERANCE)
    return check(directory, 'the real files (5, labelled)', out, expected)


def real_groups(directory):
    from export_reference import expected_episode
    from lfd_actions.classify.classifier import KNeighborsDTW
    from lfd_actions.dataset import read_dataset
    from lfd_actions.segment.segmentation import segment_and_classify
    primitives = [os.path.join(REAL_DATA, n) for n in LABELLED]
    out = os.path.join(directory, 'groups')
    task = 'primitives in a row'
    export(os.path.join(REAL_DATA, GROUPS), '--format', 'lerobot', '-o', out, '--task', task, '--segment',
           *[a for p in primitives for a in ('-d', p)])
    classifier = KNeighborsDTW().fit([d for p in primitives for d in read_dataset(p) if d.label])
    demos = read_dataset(os.path.join(REAL_DATA, GROUPS)).demonstrations
    parts = [expected_episode(d.samples, 40) for d in demos]
    subtasks = []
    for demo, (index, _, _) in zip(demos, parts):
        segments = segment_and_classify(classifier, demo)
        subtasks.append([next((s.label for s in segments if s.start <= j < s.end), 'at rest') for j in index])
    expected = expected_file(directory, 'groups', [p[0] for p in parts], [p[1] for p in parts],
                             [p[2] for p in parts], range(len(demos)), [task] * len(demos), subtasks,
                             tolerance=ACTION_TOLERANCE)
    return check(directory, 'the real group recordings (--segment)', out, expected)


def simulator_capture(directory):
    """capture_all.sh on the simulated arm while it is driven up and its fingers closed."""
    from capture_bags import expected_capture
    from rosmaster import PrivateMaster
    master = PrivateMaster()
    processes = []
    try:
        processes.append(master.start('roslaunch', 'lfd_actions', 'sim.launch', 'robot_state_publisher:=false',
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        subprocess.run(['rostopic', 'echo', '-n', '1', '/joint_states'], env=master.env, timeout=120,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        bags = os.path.join(directory, 'captures')
        capture = master.start('rosrun', 'lfd_actions', 'capture_all.sh', '--no-camera', '-o', bags,
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        processes.append(capture)
        deadline = time.monotonic() + 30
        while not glob.glob(os.path.join(bags, '*.active')) and time.monotonic() < deadline:
            time.sleep(0.2)
        time.sleep(1.0)
        drive = master.start('rostopic', 'pub', '-r', '40', '/mico_arm_driver/in/cartesian_velocity',
                             'geometry_msgs/TwistStamped', '{header: {stamp: now}, twist: {linear: {z: 0.03}}}',
                             stdout=subprocess.DEVNULL)
        time.sleep(1.0)
        subprocess.run(['rostopic', 'pub', '-1', '/mico_arm_driver/fingers/finger_positions/goal',
                        'jaco_msgs/SetFingersPositionActionGoal', '{goal: {fingers: {finger1: 3600, finger2: 3600}}}'],
                       env=master.env, timeout=30, stdout=subprocess.DEVNULL)
        time.sleep(1.0)
        os.killpg(drive.pid, signal.SIGINT)
        drive.wait(10)
        time.sleep(1.0)
        os.killpg(capture.pid, signal.SIGINT)
        capture.communicate(timeout=60)
    finally:
        for process in processes:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGINT)
                process.wait(30)
        master.stop()
    bag = glob.glob(os.path.join(bags, 'capture_*.bag'))[0]
    out = os.path.join(directory, 'capture')
    export(bag, '--format', 'lerobot', '-o', out, '--task', 'lift')
    index, state, action, _ = expected_capture(bag)
    expected = expected_file(directory, 'capture', [index], [state], [action], [0], ['lift'])
    return check(directory, 'a capture_all.sh bag of the simulator', out, expected)


def camera_bag(directory):
    from capture_bags import expected_capture, write_capture
    bag = os.path.join(directory, 'camera.bag')
    write_capture(bag)
    out = os.path.join(directory, 'camera')
    export(bag, '--format', 'lerobot', '-o', out, '--task', 'lift')
    index, state, action, images = expected_capture(bag)
    expected = expected_file(directory, 'camera', [index], [state], [action], [0], ['lift'],
                             images={'observation.images.xtion_camera': images})
    return check(directory, 'a bag of capture_all\'s topics with a camera', out, expected)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--output', help='write the figures as JSON here')
    parser.add_argument('--repeats', type=int, default=3)
    arguments = parser.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix='bench_export_') as directory:
        timed = timing(directory, arguments.repeats)
        print(f'export_dataset of {timed["source"]} ({timed["samples"]} samples, {timed["frames"]} frames at 40 fps), '
              f'median of {arguments.repeats} processes: {timed["export_wall"]:.2f} s wall, '
              f'{timed["export_cpu"]:.2f} s '
              f'CPU (each: {timed["export_walls"]}); target under {TARGET:.0f} s: '
              f'{"met" if timed["export_wall"] < TARGET else "MISSED"}')
        if 'lerobot_writer_wall' in timed:
            print(f'LeRobot\'s own writer, the same frames (computed already): {timed["lerobot_writer_wall"]:.2f} s '
                  f'a process, {timed["lerobot_writer_inside"]:.2f} s inside it; export_dataset takes '
                  f'{timed["export_wall"] / timed["lerobot_writer_wall"]:.2f} of its time')
        checks = []
        if not os.path.exists(READER):
            print(f'reader check skipped: no LeRobot reader at {READER} (make bench installs .venv-lerobot)')
        else:
            steps = [simulator_capture, camera_bag]
            if os.path.exists(os.path.join(REAL_DATA, GROUPS)):
                steps = [real_files, real_groups] + steps
            else:
                print(f'the real files are not at {REAL_DATA}: their checks skipped')
            print(f'{"source":48s} {"episodes":>8s} {"frames":>7s} {"differing":>9s}  checked')
            for step in steps:
                result = step(directory)
                checks.append(result)
                print(f'{result["source"]:48s} {result["episodes"]:8d} {result["frames"]:7d} '
                      f'{sum(result["differing"].values()):9d}  {", ".join(result["checked"])}')
            backends = " and ".join(checks[-1]["video_backends"])
            print(f'lerobot {checks[0]["lerobot"]}; the video read through {backends} '
                  f'(torchcodec, LeRobot\'s default decoder, {checks[-1]["torchcodec"]})')
    if arguments.output:
        with open(arguments.output, 'w') as handle:
            json.dump({'timing': timed, 'reader': checks, 'date': time.strftime('%Y-%m-%d')}, handle, indent=2)
    failed = [c['source'] for c in checks if c['differing']] + ([] if timed['export_wall'] < TARGET else ['timing'])
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
