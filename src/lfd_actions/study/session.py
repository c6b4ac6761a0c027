"""One trial in-process: operator -> Joy -> teleop core -> simulated arm -> detector, on simulated time.

The same chain as ``study.launch``, without ROS in between: the operator's
Joy readings go into ``teleop.TeleopCore`` at the pad's 20 Hz, its commands
at the driver's 40 Hz into a ``MicoSimulation`` (finger goals in the 2016
driver's counts), and the task's ``Detector`` watches the objects at 20 Hz.
The simulation runs as fast as it can, so a benchmark can run many seeded
trials (``test/integration/test_study_sessions.py`` a few); ``test/ros/study_trial.test``
runs one through the ROS nodes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Optional

import numpy as np

from ..arm.driver_profiles import JACO
from ..arm.simulation import MicoSimulation
from ..rotations import quaternion_to_matrix
from ..teleop.config import TeleopSettings
from ..teleop.core import TeleopCore
from ..teleop.joy_layout import Layout
from .operator import NoOperator, Observation, ScriptedOperator
from .tasks import Detector, Task
from .trial import Outcome, TrialClock, joy_active

TICK = 0.025  # s, the teleop's and the driver's 40 Hz
JOY_EVERY = 2  # ticks: the pad's 20 Hz
OBJECTS_EVERY = 2  # ticks: ~objects at 20 Hz
SETTLE = 1.0  # s for the scene to come to rest before the trial starts


@dataclass
class SessionResult:
    outcome: Outcome
    path_length: float  # m the hand travelled after the first input
    grasps: int
    mode_changes: int
    operator_log: List[str] = field(default_factory=list)
    sim_seconds: float = 0.0
    verdict: str = ''  # the detector's last word


def run_session(client: int, urdf: str, task: Task, layout: Layout, operator: str = 'scripted',
                seed: int = 0, time_limit: float = 300.0,
                settings: Optional[TeleopSettings] = None,
                on_tick: Optional[Callable[[MicoSimulation], None]] = None) -> SessionResult:
    """Run one trial of ``task`` with ``layout`` and ``operator`` ('scripted' or 'none').

    ``on_tick(sim)``, if given, is called after each tick's steps (a recorder: ``task.recording``).
    """
    settings = settings or TeleopSettings(rate=1.0 / TICK)
    sim = MicoSimulation(client, urdf, scene=task.scene, seed=seed,
                         initial_fingers=float(JACO.counts_to_angle(JACO.finger_open)))
    steps = max(1, int(round(TICK / sim.time_step)))
    core = TeleopCore(layout, settings)
    if operator == 'scripted':
        player = ScriptedOperator(task, layout, scale=settings.scale, deadzone=settings.deadzone,
                                  finger_open=settings.finger_open, finger_closed=settings.finger_closed)
    elif operator == 'none':
        player = NoOperator(layout)
    else:
        raise ValueError(f'operator must be scripted or none, got {operator!r}')
    detector, clock = Detector(task), TrialClock(time_limit)
    sim.run(SETTLE)
    clock.ready(sim.time)
    path, last_position, mode_changes, tick = 0.0, None, 0, 0
    outcome = None
    while outcome is None:
        state = sim.state
        counts = float(JACO.angle_to_counts(state.finger_angles[0]))
        core.set_finger_position(counts)
        if tick % JOY_EVERY == 0:
            objects = sim.object_states()
            seen = Observation(sim.time, state.tool_position, quaternion_to_matrix(state.tool_orientation),
                               counts, objects, core.control_mode)
            axes, buttons = player.observe(seen)
            core.on_joy(axes, buttons, sim.time)
            clock.joy(sim.time, joy_active(axes, buttons, layout.trigger_axes, settings.deadzone))
        commands = core.tick(sim.time)
        mode_changes += commands.control_mode is not None
        if commands.arm is not None:
            sim.command_twist(commands.arm[:3], commands.arm[3:])
        if commands.fingers is not None:
            angle = float(JACO.counts_to_angle(commands.fingers))
            sim.command_fingers([angle, angle])
        if commands.home:
            sim.request_home()
        sim.step(steps)
        if on_tick is not None:
            on_tick(sim)
        tick += 1
        if clock.started_at is not None:
            if last_position is not None:
                path += float(np.linalg.norm(sim.state.tool_position - last_position))
            last_position = sim.state.tool_position.copy()
        if tick % OBJECTS_EVERY == 0:
            since = detector.update(sim.time, sim.object_states())
            if since is not None:
                clock.success(since)
        outcome = clock.outcome(sim.time)
    return SessionResult(outcome, path, sim.grasp.grasps, mode_changes, list(player.log), sim.time,
                         detector.verdict[1])
