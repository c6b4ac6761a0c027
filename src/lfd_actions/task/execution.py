"""A program performed: each step's goal mapped into the scene as it is now, then planned and followed.

``perform_program`` takes the program, an ``Arm`` (``perform.tracking``:
the ROS node's or the in-process simulation's), a way to read the objects'
current poses (TF, or the simulation) and the primitives' library. Before
anything moves it checks (``check``) that every object the program needs
is there, and that the goal of each step whose object stands where it
stands now is inside the workspace; else it refuses, nothing moved. Then,
step by step:

1. the objects' poses are read again (a block in the hand has moved with it);
2. the goal is mapped into the scene (``goal_in_scene``): the pose in the
   step's frame, put where that object now stands; for a step that carries
   an object over another, moved by how differently the object sits in the
   hand than it did in the demonstration (at most ``MAX_CORRECTION``);
3. the step's own demonstrated ``path`` is learned as a primitive
   (``perform.primitive.learn``; a step without one, written by hand, takes
   the nearest stored demonstration of its ``label``) and planned to end
   there (``perform.library.choose`` with a goal pose: the shape bent to
   it), at ``speed`` times the demonstrated pace (``duration`` for a
   label's primitive), slowed to the speed limits, finger moves left out;
4. it is followed in closed loop (``perform.tracking.track``), and the goal
   held (up to ``SETTLE``) until the tool is within the step's tolerance;
5. the fingers open or close, the hand holding the goal, until they stop.

Before the first step the fingers are opened or closed as they were when
the demonstration began (``fingers_at_start``), if they are not already.

A stop (cancel, the operator's input, the driver gone) ends the program at
once (one zero twist, as in ``track``); a step that is refused, or ends
beyond its tolerance, ends it too (nothing is grasped or let go in the
wrong place): the remaining steps are answered as not performed.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable, Dict, List, Mapping, Optional, Tuple

import numpy as np

from ..dataset import Demonstration
from ..drivers import JACO
from ..perform.library import Library, choose
from ..perform.performer import Options
from ..perform.primitive import DT, Plan, Primitive, Refused, Workspace, kinematic_check, learn, start_distance
from ..perform.tracking import track
from ..rotations import matrix_to_quaternion, quaternion_to_matrix
from .frames import BASE, BASE_FRAME, Pose, object_frame, turn_between
from .program import Program, Step

MAX_CORRECTION = 0.03  # m: the most a goal is moved for how the carried object sits in the hand
SETTLE = 1.0  # s: a goal not reached within tolerance is held up to this long
SETTLED = 'within tolerance'
HOLD = 0.1  # s: the fingers' move is planned as a hold this long (tracking then waits for them)
FINGER_ANGLES = {'open': JACO.open_angle, 'close': JACO.closed_angle}  # rad, the 2016 driver's unit
FINGERS_THERE = 0.1  # rad: fingers this near open (closed) are open (closed) already
MIN_SPEED, MAX_SPEED = 0.05, 3.0
# A plan is followed on the kinematic model at the driver's command rate and refused if the model
# ends up this far off it (a joint limit: centimetres), or comes to a singularity (``perform.model``).
# Perform's primitives are held to 4 mm at 25 Hz; a demonstration's own fast wrist turn from the home
# pose lags more than that on the model, and the simulated arm followed those plans within 10 mm
# (docs/tasks.md).
KINEMATIC_TOLERANCE = 0.02  # m
SLOWER = (1.0, 0.7, 0.5, 0.35)  # of the speed: the plans tried, fastest first
REST_OF_PATH = (0.01, 0.2)  # m, rad: what a plan may have left to go where it is cut (``trimmed``)

Objects = Mapping[str, Pose]


@dataclass
class StepOutcome:
    index: int
    label: str
    frame: str
    success: bool
    message: str
    start: float = 0.0  # s of the arm's clock
    end: float = 0.0
    goal: Optional[Pose] = None  # in the base frame
    error: float = 0.0  # m from the goal at the end

    @property
    def seconds(self) -> float:
        return max(0.0, self.end - self.start)


def goal_in_scene(step: Step, objects: Objects, tool: Optional[Tuple[np.ndarray, np.ndarray]] = None) -> Pose:
    """The step's goal in the base frame, its frame's object where it stands now; Refused if it is gone.

    ``tool``: the tool's position and rotation now (for a carried object's correction).
    """
    frame = BASE_FRAME
    if step.frame != BASE:
        if step.frame not in objects:
            raise Refused(f'{step.frame} is not in the scene (no pose of it)')
        frame = object_frame(step.frame, *objects[step.frame])
    position, quaternion = frame.to_base(step.position, step.orientation)
    if step.carries and step.held_at is not None and step.frame != step.carries and tool is not None \
            and step.carries in objects:
        held_now = tool[1].T @ (np.asarray(objects[step.carries][0], float) - tool[0])
        shift = quaternion_to_matrix(quaternion) @ (step.held_at - held_now)
        size = float(np.linalg.norm(shift))
        if size > MAX_CORRECTION:
            shift *= MAX_CORRECTION / size
        position = position + shift
    return position, quaternion


def check(program: Program, objects: Objects, workspace: Workspace = Workspace()) -> str:
    """Why the program cannot begin in this scene ('' if it can): an object missing, a goal out of reach.

    A goal is checked only while its object has not yet been carried (where it will stand then is
    not known before); the later ones are checked when their step comes.
    """
    missing = [name for name in program.objects if name not in objects]
    if missing:
        return (f'{", ".join(missing)} {"is" if len(missing) == 1 else "are"} not in the scene (the program '
                f'needs {", ".join(program.objects)}; seen: {", ".join(sorted(objects)) or "nothing"})')
    moved = set()
    for number, step in enumerate(program.steps, start=1):
        if step.frame not in moved:
            position, _ = goal_in_scene(step, objects)
            why = workspace.violation(position[None, :])
            if why:
                return f'step {number} ({step.label} to {step.frame}) is out of reach: its goal is {why}'
        if step.carries:
            moved.add(step.carries)
    return ''


def hold_plan(position: np.ndarray, quaternion: np.ndarray, fingers: np.ndarray, seconds: float,
              finger_goal: Optional[np.ndarray] = None) -> Plan:
    """The tool held at a pose for ``seconds``, the fingers sent ``finger_goal`` at once if given."""
    n = max(2, int(round(seconds / DT)) + 1)
    rows = np.ones((n, 1))
    return Plan('hold', 'program', np.arange(n) * DT, rows * position, np.zeros((n, 3)), rows * quaternion,
                np.zeros((n, 3)), rows * np.asarray(fingers, float),
                [] if finger_goal is None else [(0.0, np.asarray(finger_goal, float))])


def trimmed(plan: Plan, distance: float = 0.002, turn: float = 0.03) -> Plan:
    """``plan`` up to where it first comes within ``distance`` (m) and ``turn`` (rad) of its last pose with
    little left to travel (``REST_OF_PATH``): a primitive's orientation DMP may overshoot its last few
    hundredths of a radian after its motion and take as long again to come back (docs/tasks.md)."""
    dots = np.clip(np.abs(plan.quaternions @ plan.quaternions[-1]), 0.0, 1.0)
    near = (np.linalg.norm(plan.positions - plan.positions[-1], axis=1) <= distance) & \
        (2.0 * np.arccos(dots) <= turn)
    travel = np.linalg.norm(np.diff(plan.positions, axis=0), axis=1)
    turns = 2.0 * np.arccos(np.clip(np.abs(np.sum(plan.quaternions[1:] * plan.quaternions[:-1], axis=1)), 0.0, 1.0))
    left = np.concatenate([np.cumsum(travel[::-1])[::-1], [0.0]])
    left_turn = np.concatenate([np.cumsum(turns[::-1])[::-1], [0.0]])
    near &= (left <= REST_OF_PATH[0]) & (left_turn <= REST_OF_PATH[1])
    end = int(np.argmax(near)) + 1 if near.any() else len(plan.times)
    if end >= len(plan.times) - 1:
        return plan
    cut = slice(0, max(end, 2))
    return replace(plan, times=plan.times[cut], positions=plan.positions[cut], velocities=plan.velocities[cut],
                   quaternions=plan.quaternions[cut], angular_velocities=plan.angular_velocities[cut],
                   fingers=plan.fingers[cut])


def path_primitive(step: Step) -> Primitive:
    """The step's demonstrated path learned as a primitive (its fingers still)."""
    path = step.path
    n = len(path)
    joints = np.zeros((n, 8))
    demo = Demonstration.from_arrays(path[:, 0], joints, joints, joints, path[:, 1:4], path[:, 4:8],
                                     step.label, f'step {step.label} to {step.frame}')
    return learn(demo)


