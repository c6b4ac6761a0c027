"""Kinematics of the Kinova MICO (6 DOF, 2 fingers), in the drivers' conventions.

Kinova's DH model chains six standard DH transforms
``T_i = RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)`` on the raw
actuator angles ``q`` (what the arm's firmware reports). The two driver
generations publish other angles on ``/joint_states``:

* the 2016 lab driver (``jaco``): ``j1 = 180 - q1``, ``j2 = q2 - 270``,
  ``j3 = 90 - q3``, ``j4 = 180 - q4``, ``j5 = 180 - q5``, ``j6 = 270 - q6``
  (degrees), fingers ``counts * 0.7 / 5000`` rad. Its joint *velocities*
  are the raw angle rates ``dq/dt`` (rad/s), not ``dj/dt``: on the real
  recordings the velocity of joints 1, 3, 4, 5, 6 has the opposite sign of
  the position's time derivative. Finger velocities are 0.
* Kinova's noetic driver (``kinova``): the raw angles themselves, in rad;
  fingers ``counts * 80 / 6800`` degrees.

The tool pose the drivers publish (``out/tool_position``, frame
``mico_link_base``) is the last DH frame itself: on the real demonstrations
the chain below reproduces the recorded position to a few micrometres
(median) and the recorded quaternion with no extra fixed rotation
(``test/integration/test_kinematics_real.py`` checks it).

Everything here is plain numpy, so the simulator, the tests and any node can
share it.
"""
from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..rotations import matrix_to_quaternion

# Kinova's DH parameters of the MICO (m, rad).
D1, D2, D3, D4, D5, D6, E2 = 0.2755, 0.29, 0.1233, 0.0741, 0.0741, 0.160, 0.0070
WRIST_HALF_ANGLE = np.radians(30.0)  # aa: half the 60 degree wrist angle
_SA, _S2A = np.sin(WRIST_HALF_ANGLE), np.sin(2 * WRIST_HALF_ANGLE)
D4B = D3 + _SA / _S2A * D4
D5B = _SA / _S2A * (D4 + D5)
D6B = _SA / _S2A * D5 + D6

# One row per joint: (a, d, alpha, sign, offset), theta_i = sign * q_i + offset.
DH_TABLE = (
    (0.0, D1, np.pi / 2, -1.0, 0.0),
    (D2, 0.0, np.pi, 1.0, -np.pi / 2),
    (0.0, -E2, np.pi / 2, 1.0, np.pi / 2),
    (0.0, -D4B, 2 * WRIST_HALF_ANGLE, 1.0, 0.0),
    (0.0, -D5B, 2 * WRIST_HALF_ANGLE, 1.0, -np.pi),
    (0.0, -D6B, np.pi, 1.0, np.pi / 2),
)
N_ARM = 6
# The shoulder: where joint 2 turns, on the base's vertical axis (m, mico_link_base).
SHOULDER = np.array([0.0, 0.0, D1])
# The table's columns, for building all six link transforms at once.
_DH_A, _DH_D, _DH_ALPHA, _DH_SIGN, _DH_OFFSET = (np.array(column) for column in zip(*DH_TABLE))
_DH_COS_ALPHA, _DH_SIN_ALPHA = np.cos(_DH_ALPHA), np.sin(_DH_ALPHA)

# The 2016 driver's joint states: j = RAW_TO_JOINT_OFFSET + RAW_TO_JOINT_SIGN * q.
RAW_TO_JOINT_SIGN = np.array([-1.0, 1.0, -1.0, -1.0, -1.0, -1.0])
RAW_TO_JOINT_OFFSET = np.radians([180.0, -270.0, 90.0, 180.0, 180.0, 270.0])

