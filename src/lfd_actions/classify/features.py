"""From raw samples to the feature rows the per-sample distance compares.

Two quirks of the real recordings are handled here, deliberately:

* The first sample of most demonstrations is stale (seconds older than the
  second, with the pose the arm had before recording began). It is dropped
  when its gap to the next sample is far larger than the typical gap.
* Joint positions wrap by 2 pi inside some demonstrations. They are unwrapped
  along time; the distance compares angles by their wrapped difference
  anyway, so a leftover turn never counts.

A primitive is a motion, not a place: by default positions, joint angles and
orientation are taken relative to the demonstration's first sample, so the
same lift started elsewhere in the workspace still looks like a lift.
Finger angles stay absolute because "hand open" and "hand closed" are states
that mean something on their own.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dataset import Demonstration, N_JOINTS

N_ARM_JOINTS = 6
N_FINGERS = N_JOINTS - N_ARM_JOINTS

# Columns of a feature row.
ARM_ANGLES = slice(0, 6)
FINGER_ANGLES = slice(6, 8)
VELOCITIES = slice(8, 16)
POSITION = slice(16, 19)
ORIENTATION = slice(19, 23)
N_FEATURES = 23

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
        orientation relative to the first (non-stale) sample.
    drop_stale_first: drop a stale first sample (see module docstring).
    """

    relative_to_start: bool = True
    drop_stale_first: bool = True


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


def quaternion_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of (x, y, z, w) quaternions, broadcasting over rows."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    ax, ay, az, aw = a[..., 0], a[..., 1], a[..., 2], a[..., 3]
    bx, by, bz, bw = b[..., 0], b[..., 1], b[..., 2], b[..., 3]
    product = np.empty(np.broadcast_shapes(a.shape, b.shape))
    product[..., 0] = aw * bx + ax * bw + ay * bz - az * by
    product[..., 1] = aw * by - ax * bz + ay * bw + az * bx
    product[..., 2] = aw * bz + ax * by - ay * bx + az * bw
    product[..., 3] = aw * bw - ax * bx - ay * by - az * bz
    return product


def quaternion_conjugate(q: np.ndarray) -> np.ndarray:
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def normalise_quaternions(q: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(q, axis=-1, keepdims=True)
    norms[norms == 0] = 1.0
    return q / norms


def features_from_samples(samples: np.ndarray, options: FeatureOptions = FeatureOptions()) -> np.ndarray:
    """Feature rows (n, 23), C-contiguous float64, from raw samples (n, 32).

    Columns: 6 arm joint angles (rad), 2 finger angles (rad), 8 joint
    velocities (rad/s), tool position (m), tool orientation (unit quaternion
    x, y, z, w).
    """
    samples = clean_samples(np.asarray(samples, dtype=np.float64), options)
    n = samples.shape[0]
    features = np.empty((n, N_FEATURES))
    if n == 0:
        return features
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
