"""The PyBullet window, set up for a person and kept off the simulation's back.

In PyBullet's GUI mode every call the simulation makes waits for the
window's thread (1.6 ms a call here, against 3 microseconds headless): with
the window open the simulator managed a fraction of real time. So the
physics always runs headless, and ``Window`` shows it in a process of its
own (``python -m lfd_actions.arm.window``, started by ``Window``), at a lower
priority (niceness ``NICE``): a GUI client with the same arm and scene
(``scene.build_world``) whose joints and objects are set, ``rate`` times a
second, to the poses the simulation hands over (``show``, through shared
memory). The window never steps physics, and a slow frame delays only the
next frame.

``set_up_window`` hides PyBullet's debug panes (the parameters, and three
"synthetic camera" previews that render the scene again each frame) and
puts the camera on the arm and the table (``window_view``), so a
participant sees the hand and the objects. The mouse still turns the view.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .scene import Scene, build_world

STARTUP = 20.0  # s: a window process that ends sooner never opened
NICE = 10  # the window's process runs at this niceness
MOVED = 1e-4  # m or quaternion units: an object that moved less is not set again (each set is a wait)


@dataclass(frozen=True)
class WindowView:
    """A PyBullet debug-visualizer camera: it looks at ``target`` from ``distance`` (m), turned
    ``yaw`` about the vertical and tilted ``pitch`` (degrees, negative: from above)."""

    distance: float
    yaw: float
    pitch: float
    target: Tuple[float, float, float]


def window_view(scene: Scene) -> WindowView:
    """From the arm's right, in front of it and above: the hand, and the objects on the table beside it.

    The target is just over half way from the arm's base to the table's
    centre, 20 cm above the table top, so the hand at home and the study's
    objects are all in view and none hides another
    (``test/integration/test_windows.py`` looks at it).
    """
    x, y = scene.table_centre if scene.table else (0.55, 0.0)
    return WindowView(distance=0.7, yaw=-30.0, pitch=-30.0,
                      target=(0.55 * x, 0.55 * y, scene.table_height + 0.2))


def set_up_window(pb, client: int, scene: Scene) -> WindowView:
    """Hide the debug panes and previews, and aim the camera (``window_view``); returns the view."""
    for flag in (pb.COV_ENABLE_GUI, pb.COV_ENABLE_RGB_BUFFER_PREVIEW, pb.COV_ENABLE_DEPTH_BUFFER_PREVIEW,
                 pb.COV_ENABLE_SEGMENTATION_MARK_PREVIEW):
        pb.configureDebugVisualizer(flag, 0, physicsClientId=client)
    view = window_view(scene)
    pb.resetDebugVisualizerCamera(cameraDistance=view.distance, cameraYaw=view.yaw, cameraPitch=view.pitch,
                                  cameraTargetPosition=list(view.target), physicsClientId=client)
    return view


def pack(joints: Sequence[float], poses: Dict[str, Tuple[Sequence[float], Sequence[float]]],
         names: Sequence[str]) -> list:
    """The 8 joint angles, then position and quaternion of each of ``names``, as one flat list."""
    values = [float(v) for v in joints[:8]]
    for name in names:
        position, orientation = poses[name]
        values += [float(v) for v in position] + [float(v) for v in orientation]
    return values


def unpack(values: Sequence[float], names: Sequence[str]):
    """``pack`` undone: joints, {name: (position, quaternion)}."""
    poses = {}
    for index, name in enumerate(names):
        start = 8 + 7 * index
        poses[name] = (tuple(values[start:start + 3]), tuple(values[start + 3:start + 7]))
    return list(values[:8]), poses


def scene_to_json(scene: Scene) -> str:
    return json.dumps(dataclasses.asdict(scene))


def scene_from_json(text: str) -> Scene:
    fields = json.loads(text)
    tupled = {k: (tuple(tuple(v) if isinstance(v, list) else v for v in value) if isinstance(value, list)
                  else value) for k, value in fields.items()}
    return Scene(**tupled)


class Window:
    """The PyBullet window in a process of its own, showing what ``show`` is given.

    ``names`` are the movable objects in the order ``show`` gets them (the
    world's, without the table). ``alive`` turns False when a person closes
    the window (the simulation goes on). The poses go through shared memory
    under a sequence lock: ``show`` never waits for the window.
    """

    def __init__(self, urdf_path: str, scene: Scene, seed: int, names: Sequence[str], rate: float = 30.0):
        from multiprocessing import shared_memory
        self.names = list(names)
        size = 8 * (1 + 8 + 7 * len(self.names))  # a sequence number, then ``pack``
        self._memory = shared_memory.SharedMemory(create=True, size=size)
        self._values = np.ndarray((size // 8,), dtype=np.float64, buffer=self._memory.buf)
        self._values[:] = 0.0
        command = [sys.executable, '-m', 'lfd_actions.arm.window', '--urdf', urdf_path,
                   '--scene', scene_to_json(scene), '--seed', str(seed), '--names', ','.join(self.names),
                   '--rate', str(rate), '--memory', self._memory.name, '--parent', str(os.getpid())]
        self.process = subprocess.Popen(command, stdin=subprocess.DEVNULL)
        self.started = time.monotonic()

    @property
    def alive(self) -> bool:
        return self.process.poll() is None

    def why_gone(self) -> str:
        """Why the window's process ended, for the log (after ``alive`` turned False)."""
        if self.process.returncode == 0 or time.monotonic() - self.started > STARTUP:
            return 'the PyBullet window was closed'
        display = os.environ.get('DISPLAY', '')
        return (f'the PyBullet window could not open (exit status {self.process.returncode}; '
                f'DISPLAY={display!r}: {"no display" if not display else "is the X server there?"})')

    def show(self, joints: Sequence[float], poses: Dict[str, Tuple[Sequence[float], Sequence[float]]]) -> None:
        """Hand over the arm's 8 joint angles and the objects' poses (no waiting on the window)."""
        values = pack(joints, poses, self.names)
        self._values[0] += 1.0  # odd: being written
        self._values[1:] = values
        self._values[0] += 1.0  # even: whole

    def close(self) -> None:
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(5.0)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        del self._values
        self._memory.close()
        self._memory.unlink()


def _read(values: np.ndarray) -> Optional[np.ndarray]:
    """The shared values when whole (no write under way), else None."""
    before = values[0]
    if int(before) % 2:
        return None
    copy = values[1:].copy()
    return copy if values[0] == before else None


def _mirror(urdf_path: str, scene: Scene, seed: int, names: Sequence[str], rate: float, memory_name: str,
            parent: int) -> None:
    """The window's process: the same world in a GUI client, set to the shared poses ``rate`` times a second."""
    from multiprocessing import resource_tracker, shared_memory
    os.nice(NICE)  # the simulation's steps first: a late frame is no harm, a late step is
    import pybullet as pb
    memory = shared_memory.SharedMemory(name=memory_name)
    # Attaching registered it with this process's tracker, which would delete it
    # at exit: it is the simulator's to delete.
    resource_tracker.unregister(memory._name, 'shared_memory')  # noqa: SLF001
    values = np.ndarray((memory.size // 8,), dtype=np.float64, buffer=memory.buf)
    client = pb.connect(pb.GUI)
    pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 0, physicsClientId=client)
    world = build_world(pb, client, urdf_path, scene, seed, 0.005)
    set_up_window(pb, client, scene)
    pb.configureDebugVisualizer(pb.COV_ENABLE_RENDERING, 1, physicsClientId=client)
    joints = world.arm_indices + world.finger_indices
    shown: Dict[str, Tuple[tuple, tuple]] = {}
    period = 1.0 / rate
    next_frame = time.monotonic()
    while pb.isConnected(physicsClientId=client) and os.getppid() == parent:
        frame = _read(values)
        if frame is not None and values[0] > 0:
            angles, poses = unpack(frame.tolist(), names)
            pb.resetJointStatesMultiDof(world.robot, joints, [[a] for a in angles], physicsClientId=client)
            for name, (position, orientation) in poses.items():
                last = shown.get(name)
                if last is None or max(abs(a - b) for a, b in zip(last[0] + last[1],
                                                                   position + orientation)) > MOVED:
                    pb.resetBasePositionAndOrientation(world.objects[name], position, orientation,
                                                       physicsClientId=client)
                    shown[name] = (position, orientation)
        next_frame = max(next_frame + period, time.monotonic() - period)
        time.sleep(max(0.0, next_frame - time.monotonic()))
    del values
    memory.close()
    if os.getppid() != parent:  # the simulator died without its clean-up: nobody else will
        try:
            os.unlink(os.path.join('/dev/shm', memory.name))  # unlink() would ask the tracker again
        except OSError:
            pass


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='lfd_actions.arm.window', description='the PyBullet window '
                                     '(started by mico_sim with ~gui)')
    parser.add_argument('--urdf', required=True)
    parser.add_argument('--scene', required=True, help='the Scene as JSON')
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--names', default='')
    parser.add_argument('--rate', type=float, default=30.0)
    parser.add_argument('--memory', required=True, help='the shared memory the poses come through')
    parser.add_argument('--parent', type=int, required=True, help='end when this process does')
    arguments = parser.parse_args(argv)
    names = [n for n in arguments.names.split(',') if n]
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
    _mirror(arguments.urdf, scene_from_json(arguments.scene), arguments.seed, names, arguments.rate,
            arguments.memory, arguments.parent)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