# Limits (raw angles; joints 1, 4, 5, 6 turn without end).
RAW_LOWER = np.array([-np.inf, np.radians(50.0), np.radians(35.0), -np.inf, -np.inf, -np.inf])
RAW_UPPER = np.array([np.inf, np.radians(310.0), np.radians(325.0), np.inf, np.inf, np.inf])
# Joint speeds the real arm reached (99.9th percentile of each group over
# test_set_1, test_set_2, demo_set and extra_set; the wrist joints top out at
# 62.9 deg/s): Kinova's documented 36 and 48 deg/s were exceeded by 4% of
# the real samples, and slowed the tool along x from home to 0.06 m/s at a
# command of 0.1 (test/integration/test_kinematics_real.py checks the rest).
MAX_JOINT_SPEED = np.radians([60.0, 60.0, 60.0, 63.0, 63.0, 63.0])  # rad/s
MAX_JOINT_TORQUE = np.array([40.0, 80.0, 40.0, 20.0, 20.0, 20.0])  # N m
FINGER_LOWER, FINGER_UPPER = 0.0, 1.51  # rad, finger joints

# A home pose in raw angles (rad), as MoveIt's MICO configuration names it.
HOME_RAW = np.array([4.80469, 2.92482, 1.002, 4.20319, 1.4458, 1.3233])


def joint_to_raw(joint_positions: Sequence[float]) -> np.ndarray:
    """Raw actuator angles (rad) from the 2016 driver's six arm joint positions."""
    joints = np.asarray(joint_positions, dtype=np.float64)[..., :N_ARM]
    return (joints - RAW_TO_JOINT_OFFSET) * RAW_TO_JOINT_SIGN


def raw_to_joint(raw_angles: Sequence[float]) -> np.ndarray:
    """The 2016 driver's arm joint positions (rad) from raw actuator angles (rad)."""
    raw = np.asarray(raw_angles, dtype=np.float64)[..., :N_ARM]
    return RAW_TO_JOINT_OFFSET + RAW_TO_JOINT_SIGN * raw


def joint_rates_to_raw(joint_rates: Sequence[float]) -> np.ndarray:
    """Raw angle rates dq/dt from joint-state rates dj/dt (what the 2016 driver publishes)."""
    return np.asarray(joint_rates, dtype=np.float64)[..., :N_ARM] * RAW_TO_JOINT_SIGN


JOINT_LOWER = np.where(RAW_TO_JOINT_SIGN > 0, raw_to_joint(RAW_LOWER), raw_to_joint(RAW_UPPER))
JOINT_UPPER = np.where(RAW_TO_JOINT_SIGN > 0, raw_to_joint(RAW_UPPER), raw_to_joint(RAW_LOWER))
HOME_JOINTS = raw_to_joint(HOME_RAW)


def dh_transform(theta: float, d: float, a: float, alpha: float) -> np.ndarray:
    """The standard DH transform RotZ(theta) TransZ(d) TransX(a) RotX(alpha)."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    return np.array([
        [ct, -st * ca, st * sa, a * ct],
        [st, ct * ca, -ct * sa, a * st],
        [0.0, sa, ca, d],
        [0.0, 0.0, 0.0, 1.0],
    ])


def raw_frames(raw_angles: Sequence[float]) -> List[np.ndarray]:
    """The base frame and the six DH frames (4x4, in ``mico_link_base``) for raw angles."""
    raw = np.asarray(raw_angles, dtype=np.float64)
    if raw.shape != (N_ARM,):
        raise ValueError(f'expected {N_ARM} raw joint angles, got shape {raw.shape}')
    # The six dh_transform matrices at once (the simulator asks at every
    # step): the same numbers as one dh_transform call per joint.
    theta = _DH_SIGN * raw + _DH_OFFSET
    ct, st = np.cos(theta), np.sin(theta)
    links = np.zeros((N_ARM, 4, 4))
    links[:, 0, 0], links[:, 0, 1], links[:, 0, 2], links[:, 0, 3] = (
        ct, -st * _DH_COS_ALPHA, st * _DH_SIN_ALPHA, _DH_A * ct)
    links[:, 1, 0], links[:, 1, 1], links[:, 1, 2], links[:, 1, 3] = (
        st, ct * _DH_COS_ALPHA, -ct * _DH_SIN_ALPHA, _DH_A * st)
    links[:, 2, 1], links[:, 2, 2], links[:, 2, 3] = _DH_SIN_ALPHA, _DH_COS_ALPHA, _DH_D
    links[:, 3, 3] = 1.0
    frames = [np.eye(4)]
    for link in links:
        frames.append(frames[-1] @ link)
    return frames


def tool_transform(joint_positions: Sequence[float]) -> np.ndarray:
    """The tool frame (4x4) in ``mico_link_base`` for the 2016 driver's joint positions."""
    return raw_frames(joint_to_raw(joint_positions))[-1]