class ProgramRunner:
    """Performs a program's steps through an ``Arm``; ``read_objects()`` gives the scene now."""

    def __init__(self, library: Library, options: Options = Options(), speed: float = 1.0):
        if not MIN_SPEED <= speed <= MAX_SPEED:
            raise ValueError(f'speed must be in [{MIN_SPEED:g}, {MAX_SPEED:g}], got {speed!r}')
        self.library, self.options, self.speed = library, options, speed
        self._paths: Dict[int, Primitive] = {}

    def perform(self, program: Program, arm, read_objects: Callable[[], Dict[str, Pose]],
                should_stop: Callable[[], str] = lambda: '',
                feedback: Callable[[int, float, float], None] = lambda index, progress, error: None,
                on_step: Callable[[int, str, float], None] = lambda index, label, time: None
                ) -> List[StepOutcome]:
        """One ``StepOutcome`` per step, in order; the first says why when nothing moved."""
        now = arm.now()
        pose = arm.pose()
        problem = '' if pose is not None and arm.fingers() is not None else 'no driver: no tool pose or fingers yet'
        problem = problem or check(program, read_objects(), self.options.workspace)
        if not problem:
            try:
                program.check_labels(self.library.labels)
            except ValueError as error:
                problem = str(error)
        if problem:
            return [StepOutcome(i, s.label, s.frame, False, f'refused: {problem}' if i == 0 else
                                'not performed: the program was refused', now, now)
                    for i, s in enumerate(program.steps)]
        outcomes: List[StepOutcome] = []
        ended = self.start_fingers(program, arm, should_stop)
        for index, step in enumerate(program.steps):
            if not ended:
                ended = should_stop()
            if ended:
                outcomes.append(StepOutcome(index, step.label, step.frame, False, f'not performed: {ended}',
                                            arm.now(), arm.now()))
                continue
            outcome = self.step(index, step, arm, read_objects(), should_stop,
                                lambda progress, error: feedback(index, progress, error), on_step)
            outcomes.append(outcome)
            if not outcome.success:
                stop = outcome.message.startswith('stopped: ')
                ended = outcome.message[len('stopped: '):] if stop else f'step {index + 1}: {outcome.message}'
        return outcomes

    def start_fingers(self, program: Program, arm, should_stop) -> str:
        """The fingers opened or closed as at the demonstration's start, if they are not; why it stopped, or ''."""
        if program.fingers_at_start == 'none':
            return ''
        wanted = np.full(2, FINGER_ANGLES[program.fingers_at_start])
        if float(np.max(np.abs(arm.fingers() - wanted))) < FINGERS_THERE:
            return ''
        _, position, rotation = arm.pose()
        held = track(hold_plan(position, matrix_to_quaternion(rotation), arm.fingers(), HOLD, wanted), arm,
                     self.options.limits, self.options.gains, should_stop)
        return held.stopped

    def step(self, index: int, step: Step, arm, objects: Objects, should_stop, feedback, on_step) -> StepOutcome:
        now = arm.now()
        _, position, rotation = arm.pose()
        outcome = StepOutcome(index, step.label, step.frame, False, '', now, now)
        try:
            goal = goal_in_scene(step, objects, (position, rotation))
            outcome.goal = goal
            if step.path is not None:
                if id(step) not in self._paths:
                    self._paths[id(step)] = path_primitive(step)
                primitives = [self._paths[id(step)]]
                speed = self.speed
            else:
                primitives = self.library.primitives(step.label)
                nearest = min(primitives, key=lambda p: start_distance(p, position, rotation))
                speed = min(max(self.speed * nearest.duration / step.duration, MIN_SPEED), MAX_SPEED)
            plan = self._plan(primitives, arm, position, rotation, speed, goal)
        except Refused as error:
            outcome.message = f'refused: {error}'
            return outcome
        plan = trimmed(plan)
        plan.finger_moves = []  # the program says what the fingers do, after the motion
        on_step(index, step.label, arm.now())
        tracking = track(plan, arm, self.options.limits, self.options.gains, should_stop, feedback)
        outcome.start = tracking.start
        if tracking.stopped:
            outcome.end, outcome.message = arm.now(), f'stopped: {tracking.stopped}'
            return outcome
        error, turn = self._error(arm, goal)
        if error > step.tolerance or turn > step.turn_tolerance:
            def settled() -> str:
                reached = self._error(arm, goal)
                return should_stop() or ('' if reached[0] > step.tolerance or reached[1] > step.turn_tolerance
                                         else SETTLED)
            held = track(hold_plan(goal[0], goal[1], arm.fingers(), SETTLE), arm, self.options.limits,
                         self.options.gains, settled)
            if held.stopped and held.stopped != SETTLED:
                outcome.end, outcome.message = arm.now(), f'stopped: {held.stopped}'
                return outcome
            error, turn = self._error(arm, goal)
        outcome.error = error
        if error > step.tolerance or turn > step.turn_tolerance:
            outcome.end = arm.now()
            outcome.message = (f'ended {1000 * error:.1f} mm and {turn:.3f} rad from its goal (tolerance '
                               f'{1000 * step.tolerance:.1f} mm, {step.turn_tolerance:g} rad)')
            return outcome
        if step.fingers != 'none':
            angles = np.full(2, FINGER_ANGLES[step.fingers])
            fingers = track(hold_plan(goal[0], goal[1], arm.fingers(), HOLD, angles), arm, self.options.limits,
                            self.options.gains, should_stop)
            if fingers.stopped:
                outcome.end, outcome.message = arm.now(), f'stopped: {fingers.stopped}'
                return outcome
        outcome.end, outcome.success = arm.now(), True
        outcome.message = f'performed ({1000 * error:.1f} mm from its goal)' + ''.join(
            f'; {note}' for note in plan.notes)
        return outcome

    def _plan(self, primitives, arm, position, rotation, speed: float, goal: Pose) -> Plan:
        """The plan to the goal that the joints can follow on the kinematic model: at ``speed``, else
        slower (``SLOWER``: joints at their speed limits lag less); Refused if none."""
        problem = ''
        for slower in SLOWER:
            plan = choose(primitives, position, rotation, arm.fingers(), None, self.options.workspace,
                          'nearest', max(speed * slower, MIN_SPEED), self.options.limits, goal)
            joints = arm.joints()
            problem = kinematic_check(plan, joints, arm.rate, KINEMATIC_TOLERANCE) if joints is not None else ''
            if not problem:
                if slower < 1.0:
                    plan.notes.append(f'at {slower:g} of the speed, for the joints to follow it')
                return plan
        raise Refused(f'goal pose out of reach: {problem}')

    @staticmethod
    def _error(arm, goal: Pose) -> Tuple[float, float]:
        _, position, rotation = arm.pose()
        return (float(np.linalg.norm(goal[0] - position)),
                turn_between(matrix_to_quaternion(rotation), goal[1]))
