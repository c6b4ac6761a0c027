"""Each MICO driver generation as the simulator publishes it (no ROS here).

The facts of each generation (names, rates, topics, finger units) are
``lfd_actions.drivers``'s table; a ``DriverProfile`` is those facts plus
what the simulator needs to play the driver: the simulator keeps one
physical arm (angles in the 2016 convention, see ``kinematics``), and the
profile turns its state into what the driver generation would publish, and
finger goals in driver units (counts) into the simulator's, so the node
itself only wires messages. ``FingerGoal`` judges a goal of the fingers
action as the drivers' action servers do.

Joint efforts follow the velocities: raw actuator direction, N m; fingers 0
(neither driver measures finger torque).
"""
from __future__ import annotations

from dataclasses import dataclass, fields
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .. import drivers
from ..drivers import DriverFacts
from . import kinematics as kin

@dataclass(frozen=True)
class DriverProfile(DriverFacts):
    """A driver generation's facts, and its state and finger goals in the simulator's terms."""

    @classmethod
    def of(cls, facts: DriverFacts) -> 'DriverProfile':
        return cls(**{field.name: getattr(facts, field.name) for field in fields(facts)})

    def clamp_counts(self, counts: Sequence[float]) -> Tuple[np.ndarray, List[str]]:
        """Finger goals (counts) within this driver's range, and what was clamped.

        Raises ValueError for NaN or infinite goals.
        """
        goal = np.asarray(counts, dtype=np.float64)
        if not np.all(np.isfinite(goal)):
            raise ValueError(f'finger goal holds NaN or infinity: {goal.tolist()}')
        clamped = np.clip(goal, self.finger_open, self.finger_closed)
        notes = [f'finger{i + 1} {g:g} clamped to {c:g}'
                 for i, (g, c) in enumerate(zip(goal, clamped)) if g != c]
        return clamped, notes

    # --- what the driver publishes ----------------------------------------------

    def joint_state(self, joint_positions: np.ndarray, joint_velocities: np.ndarray,
                    joint_efforts: np.ndarray) -> Tuple[List[float], List[float], List[float]]:
        """Positions, velocities and efforts of ``joint_names`` from the simulator's state.

        The simulator's angles are the 2016 convention for the arm and this
        driver's finger angles.
        """
        arm = np.asarray(joint_positions[:6], dtype=np.float64)
        fingers = np.asarray(joint_positions[6:8], dtype=np.float64)
        raw_rates = kin.joint_rates_to_raw(joint_velocities[:6])
        raw_efforts = np.asarray(joint_efforts[:6], dtype=np.float64) * kin.RAW_TO_JOINT_SIGN
        arm_positions = kin.joint_to_raw(arm) if self.raw_arm_angles else arm
        extra = 2 if self.finger_tips else 0
        positions = list(arm_positions) + list(fingers) + [0.0] * extra
        velocities = list(raw_rates) + [0.0] * (2 + extra)
        efforts = list(raw_efforts) + [0.0] * (2 + extra)
        return ([float(v) for v in positions], [float(v) for v in velocities],
                [float(v) for v in efforts])

    def finger_counts(self, finger_angles: Sequence[float]) -> Tuple[float, float, float]:
        """finger1, finger2, finger3 of ``out/finger_position`` (finger3 is 0 on the MICO)."""
        counts = self.angle_to_counts(finger_angles)
        return float(counts[0]), float(counts[1]), 0.0


STALL_TIME = 0.5  # s without finger progress: the drivers' action gives up


class FingerGoal:
    """One goal of the fingers action, judged as the drivers' action servers do.

    ``counts`` is the goal in this driver's raw units; it is clamped to the
    range (``notes`` says what was clamped; a goal for finger3, which the
    two-finger MICO lacks, is noted and ignored). ValueError for NaN or
    infinite goals. ``check`` then says when the fingers got there (each
    within ``tolerance`` counts; None: the profile's ``finger_tolerance``),
    or stalled (no progress for ``STALL_TIME``, as when they hold an object).
    """

    def __init__(self, profile: DriverProfile, counts: Sequence[float], finger3: float, now: float,
                 angles: Sequence[float], tolerance: Optional[float] = None):
        self.profile = profile
        self.counts, self.notes = profile.clamp_counts(counts)
        if finger3 != 0:
            self.notes.append('finger3 ignored: the MICO has two fingers')
        self.angles = profile.counts_to_angle(self.counts)
        counts_tolerance = profile.finger_tolerance if tolerance is None else tolerance
        if not (counts_tolerance >= 0 and np.isfinite(counts_tolerance)):
            raise ValueError(f'fingers tolerance must be 0 or more counts, got {counts_tolerance!r}')
        self.tolerance = float(profile.counts_to_angle(counts_tolerance))  # rad
        self._progress_at, self._last = now, np.asarray(angles, dtype=np.float64).copy()

    def reached(self, angles: Sequence[float]) -> bool:
        return bool(np.max(np.abs(np.asarray(angles) - self.angles)) <= self.tolerance)

    def check(self, now: float, angles: Sequence[float]) -> str:
        """'reached', 'stalled' or '' (still going)."""
        angles = np.asarray(angles, dtype=np.float64)
        if self.reached(angles):
            return 'reached'
        if np.max(np.abs(angles - self._last)) > 1e-3:
            self._progress_at, self._last = now, angles.copy()
        elif now - self._progress_at > STALL_TIME:
            return 'stalled'
        return ''


JACO = DriverProfile.of(drivers.JACO)
KINOVA = DriverProfile.of(drivers.KINOVA)
_PROFILES = {'jaco': JACO, 'kinova': KINOVA}


def profile(generation: str) -> DriverProfile:
    """The profile of ``jaco`` or ``kinova``; ValueError naming the choices otherwise."""
    return _PROFILES[drivers.driver_facts(generation).generation]