def forward_kinematics(joint_positions: Sequence[float]) -> Tuple[np.ndarray, np.ndarray]:
    """Tool position (m) and orientation quaternion (x, y, z, w), as ``out/tool_position``.

    ``joint_positions`` are the 2016 driver's (six arm joints; extra entries,
    such as the fingers, are ignored).
    """
    transform = tool_transform(np.asarray(joint_positions, dtype=np.float64)[:N_ARM])
    return transform[:3, 3].copy(), matrix_to_quaternion(transform[:3, :3])


def jacobian(joint_positions: Sequence[float]) -> np.ndarray:
    """Geometric Jacobian (6x6) of the tool point w.r.t. the 2016 driver's joint angles.

    Rows are the linear (m/s) then angular (rad/s) velocity of the tool frame
    in ``mico_link_base``; column i is the effect of d j_i / dt. Joint i turns
    about the z axis of DH frame i-1, by ``d theta_i = sign_i dq_i`` and
    ``dq_i = RAW_TO_JOINT_SIGN_i dj_i``.
    """
    frames = raw_frames(joint_to_raw(np.asarray(joint_positions, dtype=np.float64)[:N_ARM]))
    tool = frames[-1][:3, 3]
    axes = np.array([frame[:3, 2] for frame in frames[:N_ARM]])
    arms = tool - np.array([frame[:3, 3] for frame in frames[:N_ARM]])
    # axis x arm, written out: numpy's cross is slow on such small arrays
    linear = np.column_stack([axes[:, 1] * arms[:, 2] - axes[:, 2] * arms[:, 1],
                              axes[:, 2] * arms[:, 0] - axes[:, 0] * arms[:, 2],
                              axes[:, 0] * arms[:, 1] - axes[:, 1] * arms[:, 0]])
    scale = _JACOBIAN_SIGNS[:, None]
    return np.concatenate([(scale * linear).T, (scale * axes).T])


_JACOBIAN_SIGNS = np.array([row[3] for row in DH_TABLE]) * RAW_TO_JOINT_SIGN


def damped_least_squares(jac: np.ndarray, twist: np.ndarray, threshold: float = 0.02,
                         max_damping: float = 0.04, keep_line: bool = False) -> np.ndarray:
    """Joint rates that best produce ``twist``, damped near singularities.

    Solves ``min |J qdot - twist|^2 + lambda^2 |qdot|^2`` through the SVD
    (``jac`` may have fewer columns than rows, for locked joints). The damping
    is 0 while the smallest singular value exceeds ``threshold`` and grows
    smoothly to ``max_damping`` as it falls to 0 (Nakamura's scheme), so the
    arm slows down near a singularity instead of demanding huge rates. On the
    real demonstrations the smallest singular value stays above 0.017 and
    above 0.027 in 95% of samples: the default threshold damps only the rare
    near-singular poses.

    With ``keep_line``, what cannot be done exactly is given up mostly along
    the twist, not across it. With fewer joints than the twist has
    dimensions (some locked at their limits) a miss across the commanded
    line costs ``LINE_WEIGHT`` (100) times one along it, so the tool slows
    down and stops on its line instead of sliding off it. Damped near a
    singularity, ``DAMPED_LINE_WEIGHT`` (3) times: the drift after the last
    command along -x from home falls from 3.2 to 0.9 mm, and the hand still
    goes on as far as before (at 10, it crept at the edge of the workspace
    along +y, 2 cm in a second; at 100, it stopped short of the block on the
    way from home to a grasp from above).
    """
    u, singular, vt = np.linalg.svd(jac, full_matrices=False)
    smallest = singular[-1]
    damping_sq = 0.0
    if smallest < threshold:
        damping_sq = (1.0 - (smallest / threshold) ** 2) * max_damping ** 2
    short = jac.shape[1] < jac.shape[0]
    if keep_line and (short or damping_sq > 0):
        weights = _line_weights(twist, LINE_WEIGHT if short else DAMPED_LINE_WEIGHT)
        if weights is not None:
            weighted = weights @ jac
            normal = weighted.T @ weighted + damping_sq * np.eye(jac.shape[1])
            return np.linalg.solve(normal, weighted.T @ (weights @ twist))
    gains = singular / (singular ** 2 + damping_sq)
    return vt.T @ (gains * (u.T @ twist))


