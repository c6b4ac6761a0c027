"""The per-sample distance between two feature rows, as the study defined it.

    d(a, b) = w_joint    * sum_i wrap|a_i - b_i|      (6 arm joint angles, rad)
            + w_finger   * sum_f |a_f - b_f|          (2 finger angles, rad)
            + w_velocity * sum_j |a_j - b_j|          (8 joint velocities, rad/s)
            + w_position * ||p_a - p_b||              (tool position, m)
            + w_orientation * angle(q_a, q_b)         (tool orientation, rad)

wrap|x| is the angle between two joint positions, in [0, pi]; angle(q_a, q_b)
is the rotation angle between two orientations, 2 acos |<q_a, q_b>|, so q and
-q are the same rotation. Efforts are never used.

The weights turn every term into "metres of tool travel" so none dominates by
its unit: a joint turning 1 rad moves the hand about 0.3 m (the MICO's typical
lever arm), the hand is about 0.15 m long, so a 1 rad turn of the tool sweeps
0.15 m, and a finger closing fully (1 rad) is worth 0.3 m per finger, about as
much as a push. Joint velocity gets 0.3 m per rad/s: without it (weight 0) the
velocities, which do separate fast pushes from slow sweeps, had no say at all,
and with it the visible data classify no worse (README, "Choosing the
weights").
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .features import ARM_ANGLES, FINGER_ANGLES, ORIENTATION, POSITION, VELOCITIES


@dataclass(frozen=True)
class DistanceWeights:
    """Weights of the per-sample distance's terms (units in the field names)."""

    joint: float = 0.3         # m per rad of arm joint angle
    finger: float = 0.3        # m per rad of finger angle
    velocity: float = 0.3      # m per rad/s of joint velocity
    position: float = 1.0      # per m of tool position
    orientation: float = 0.15  # m per rad of tool rotation

    def __post_init__(self):
        for name, value in asdict(self).items():
            if not np.isfinite(value) or value < 0:
                raise ValueError(f'weight {name} must be a finite number >= 0, got {value!r}')

    def as_array(self) -> np.ndarray:
        """The weights in the order the compiled kernels expect."""
        return np.array([self.joint, self.finger, self.velocity, self.position,
                         self.orientation], dtype=np.float64)


def wrapped_angle_difference(a, b):
    """|a - b| as an angle, in [0, pi]."""
    difference = np.abs(np.asarray(a) - np.asarray(b)) % (2 * np.pi)
    return np.minimum(difference, 2 * np.pi - difference)


def rotation_angle(qa, qb):
    """Rotation angle (rad) between unit quaternions, same for q and -q."""
    dot = np.abs(np.sum(np.asarray(qa) * np.asarray(qb), axis=-1))
    return 2.0 * np.arccos(np.clip(dot, 0.0, 1.0))


def cost_matrix(features_a: np.ndarray, features_b: np.ndarray,
                weights: DistanceWeights = DistanceWeights()) -> np.ndarray:
    """All per-sample distances, shape (n, m): the plain-numpy reference."""
    a = np.asarray(features_a)[:, None, :]
    b = np.asarray(features_b)[None, :, :]
    return (weights.joint * wrapped_angle_difference(a[..., ARM_ANGLES], b[..., ARM_ANGLES]).sum(-1)
            + weights.finger * np.abs(a[..., FINGER_ANGLES] - b[..., FINGER_ANGLES]).sum(-1)
            + weights.velocity * np.abs(a[..., VELOCITIES] - b[..., VELOCITIES]).sum(-1)
            + weights.position * np.linalg.norm(a[..., POSITION] - b[..., POSITION], axis=-1)
            + weights.orientation * rotation_angle(a[..., ORIENTATION], b[..., ORIENTATION]))


def sample_distance(row_a: np.ndarray, row_b: np.ndarray,
                    weights: DistanceWeights = DistanceWeights()) -> float:
    """The distance between two feature rows."""
    return float(cost_matrix(np.atleast_2d(row_a), np.atleast_2d(row_b), weights)[0, 0])
