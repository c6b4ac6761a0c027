"""One trial in-process: operator -> Joy -> teleop core -> simulated arm -> detector, on simulated time.

The same chain as ``study.launch``, without ROS in between: the operator's
Joy readings go into ``teleop.TeleopCore`` at the pad's 20 Hz, its commands
at the driver's 40 Hz into a ``MicoSimulation`` (finger goals in the 2016
driver's counts), and the task's ``Detector`` watches the objects at 20 Hz.
With ``assist='blend'`` an ``assist.Assistant`` bends the teleop's arm
commands towards the goals the scene offers (``goals``), as ``xbox_teleop
~assist: blend`` does; ``operator='simulated_user'`` is the unpractised
participant ``user`` (``simulated_user``). The simulation runs as fast as
it can, so a benchmark can run many seeded trials
(``test/integration/test_study_sessions.py`` a few); ``test/ros/study_trial.test``
runs one through the ROS nodes.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Callable, List, Optional, Tuple

import numpy as np

from ..arm.driver_profiles import JACO
from ..arm.simulation import MicoSimulation
from ..assist.assistant import AssistSettings, Assistant
from ..rotations import quaternion_to_matrix
from ..teleop.config import TeleopSettings
from ..teleop.core import TeleopCore
from ..teleop.joy_layout import Layout
from .goals import goals_from_objects
from .operator import NoOperator, Observation, ScriptedOperator
from .simulated_user import SimulatedUser
from .tasks import Detector, Task
from .trial import InputEffort, Outcome, TrialClock, joy_active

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
    input_effort: float = 0.0  # s of full deflection (trial.InputEffort) from the first input to the end
    assist: str = 'none'
    # With ``trace``: (time, the goal assisted towards or '', its a on the linear part) per tick.
    trace: List[Tuple[float, str, float]] = field(default_factory=list)
    turned_at: Optional[float] = None  # a simulated user's forced change of mind: when it turned
    drift: float = 0.0  # m, the farthest the tool got from where it was when the scene was ready


OPERATORS = ('scripted', 'none', 'simulated_user')


def run_session(client: int, urdf: str, task: Task, layout: Layout, operator: str = 'scripted',
                seed: int = 0, time_limit: float = 300.0,
                settings: Optional[TeleopSettings] = None, assist: str = 'none', user: int = 0,
                assist_settings: Optional[AssistSettings] = None, decoy=None,
                trace: bool = False,
                on_tick: Optional[Callable[[MicoSimulation], None]] = None) -> SessionResult:
    """Run one trial of ``task`` with ``layout``, ``operator`` (``OPERATORS``) and ``assist``.

    ``user`` is the simulated user's seed, ``decoy`` its forced change of mind
    (``SimulatedUser``); ``assist_settings`` replace the defaults (their ``mode`` is ``assist``).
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
    elif operator == 'simulated_user':
        player = SimulatedUser(task, layout, user, scale=settings.scale, deadzone=settings.deadzone,
                               finger_open=settings.finger_open, finger_closed=settings.finger_closed,
                               decoy=decoy)
    elif operator == 'none':
        player = NoOperator(layout)
    else:
        raise ValueError(f'operator must be one of {", ".join(OPERATORS)}, got {operator!r}')
    base = assist_settings or AssistSettings()
    assistant = Assistant(AssistSettings(assist, base.intent, base.blend, base.objects_timeout,
                                         base.pose_timeout, base.recognition_timeout),
                          partial(goals_from_objects, block_size=task.scene.block_size))
    detector, clock = Detector(task), TrialClock(time_limit)
    effort = InputEffort(layout.trigger_axes)
    steps_trace: List[Tuple[float, str, float]] = []
    sim.run(SETTLE)
    clock.ready(sim.time)
    ready_at, drift = sim.state.tool_position.copy(), 0.0
    path, last_position, mode_changes, tick = 0.0, None, 0, 0
    outcome = None
    while outcome is None:
        state = sim.state
        counts = float(JACO.angle_to_counts(state.finger_angles[0]))
        core.set_finger_position(counts)
        rotation = quaternion_to_matrix(state.tool_orientation)
        assistant.set_hand(state.tool_position, rotation, sim.time)
        if tick % JOY_EVERY == 0:
            objects = sim.object_states()
            assistant.set_objects(objects, sim.time)
            seen = Observation(sim.time, state.tool_position, rotation, counts, objects, core.control_mode)
            axes, buttons = player.observe(seen)
            core.on_joy(axes, buttons, sim.time)
            clock.joy(sim.time, joy_active(axes, buttons, layout.trigger_axes, settings.deadzone))
            if clock.started_at is not None:
                effort.add(axes, buttons, sim.time)
        commands = core.tick(sim.time)
        if commands.assist_toggle:
            assistant.toggle()
        step = assistant.step(commands.arm, sim.time, TICK)
        commands.arm = step.arm
        if trace:
            goal = step.blended.goal if step.blended is not None and step.blended.goal is not None else None
            steps_trace.append((sim.time, goal.name if goal else '', step.blended.share[0] if goal else 0.0))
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
        drift = max(drift, float(np.linalg.norm(sim.state.tool_position - ready_at)))
        if clock.started_at is not None:
            if last_position is not None:
                path += float(np.linalg.norm(sim.state.tool_position - last_position))
            last_position = sim.state.tool_position.copy()
        if tick % OBJECTS_EVERY == 0:
            since = detector.update(sim.time, sim.object_states())
            if since is not None:
                clock.success(since)
        outcome = clock.outcome(sim.time)
    end = clock.started_at + outcome.seconds if clock.started_at is not None else sim.time
    return SessionResult(outcome, path, sim.grasp.grasps, mode_changes, list(player.log), sim.time,
                         detector.verdict[1], effort.total(clock.started_at or 0.0, end), assist,
                         steps_trace, getattr(player, 'turned_at', None), drift)
