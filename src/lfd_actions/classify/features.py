"""From raw samples to the feature rows the per-sample distance compares.

Two quirks of the real recordings are handled here, deliberately:

* The first sample of most demonstrations is stale (seconds older than the
  second, with the pose the arm had before recording began). It is dropped
  when its gap to the next sample is far larger than the typical gap.
* Joint positions wrap by 2 pi inside some demonstrations. They are unwrapped
  along time; the distance compares angles by their wrapped difference
  anyway, so a leftover turn never counts.

A primitive is a motion, not a place. Two representations fill the same 23
columns (the per-sample distance and its kernels never change):

* ``travel`` (the default) describes what the hand does, in the frame the
  motion started in: the tool's travel since the first sample, turned about
  the vertical so that x points away from the base through the start
  (radial), y to its left (lateral) and z up; the tool's velocity in the
  same frame; the tool's rotation since the start, in the same frame; and
  how far the gripper has closed since it was most open, and opened since
  it was most closed. The joint angles are left out (their columns hold
  zeros): the same motion of the hand takes very different joint motions
  in different parts of the workspace, or with the hand turned another
  way. So a lift is a lift wherever it starts and however the hand is
  turned, a push is along where the arm points, and a grasp that starts
  with the hand open is the same as one that opens it first.
* ``joints`` (the study's): joint angles, orientation and position relative
  to the first sample in the base frame, the recorded joint velocities, and
  absolute finger angles. ``relative_to_start=False`` gives the same with
  absolute values, as the 2016 tool compared them.

``mirror_features`` reflects travel features left for right (a sweep to
the left becomes one to the right); the classifier compares with both.
docs/classification.md and docs/benchmarks.md give the measurements behind
each choice.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dataset import Demonstration, N_JOINTS
from ..rotations import normalise_quaternions, quaternion_conjugate, quaternion_multiply, rot_z, z_turn

N_ARM_JOINTS = 6

# Columns of a feature row.
ARM_ANGLES = slice(0, 6)
FINGER_ANGLES = slice(6, 8)
VELOCITIES = slice(8, 16)
POSITION = slice(16, 19)
ORIENTATION = slice(19, 23)
N_FEATURES = 23

# Where the travel representation puts what it adds (columns of VELOCITIES).
TOOL_VELOCITY = slice(8, 11)
FINGER_OPENING = slice(11, 13)
LATERAL = (POSITION.start + 1, TOOL_VELOCITY.start + 1)
REPRESENTATIONS = ('travel', 'joints')
# The tool's velocity counts as the travel it makes in this many seconds, about
# the length of a lift or a push (2 to 4 s; sweeps take 6 to 12 s), so that
# a velocity that differs all along a primitive weighs as much as the
# difference in position it leads to. With the velocity weight of 0.3 the
# column holds 10 s: 3 m per m/s.
TRAVEL_VELOCITY_SECONDS = 10.0
# The shortest time step a rate is computed over (s); the drivers publish at
# 40 to 100 Hz.
MINIMUM_STEP = 1e-3

# A first sample is stale when it lies this many typical sample intervals
# before the second one. Real stale samples are 2 to 50 s old at 40 Hz
# (100+ intervals); honest gaps stay under 3 intervals.
STALE_GAP_FACTOR = 10.0
# ... or when the tool would have had to move faster than this to get from it
# to the second sample: the MICO's hand moves at 0.2 m/s at most, so 2 m/s
# means the first pose is left over from before the recording.
STALE_TOOL_SPEED = 2.0  # m/s


@dataclass(frozen=True)
class FeatureOptions:
    """How samples become features.

    relative_to_start: express tool position, arm joint angles and
        orientation relative to the first (non-stale) sample; False: the
        2016 tool's absolute values (the ``joints`` representation only).
    drop_stale_first: drop a stale first sample (see module docstring).
    representation: ``travel`` (default) or ``joints`` (see module docstring).
    """

    relative_to_start: bool = True
    drop_stale_first: bool = True
    representation: str = 'travel'

    def __post_init__(self):
        if self.representation not in REPRESENTATIONS:
            raise ValueError(f'representation must be one of {REPRESENTATIONS}, '
                             f'got {self.representation!r}')

    @property
    def kind(self) -> str:
        """``travel``, ``joints`` or ``absolute`` (the 2016 tool's)."""
        if not self.relative_to_start:
            return 'absolute'
        return self.representation

    @property
    def mirrorable(self) -> bool:
        """Whether ``mirror_features`` applies (travel features only)."""
        return self.kind == 'travel'


def stale_first_sample(times: np.ndarray, tool_positions=None) -> bool:
    """Whether the first sample is a recorder leftover from before the motion.

    It is when it lies far before the rest in time, or so far from the second
    sample in space that the arm could not have moved between them.
    """
    if times.shape[0] < 3:
        return False
    gaps = np.diff(times)
    typical = float(np.median(gaps[1:]))
    if not np.isfinite(typical) or typical <= 0:
        return False
    if gaps[0] > STALE_GAP_FACTOR * typical:
        return True
    if tool_positions is not None:
        jump = float(np.linalg.norm(tool_positions[1] - tool_positions[0]))
        return bool(jump > STALE_TOOL_SPEED * max(float(gaps[0]), typical))
    return False


def clean_samples(samples: np.ndarray, options: FeatureOptions = FeatureOptions()) -> np.ndarray:
    """Samples without a stale first one (a view or a copy of ``samples``)."""
    if options.drop_stale_first and stale_first_sample(samples[:, 0], samples[:, 25:28]):
        return samples[1:]
    return samples


def features_from_samples(samples: np.ndarray, options: FeatureOptions = FeatureOptions()) -> np.ndarray:
    """Feature rows (n, 23), C-contiguous float64, from raw samples (n, 32).

    ``joints``: 6 arm joint angles (rad), 2 finger angles (rad), 8 joint
    velocities (rad/s), tool position (m), tool orientation (unit quaternion
    x, y, z, w). ``travel``: see ``travel_features``.
    """
    samples = clean_samples(np.asarray(samples, dtype=np.float64), options)
    n = samples.shape[0]
    features = np.empty((n, N_FEATURES))
    if n == 0:
        return features
    if options.kind == 'travel':
        return travel_features(samples)
    joint_positions = samples[:, 1:1 + 3 * N_JOINTS:3]
    arm = joint_positions[:, :N_ARM_JOINTS]
    if n > 1 and not np.max(np.abs(np.diff(arm, axis=0))) < np.pi:
        arm = np.unwrap(arm, axis=0)  # (else it would change nothing: a quick test first)
    position = samples[:, 25:28]
    orientation = normalise_quaternions(samples[:, 28:32])
    if options.relative_to_start:
        arm = arm - arm[0]
        position = position - position[0]
        orientation = quaternion_multiply(quaternion_conjugate(orientation[0]), orientation)
    features[:, ARM_ANGLES] = arm
    features[:, FINGER_ANGLES] = joint_positions[:, N_ARM_JOINTS:]
    features[:, VELOCITIES] = samples[:, 2:2 + 3 * N_JOINTS:3]
    features[:, POSITION] = position
    features[:, ORIENTATION] = orientation
    return np.ascontiguousarray(features)


def demonstration_features(demo: Demonstration, options: FeatureOptions = FeatureOptions()) -> np.ndarray:
    """Feature rows of a demonstration (see ``features_from_samples``)."""
    return features_from_samples(demo.samples, options)


def start_frame_angle(start_position: np.ndarray) -> float:
    """The azimuth (rad) of the start's tool position: the travel frame's x axis."""
    return float(np.arctan2(start_position[1], start_position[0]))


def time_derivative(values: np.ndarray, times: np.ndarray) -> np.ndarray:
    """d values / dt, from each sample and the one before it (the first: the one after).

    Backward differences, so that a sample's rate depends on the samples up
    to it only: a prefix of a recording gets the rates the whole recording
    has there. A time step is never taken as shorter than ``MINIMUM_STEP``,
    so a repeated time stamp cannot divide by zero.
    """
    n = values.shape[0]
    if n < 2:
        return np.zeros_like(values)
    rates = np.diff(values, axis=0) / np.maximum(np.diff(times), MINIMUM_STEP)[:, None]
    return np.concatenate([rates[:1], rates])


def travel_features(samples: np.ndarray) -> np.ndarray:
    """The ``travel`` representation of clean samples (n, 32): rows (n, 23).

    Columns: zeros where the joints were (6); the gripper's closing since it
    was most open (2, rad); the tool's velocity in the start frame times
    ``TRAVEL_VELOCITY_SECONDS`` (3, m); the gripper's opening since it was
    most closed (2, rad); zeros (3); the tool's travel since the start in
    the start frame (3, m); its rotation since the start, in the start frame
    (unit quaternion). Each sample's row depends on it and the samples
    before it only (the first row's velocity on the second sample too), so
    a prefix of a recording has the rows of a demonstration of its own.
    """
    n = samples.shape[0]
    features = np.zeros((n, N_FEATURES))
    fingers = samples[:, 1 + 3 * N_ARM_JOINTS:1 + 3 * N_JOINTS:3]
    position = samples[:, 25:28]
    orientation = normalise_quaternions(samples[:, 28:32])
    angle = start_frame_angle(position[0])
    # Rows are vectors: v @ turn expresses a base-frame vector in the start frame.
    turn = rot_z(angle)
    travel = (position - position[0]) @ turn
    features[:, FINGER_ANGLES] = fingers - np.minimum.accumulate(fingers, axis=0)
    features[:, FINGER_OPENING] = np.maximum.accumulate(fingers, axis=0) - fingers
    features[:, TOOL_VELOCITY] = TRAVEL_VELOCITY_SECONDS * time_derivative(travel, samples[:, 0])
    features[:, POSITION] = travel
    # The rotation since the start in the base frame (q q0^-1), seen from the
    # start frame: the same for a motion made elsewhere or with the hand
    # turned, and reflected left for right by negating x and z.
    rotation = quaternion_multiply(orientation, quaternion_conjugate(orientation[0]))
    frame = z_turn(angle)
    features[:, ORIENTATION] = normalise_quaternions(quaternion_multiply(
        quaternion_multiply(quaternion_conjugate(frame), rotation), frame))
    return np.ascontiguousarray(features)


def mirror_features(features: np.ndarray) -> np.ndarray:
    """Travel features reflected left for right (lateral travel, velocity, turn).

    A reflection keeps every per-sample distance, so comparing the mirror of
    a with b is comparing a with the mirror of b.
    """
    mirrored = np.array(features, dtype=np.float64, order='C', copy=True)
    mirrored[:, list(LATERAL)] *= -1.0
    mirrored[:, [ORIENTATION.start, ORIENTATION.start + 2]] *= -1.0
    return mirrored