# Plain least squares with a joint locked at its limit leaves the commanded
# line: from home straight down, joint 3 reaches its limit after 9 cm and the
# hand went 8 mm sideways in the 0.3 s after the last command (the driver's
# 0.25 s of carrying on); along -x from home the damping near the wrist's
# singular pose made 3.2 mm. Weighted (``keep_line``), it keeps to the line.
LINE_WEIGHT = 100.0
DAMPED_LINE_WEIGHT = 3.0
TWIST_LENGTH = 0.1  # m: a turn rate (rad/s) weighs as this lever arm moving (m/s)
_TWIST_METRIC = np.array([1.0, 1.0, 1.0, TWIST_LENGTH, TWIST_LENGTH, TWIST_LENGTH])


def _line_weights(twist: np.ndarray, line_weight: float) -> Optional[np.ndarray]:
    """W with |W e|^2 = |e along the twist|^2 + (line_weight |e across it|)^2 (None for no twist)."""
    scaled = np.asarray(twist, dtype=np.float64) * _TWIST_METRIC
    norm = float(np.linalg.norm(scaled))
    if norm == 0.0:
        return None
    along = scaled / norm
    weights = line_weight * np.eye(len(scaled)) - (line_weight - 1.0) * np.outer(along, along)
    return weights * _TWIST_METRIC  # the metric applied first: W' = W diag(metric)


def resolve_twist(joint_positions: Sequence[float], twist: Sequence[float], dt: float,
                  lower: Optional[np.ndarray] = None, upper: Optional[np.ndarray] = None,
                  max_speed: Optional[np.ndarray] = None, margin: float = 0.02) -> Tuple[np.ndarray, float]:
    """Joint rates (rad/s, 2016 convention) for a tool twist, within the arm's limits.

    ``twist`` is (vx, vy, vz, wx, wy, wz) in ``mico_link_base``. A joint that
    would come within ``margin`` (rad) of a position limit during ``dt`` while
    moving towards it is locked and the twist re-solved with the others,
    keeping the tool on its line (``damped_least_squares(keep_line=True)``):
    at a joint's limit the tool slows down and stops on the line the twist
    gives rather than sliding off it. If a rate then exceeds its joint's speed
    limit, all rates are scaled down together, so the tool keeps its
    direction and goes slower. Returns the rates and that scale (1 when
    nothing was limited).
    """
    lower = JOINT_LOWER if lower is None else lower
    upper = JOINT_UPPER if upper is None else upper
    max_speed = MAX_JOINT_SPEED if max_speed is None else max_speed
    positions = np.asarray(joint_positions, dtype=np.float64)[:N_ARM]
    wanted = np.asarray(twist, dtype=np.float64)
    jac = jacobian(positions)
    locked = np.zeros(N_ARM, dtype=bool)
    rates = np.zeros(N_ARM)
    for _ in range(N_ARM):
        free = ~locked
        rates = np.zeros(N_ARM)
        if free.any():
            rates[free] = damped_least_squares(jac[:, free], wanted, keep_line=True)
        after = positions + rates * dt
        hitting = free & (((after < lower + margin) & (rates < 0)) |
                          ((after > upper - margin) & (rates > 0)))
        if not hitting.any():
            break
        locked |= hitting
    peak = float(np.max(np.abs(rates) / max_speed))
    scale = 1.0 if peak <= 1.0 else 1.0 / peak
    return rates * scale, scale


# --- many poses at once (the kinematic model following many plans: perform.model) --------

