"""Scripted demonstrations performed: plans (``plans``) carried out through a ``Driver``.

No ROS here: ``perform`` drives any ``Driver`` (the ROS node's, or a
simulation stepped in-process by the tests) through the arm's Cartesian
velocity input and its fingers action, at the joystick's command rate.
``get_ready`` brings the hand to a plan's start pose first, and
``make_demonstrations`` performs and records a whole schedule, making a
demonstration again when the commands went out late, samples were lost or
the reach cut a chain's lift or push short.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import TOOL_POSITION
from ..rotations import rotation_vector
from . import kinematics as kin
from . import plans
from .plans import Fingers, PrimitivePlan, Rest, draw_chain, lead_and_ceiling, plan_primitive, start_sides


def approach_twist(position: np.ndarray, rotation: np.ndarray, target_position: np.ndarray,
                   target_rotation: np.ndarray) -> Tuple[np.ndarray, bool]:
    """A twist bringing the hand to the target pose, and whether it is there.

    Far round the base, it first swings about the vertical axis (joint 1's
    motion, which keeps the arm's shape); close, it closes in on position and
    orientation together.
    """
    azimuth = math.atan2(position[1], position[0])
    target_azimuth = math.atan2(target_position[1], target_position[0])
    turn = (target_azimuth - azimuth + math.pi) % (2 * math.pi) - math.pi
    if abs(turn) > 0.08:
        omega = float(np.clip(2.0 * turn, -0.5, 0.5))
        return np.array([-omega * position[1], omega * position[0], 0.0, 0.0, 0.0, omega]), False
    error = target_position - position
    rotation_error = rotation_vector(target_rotation @ rotation.T)
    done = np.linalg.norm(error) < 0.004 and np.linalg.norm(rotation_error) < 0.03
    linear = 3.0 * error
    if np.linalg.norm(linear) > 0.12:
        linear *= 0.12 / np.linalg.norm(linear)
    angular = 3.0 * rotation_error
    if np.linalg.norm(angular) > 0.5:
        angular *= 0.5 / np.linalg.norm(angular)
    return np.concatenate([linear, angular]), bool(done)


# --- performing ---------------------------------------------------------------------

class Driver:
    """What ``perform`` needs of the arm; the ROS node and the tests each provide one."""

    rate: float  # Hz, how often velocity commands are sent

    def now(self) -> float:
        raise NotImplementedError

    def pose(self) -> Tuple[np.ndarray, np.ndarray]:
        """Tool position and rotation matrix, as the driver last reported."""
        raise NotImplementedError

    def send_twist(self, twist: np.ndarray) -> None:
        raise NotImplementedError

    def wait_until(self, time: float) -> None:
        raise NotImplementedError

    def fingers(self, goal: str) -> bool:
        """Open or close the hand; block until done. False if it failed."""
        raise NotImplementedError

    def home(self) -> bool:
        """Send the arm home (the driver's service); block until there."""
        raise NotImplementedError

    def joints(self) -> Optional[np.ndarray]:
        """The six arm joint angles (2016 convention) last reported, if known."""
        return None

    def ok(self) -> bool:
        return True

    def slow_down(self) -> str:
        """Ask the simulation to run slower, after this process fell behind it; what was done,
        or '' when nothing can be (a real arm, or real time already)."""
        return ''


def perform(plan: PrimitivePlan, driver: Driver, on_start: Optional[Callable[[float], None]] = None) -> float:
    """Carry out ``plan`` through ``driver``: ticks at its rate for moves, waits for the fingers.

    Returns the worst lateness of a velocity command (s of the driver's
    clock): when it nears the driver's 0.25 s timeout, the arm stopped
    mid-move because this process fell behind a simulation running faster
    than real time, and the demonstration is not what was planned.
    """
    if on_start is not None:
        on_start(driver.now())
    period = 1.0 / driver.rate
    worst = 0.0
    for phase in plan.phases:
        if not driver.ok():
            return worst
        if isinstance(phase, Fingers):
            driver.fingers(phase.goal)
            continue
        start = driver.now()
        if isinstance(phase, Rest):
            driver.wait_until(start + phase.duration)
            continue
        tick = 0
        while driver.ok():
            t = tick * period
            if t >= phase.duration:
                break
            worst = max(worst, driver.now() - (start + t))
            position, _ = driver.pose()
            driver.send_twist(phase.twist(t, driver.rate, position))
            tick += 1
            driver.wait_until(start + tick * period)
    return worst


def approach(driver: Driver, target_position: np.ndarray, target_rotation: np.ndarray,
             timeout: float = 30.0) -> bool:
    """Drive the hand to a start pose (not part of any demonstration); True when there."""
    period = 1.0 / driver.rate
    start = driver.now()
    tick = 0
    while driver.ok() and driver.now() - start < timeout:
        position, rotation = driver.pose()
        twist, done = approach_twist(position, rotation, target_position, target_rotation)
        if done:
            # Let go as a joystick node does, with one zero command (else the
            # driver keeps the last one for 0.25 s), and let the arm settle.
            driver.send_twist(np.zeros(6))
            driver.wait_until(driver.now() + 0.3)
            return True
        driver.send_twist(twist)
        tick += 1
        driver.wait_until(start + tick * period)
    driver.send_twist(np.zeros(6))
    driver.wait_until(driver.now() + 0.3)
    return False


def get_ready(driver: Driver, target_position: np.ndarray, target_rotation: np.ndarray,
              timeout: float = 20.0) -> bool:
    """Home if need be, close the hand and drive to the start pose, as the lab did.

    Homing keeps the arm in the shape people used: it happens when the arm's
    shape (joints 2 to 6; joint 1 only turns it about the base) has strayed
    from home's by more than ``SHAPE_TOLERANCE``, as earlier moves leave it,
    or when the start pose could not be reached. True when it was reached;
    otherwise the arm stays where it got to, which is a start pose too.
    """
    joints = driver.joints()
    if joints is None or _strayed(joints):
        driver.home()
    driver.fingers('closed')
    if approach(driver, target_position, target_rotation, timeout):
        return True
    driver.home()
    driver.fingers('closed')
    return approach(driver, target_position, target_rotation, timeout)


SHAPE_TOLERANCE = 0.8  # rad


def _strayed(joints: np.ndarray) -> bool:
    shape = kin.wrap_near(np.asarray(joints[1:6]), kin.HOME_JOINTS[1:6]) - kin.HOME_JOINTS[1:6]
    return bool(np.max(np.abs(shape)) > SHAPE_TOLERANCE)


ATTEMPTS = 5
# A command this late (s) means the arm may have paused (the driver stops
# 0.25 s after the last one); samples this many periods apart mean some
# were lost. Either way the demonstration is made again.
LATE_LIMIT = 0.15
GAP_LIMIT_PERIODS = 4


@dataclass
class Recording:
    """One finished demonstration and how it was made."""

    demonstration: object  # lfd_actions.dataset.Demonstration
    plans: List[PrimitivePlan]
    segments: List[Dict]
    problem: str = ''
    attempts: int = 1


def make_demonstrations(driver: Driver, recorder, plan: Sequence[Sequence[str]], seed: int,
                        pauses: bool = True, status_rate: float = 40.0,
                        log: Callable[[str], None] = print):
    """Perform and record every demonstration of ``plan`` (see ``schedule``); yields ``Recording``s.

    ``recorder`` is a ``recording.DemonstrationRecorder`` that something else
    (the node's subscribers, a test's driver) feeds with the arm's samples.
    Start poses, sides and primitive plans all come from ``seed``. A
    demonstration whose commands went out late or whose samples have a gap
    is made again with the same plan, up to ``ATTEMPTS`` times (then kept,
    with its problem said), the simulation first asked to run slower
    (``Driver.slow_down``): at the same pace a busy machine falls behind again.
    """
    rng = np.random.default_rng(seed)
    sides = start_sides(plan, rng)
    for number, (labels, left) in enumerate(zip(plan, sides), start=1):
        target, seeds = draw_chain(labels, rng, left, pauses, driver.rate)
        for attempt in range(1, ATTEMPTS + 1):
            if not driver.ok():
                return
            recording = _record(driver, recorder, labels, target, seeds, pauses, status_rate, log)
            recording.attempts = attempt
            cut = cut_short(recording) if len(labels) > 1 else ''
            if not recording.problem and not cut:
                break
            again = 'doing it again' if attempt < ATTEMPTS else 'keeping it anyway'
            if recording.problem:
                slowed = driver.slow_down() if attempt < ATTEMPTS else ''
                log(f'demonstration {number} ({"|".join(labels)}), attempt {attempt}: '
                    f'{recording.problem}; {again}'
                    + (f', {slowed}' if slowed else ' (a lower real_time_factor avoids this)'))
            else:
                recording.problem = cut
                log(f'demonstration {number} ({"|".join(labels)}), attempt {attempt}: {cut}; '
                    + (again + ' from another start' if attempt < ATTEMPTS else again))
                if attempt < ATTEMPTS:
                    target, seeds = draw_chain(labels, rng, left, pauses, driver.rate)
        yield recording


def cut_short(recording: Recording) -> str:
    """Which lift or push of a chain the arm did not carry through, or ''.

    ``draw_chain`` plans with a sphere for the reach and with the planned,
    not the actual, ends of the parts before, so near the edge of the
    workspace the arm can still stop short (measured: a lift of 3 cm where
    10 were planned). A person would start such a chain again elsewhere.
    """
    samples = np.asarray(recording.demonstration.samples, dtype=np.float64)
    for segment in recording.segments:
        # Read at call time: draw_chain and this check share plans.MIN_TRAVEL.
        least = plans.MIN_TRAVEL.get(segment['label'])
        if least is None or segment['stop'] <= segment['start']:
            continue
        positions = samples[segment['start']:segment['stop'], TOOL_POSITION]
        travel = float(np.linalg.norm(positions[-1] - positions[0]))
        if travel < least:
            return (f'its {segment["label"]} travelled {travel:.3f} m, less than the {least} m '
                    'planned at least (the reach stopped it)')
    return ''


def _record(driver, recorder, labels, target, seeds, pauses, status_rate, log) -> Recording:
    if not get_ready(driver, *target):
        log('start pose out of reach; starting where the arm got to')
    recorder.start()
    plans, late = [], 0.0
    for index, (label, seed) in enumerate(zip(labels, seeds)):
        position, rotation = driver.pose()
        plan = plan_primitive(label, np.random.default_rng(seed), position, rotation, driver.rate,
                              *lead_and_ceiling(index, len(labels), pauses))
        plans.append(plan)
        late = max(late, perform(plan, driver, on_start=lambda t, label=label: recorder.mark(label, t)))
    driver.wait_until(driver.now() + 2.0 / status_rate)  # the last samples in flight
    demo = recorder.finish('|'.join(labels), source='demonstrator')
    gap = float(np.max(np.diff(demo.times)))
    problem = ''
    if late > LATE_LIMIT:
        problem = f'a velocity command went out {late:.2f} s late'
    elif gap > GAP_LIMIT_PERIODS / status_rate:
        problem = f'the recording has a {gap:.2f} s gap'
    return Recording(demo, plans, recorder.boundaries(demo), problem)
