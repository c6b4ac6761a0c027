"""A plan followed through the arm driver's velocity interface, in closed loop (no ROS here).

Every tick, at the driver's command rate, the twist sent is the plan's
velocity (feed-forward) plus a pull towards the planned pose proportional
to the error, the error taken between the pose the driver last reported
and the plan at that report's time (so that the report's age is not
mistaken for lag). The twist is held within the speed limits (norms, the
direction kept) and speeds up no faster than the teleop lets a person
(``teleop.shaping``); slowing down is immediate. Finger goals go to the
fingers action at the planned times and do not hold up the arm.

Stopping (``should_stop`` returns a reason: a cancel, the operator's
input, the driver gone quiet) sends one zero twist at once and returns:
the firmware brakes to rest well within the 0.3 s the teleop guarantees.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, List, Optional, Tuple

import numpy as np

from ..arm.driver_profiles import STALL_TIME
from ..rotations import rotation_vector
from ..teleop.config import TeleopSettings
from ..teleop.shaping import AccelerationLimiter, clamp_norm
from .library import Limits
from .primitive import Plan

ZERO = np.zeros(6)
# The driver's tool pose older than this (s, of its clock) means the driver is gone: generous,
# since on simulated time faster than real a busy machine delivers poses late (the ROS arm also
# waits as long on the wall clock for a new pose before it calls the driver gone).
POSE_TIMEOUT = 2.0
# After the plan's end, keep pulling to its last pose until this close (m) or this long (s).
SETTLED = 0.002
SETTLE_TIME = 0.6
FINGER_TIMEOUT = 6.0  # s to wait for the fingers at the end


class Arm:
    """What tracking needs of the arm; the ROS node and the in-process simulation each provide one."""

    rate: float  # Hz: the driver's command rate

    def now(self) -> float:
        raise NotImplementedError

    def pose(self) -> Optional[Tuple[float, np.ndarray, np.ndarray]]:
        """Stamp, tool position and rotation matrix, as the driver last reported (None: nothing yet)."""
        raise NotImplementedError

    def pose_stale(self, timeout: float = POSE_TIMEOUT) -> bool:
        """Whether the driver's tool pose is missing, or older than ``timeout`` (s of its clock)."""
        pose = self.pose()
        return pose is None or self.now() - pose[0] > timeout

    def joints(self) -> Optional[np.ndarray]:
        """The six arm joint angles (2016 convention) last reported, if known."""
        return None

    def fingers(self) -> Optional[np.ndarray]:
        """The two finger angles (rad, 2016 convention) last reported, if known."""
        return None

    def send_twist(self, twist: np.ndarray) -> None:
        raise NotImplementedError

    def send_fingers(self, angles: np.ndarray) -> None:
        """Send the fingers action a goal (rad, 2016 convention) and return at once."""
        raise NotImplementedError

    def fingers_busy(self) -> bool:
        """Whether the last finger goal is still under way."""
        return False

    def wait_until(self, time: float) -> None:
        raise NotImplementedError

    def ok(self) -> bool:
        return True


@dataclass(frozen=True)
class Gains:
    """Feedback on the pose error (1/s), and how far ahead the feed-forward velocity is read (s)."""

    position: float = 4.0
    orientation: float = 3.0
    lead: float = 0.02


@dataclass
class Tracking:
    """How a plan was followed: the position error at each tick (m), and why it stopped early, if it did."""

    start: float
    end: float = 0.0
    times: List[float] = field(default_factory=list)
    errors: List[float] = field(default_factory=list)
    angle_errors: List[float] = field(default_factory=list)
    stopped: str = ''

    @property
    def rms(self) -> float:
        return float(np.sqrt(np.mean(np.square(self.errors)))) if self.errors else 0.0

    @property
    def max(self) -> float:
        return float(np.max(self.errors)) if self.errors else 0.0


def track(plan: Plan, arm: Arm, limits: Limits = Limits(), gains: Gains = Gains(),
          should_stop: Callable[[], str] = lambda: '',
          feedback: Callable[[float, float], None] = lambda progress, error: None,
          settings: TeleopSettings = TeleopSettings()) -> Tracking:
    """Follow ``plan`` from now on; returns the tracking, ``stopped`` saying why it ended early."""
    period = 1.0 / arm.rate
    limiter = AccelerationLimiter((settings.max_linear_acceleration,) * 3
                                  + (settings.max_angular_acceleration,) * 3)
    moves = list(plan.finger_moves)
    sent = None  # the last finger goal sent
    start = arm.now()
    result = Tracking(start)
    tick = 0
    settled_since = None
    while True:
        reason = should_stop() or ('' if arm.ok() else 'shutting down')
        now = arm.now()
        pose = arm.pose()
        if not reason and (pose is None or arm.pose_stale()):
            reason = 'no driver: its tool pose is missing or stale'
        if reason:
            arm.send_twist(ZERO)
            result.stopped, result.end = reason, arm.now()
            return result
        t = now - start
        while moves and moves[0][0] <= t:
            sent = moves.pop(0)[1]
            arm.send_fingers(sent)
        stamp, position, rotation = pose
        reference, _, reference_rotation, _ = plan.at(stamp - start)
        error = reference - position
        rotation_error = rotation_vector(reference_rotation @ rotation.T)
        if stamp >= start:
            result.times.append(stamp - start)
            result.errors.append(float(np.linalg.norm(error)))
            result.angle_errors.append(float(np.linalg.norm(rotation_error)))
        _, velocity, _, omega = plan.at(t + gains.lead)
        linear = clamp_norm(velocity + gains.position * error, limits.linear)
        angular = clamp_norm(omega + gains.orientation * rotation_error, limits.angular)
        twist = np.array(limiter.step(tuple(linear) + tuple(angular), period))
        if t >= plan.duration:
            if np.linalg.norm(error) < SETTLED and not moves:
                settled_since = t if settled_since is None else settled_since
            if settled_since is not None or t >= plan.duration + SETTLE_TIME:
                break
        arm.send_twist(twist)
        feedback(min(1.0, t / max(plan.duration, 1e-9)), float(np.linalg.norm(error)))
        tick += 1
        arm.wait_until(start + tick * period)
    arm.send_twist(ZERO)
    deadline = arm.now() + FINGER_TIMEOUT
    nearest, since = np.inf, arm.now()
    # Only this primitive's own finger goals are waited for: fingers still
    # squeezing what an earlier grasp closed on are not a move of this one.
    while moves or (sent is not None and arm.fingers_busy()):
        reason = should_stop() or ('' if arm.ok() else 'shutting down')
        if reason or arm.now() > deadline:
            result.stopped = reason or 'the fingers did not finish their move'
            break
        if moves:
            sent = moves.pop(0)[1]
            arm.send_fingers(sent)
        fingers = arm.fingers()
        if not moves and sent is not None and fingers is not None:
            # Squeezing an object the fingers stop short of their goal and jitter against it, and
            # the fingers action may not call that a stall: no nearer for STALL_TIME is as far as
            # they go (the grasp holds it).
            away = float(np.max(np.abs(np.asarray(fingers) - sent)))
            if away < nearest - 1e-3:
                nearest, since = away, arm.now()
            elif arm.now() - since > STALL_TIME:
                break
        arm.wait_until(arm.now() + period)
    result.end = arm.now()
    return result
