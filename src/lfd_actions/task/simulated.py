"""A task demonstrated and a program performed in-process, on the simulated arm, judged by the study's detectors.

For the benchmark and the tests, without ROS and as fast as the physics
steps. ``demonstrate`` runs the study's in-process session (the scripted
operator through the pad, ``study.session.run_session``) and records it
as the recorder would (``recording.SimulationRecorder``): one
demonstration of the task, with its objects. ``perform_trial`` performs a
program on a new simulation of the task's scene (``perform.simulated``'s
arm, ``execution.ProgramRunner``), with the task's ``Detector`` watching
the objects at 20 Hz and the trial timed as the study times any operator
(``study.trial.TrialClock``), from the robot's first motion to the
detector's success. A program that ends without the task done is given
``GRACE`` more for the detector to pass, then the trial fails.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

import numpy as np

from ..drivers import JACO
from ..arm.simulation import MicoSimulation
from ..dataset import Demonstration
from ..perform.library import Library
from ..perform.performer import Options
from ..perform.simulated import SimulatedArm
from ..study.session import SETTLE, SessionResult, run_session
from ..study.tasks import HOLD, Detector, Task
from ..study.trial import Outcome, TrialClock
from ..teleop.joy_layout import Layout
from .execution import ProgramRunner, StepOutcome
from .program import Program
from .recording import SimulationRecorder

OBJECTS_PERIOD = 0.05  # s: the detector reads the objects at 20 Hz, as from ~objects
GRACE = HOLD + 1.0  # s after a program ends for the detector to pass


def layout_of(states) -> Dict[str, Tuple[float, float]]:
    """Where each object (not the pouring task's spheres) stands: name -> (x, y)."""
    return {name: (float(s.position[0]), float(s.position[1])) for name, s in sorted(states.items())
            if not name.startswith('sphere_')}


def demonstrate(client: int, urdf: str, task: Task, layout: Layout, seed: int, time_limit: float = 300.0
                ) -> Tuple[SessionResult, Demonstration]:
    """The scripted operator does ``task`` through the pad; its trial recorded, labelled with the task."""
    recorder = SimulationRecorder()
    recorder.start()
    result = run_session(client, urdf, task, layout, 'scripted', seed=seed, time_limit=time_limit,
                         on_tick=recorder.tick)
    demo = recorder.finish(task.name, f'{task.name} seed {seed}')
    return result, demo


class WatchedArm(SimulatedArm):
    """The simulated arm, its objects judged by the task's detector as it steps, its first motion timed."""

    def __init__(self, sim, detector: Detector, clock: TrialClock):
        super().__init__(sim)
        self.detector, self.clock = detector, clock
        self.every = max(1, int(round(OBJECTS_PERIOD / sim.time_step)))

    def step(self) -> None:
        super().step()
        if self.steps % self.every == 0:
            since = self.detector.update(self.sim.time, self.sim.object_states())
            if since is not None:
                self.clock.success(since)

    def send_twist(self, twist) -> None:
        if self.clock.started_at is None and np.any(np.asarray(twist) != 0.0):
            self.clock.joy(self.sim.time, True)  # the robot's first motion starts the clock
        super().send_twist(twist)


@dataclass
class ProgramTrial:
    outcome: Outcome
    steps: List[StepOutcome]
    verdict: str
    layout: Dict[str, Tuple[float, float]] = field(default_factory=dict)
    sim_seconds: float = 0.0

    @property
    def performed(self) -> bool:
        return bool(self.steps) and all(step.success for step in self.steps)


def perform_trial(client: int, urdf: str, task: Task, seed: int, program: Program, library: Library,
                  options: Options = Options(), speed: float = 1.0, time_limit: float = 120.0,
                  runner: Optional[ProgramRunner] = None) -> ProgramTrial:
    """``program`` performed on ``task``'s scene drawn from ``seed``, timed and judged as a study trial."""
    sim = MicoSimulation(client, urdf, scene=task.scene, seed=seed,
                         initial_fingers=float(JACO.counts_to_angle(JACO.finger_open)))
    sim.run(SETTLE)
    detector, clock = Detector(task), TrialClock(time_limit)
    arm = WatchedArm(sim, detector, clock)
    clock.ready(sim.time)
    layout = layout_of(sim.object_states())
    runner = runner or ProgramRunner(library, options, speed)

    def read_objects():
        return {name: (s.position.copy(), s.orientation.copy()) for name, s in sim.object_states().items()}

    def too_long() -> str:
        started = clock.started_at if clock.started_at is not None else clock.ready_at
        return 'the time limit passed' if sim.time - started >= time_limit else ''

    steps = runner.perform(program, arm, read_objects, too_long)
    ended = sim.time
    outcome = clock.outcome(sim.time)
    while outcome is None:
        arm.wait_until(sim.time + OBJECTS_PERIOD)
        outcome = clock.outcome(sim.time)
        if outcome is None and sim.time - ended > GRACE and detector.since is None:
            clock.abandon()  # the program ended without the task done
            outcome = clock.outcome(sim.time)
    return ProgramTrial(outcome, steps, detector.verdict[1], layout, sim.time)