def jacobians(joint_positions: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Tool frames (m, 4, 4) and geometric Jacobians (m, 6, 6) of ``m`` poses (m, 6), as ``tool_transform``
    and ``jacobian`` give them one pose at a time."""
    raw = joint_to_raw(np.asarray(joint_positions, dtype=np.float64))
    count = len(raw)
    theta = _DH_SIGN * raw + _DH_OFFSET
    ct, st = np.cos(theta), np.sin(theta)
    links = np.zeros((count, N_ARM, 4, 4))
    links[..., 0, 0], links[..., 0, 1] = ct, -st * _DH_COS_ALPHA
    links[..., 0, 2], links[..., 0, 3] = st * _DH_SIN_ALPHA, _DH_A * ct
    links[..., 1, 0], links[..., 1, 1] = st, ct * _DH_COS_ALPHA
    links[..., 1, 2], links[..., 1, 3] = -ct * _DH_SIN_ALPHA, _DH_A * st
    links[..., 2, 1], links[..., 2, 2], links[..., 2, 3] = _DH_SIN_ALPHA, _DH_COS_ALPHA, _DH_D
    links[..., 3, 3] = 1.0
    frames = np.empty((count, N_ARM + 1, 4, 4))
    frames[:, 0] = np.eye(4)
    for k in range(N_ARM):
        frames[:, k + 1] = frames[:, k] @ links[:, k]
    tool = frames[:, -1, :3, 3]
    axes = frames[:, :N_ARM, :3, 2]
    arms = tool[:, None, :] - frames[:, :N_ARM, :3, 3]
    linear = np.cross(axes, arms) * _JACOBIAN_SIGNS[None, :, None]
    return frames[:, -1], np.concatenate([linear.transpose(0, 2, 1),
                                          (axes * _JACOBIAN_SIGNS[None, :, None]).transpose(0, 2, 1)], axis=1)


def resolve_twists(joint_positions: np.ndarray, twists: np.ndarray, dt: float,
                   jacs: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``resolve_twist`` for ``m`` poses (m, 6) and twists (m, 6) at once: the rates (m, 6), each
    Jacobian's smallest singular value (``manipulability_floor``, m,), and how fast each twist needs its
    fastest joint, as a share of that joint's speed limit (m,: above 1, the rates were scaled down by it).

    The least squares of all at once; a pose whose rates would take a joint
    within the margin of a limit, or that is damped near a singularity, is
    resolved alone by ``resolve_twist`` (which locks the joint and keeps the
    tool on its line), the same numbers either way.
    """
    positions = np.asarray(joint_positions, dtype=np.float64)[:, :N_ARM]
    wanted = np.asarray(twists, dtype=np.float64)
    jacs = jacobians(positions)[1] if jacs is None else jacs
    u, singular, vt = np.linalg.svd(jacs, full_matrices=False)
    smallest = singular[:, -1]
    threshold, max_damping = 0.02, 0.04
    damping_sq = np.where(smallest < threshold, (1.0 - (smallest / threshold) ** 2) * max_damping ** 2, 0.0)
    gains = singular / (singular ** 2 + damping_sq[:, None])
    rates = np.einsum('mji,mj->mi', vt, gains * np.einsum('mji,mj->mi', u, wanted))
    after = positions + rates * dt
    margin = 0.02
    hitting = (((after < JOINT_LOWER + margin) & (rates < 0)) | ((after > JOINT_UPPER - margin) & (rates > 0))).any(1)
    peak = np.max(np.abs(rates) / MAX_JOINT_SPEED, axis=1)
    rates = rates * np.where(peak > 1.0, 1.0 / np.maximum(peak, 1e-300), 1.0)[:, None]
    for row in np.flatnonzero(hitting | (damping_sq > 0)):
        rates[row], scale = resolve_twist(positions[row], wanted[row], dt)
        peak[row] = 1.0 / scale if scale < 1.0 else float(np.max(np.abs(rates[row]) / MAX_JOINT_SPEED))
    return rates, smallest, peak


def manipulability_floor(joint_positions: Sequence[float]) -> float:
    """The smallest singular value of the Jacobian: near 0 at a singularity."""
    return float(np.linalg.svd(jacobian(joint_positions), compute_uv=False)[-1])


def approach_axis(rotation: np.ndarray) -> np.ndarray:
    """Where the hand points: the tool frame's z axis (from the wrist through the fingers)."""
    return rotation[:, 2]


def wrap_near(angles: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """``angles`` shifted by whole turns to lie within pi of ``reference``."""
    angles = np.asarray(angles, dtype=np.float64)
    return reference + (angles - reference + np.pi) % (2 * np.pi) - np.pi
