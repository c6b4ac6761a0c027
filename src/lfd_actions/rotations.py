"""Rotations, in one place: unit quaternions, rotation matrices and rotation vectors (plain numpy).

Conventions, stated once for the whole package:

* a quaternion is (x, y, z, w), as the dataset and the drivers' tool poses
  hold it; products are Hamilton's, and q and -q are the same rotation;
* a rotation matrix is 3x3 and turns column vectors (``v' = R v``); a
  rotation of a frame's axes is active, as ``R`` takes the base frame's
  axes to the turned frame's columns;
* a rotation vector is the axis times the angle (rad): ``rotation_vector``
  is the log map of a matrix, ``rotation_matrix`` its exp map, and
  ``quaternion_log``/``quaternion_exp`` the same for quaternions.

The quaternion functions broadcast over leading axes (rows of samples);
the matrix functions take one matrix. ``rot_x``, ``rot_y``, ``rot_z`` and
``z_turn`` are turns about the base's axes.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np


# --- quaternions -------------------------------------------------------------------------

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
    """The inverse rotation of unit quaternions: (-x, -y, -z, w)."""
    return q * np.array([-1.0, -1.0, -1.0, 1.0])


def normalise_quaternions(q: np.ndarray) -> np.ndarray:
    """Quaternions scaled to unit length (a zero one is left zero)."""
    norms = np.linalg.norm(q, axis=-1, keepdims=True)
    norms[norms == 0] = 1.0
    return q / norms


def quaternion_log(q: np.ndarray) -> np.ndarray:
    """Rotation vectors (axis times angle, rad) of unit quaternions (x, y, z, w): ``2 log q``.

    The shorter way round: q and -q give the same vector.
    """
    q = np.asarray(q, dtype=np.float64)
    q = np.where(q[..., 3:4] < 0, -q, q)
    vector = q[..., :3]
    sine = np.linalg.norm(vector, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(sine, q[..., 3:4])
    factor = np.where(sine > 1e-12, angle / np.maximum(sine, 1e-300), 2.0)
    return vector * factor


def quaternion_exp(rotation_vector: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation vectors: ``exp(v / 2)``."""
    v = np.asarray(rotation_vector, dtype=np.float64)
    angle = np.linalg.norm(v, axis=-1, keepdims=True)
    half = 0.5 * angle
    factor = np.where(angle > 1e-12, np.sin(half) / np.maximum(angle, 1e-300), 0.5)
    return np.concatenate([v * factor, np.cos(half)], axis=-1)


def unwrap_quaternions(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (n, 4) with signs flipped so that neighbours lie on the same side."""
    q = normalise_quaternions(np.array(q, dtype=np.float64))
    for k in range(1, len(q)):
        if q[k] @ q[k - 1] < 0:
            q[k] = -q[k]
    return q


def z_turn(angle: float) -> np.ndarray:
    """The quaternion of a turn by ``angle`` (rad) about the vertical (z)."""
    return np.array([0.0, 0.0, np.sin(angle / 2), np.cos(angle / 2)])


# --- matrices ------------------------------------------------------------------------------

def matrix_to_quaternion(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w), w >= 0, of a 3x3 rotation matrix (Shepperd's method)."""
    m = np.asarray(rotation, dtype=np.float64)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0:
        s = 2.0 * np.sqrt(trace + 1.0)
        q = np.array([(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s,
                      (m[1, 0] - m[0, 1]) / s, 0.25 * s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array([0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s,
                      (m[2, 1] - m[1, 2]) / s])
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = np.array([(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s,
                      (m[0, 2] - m[2, 0]) / s])
    else:
        s = 2.0 * np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = np.array([(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s,
                      (m[1, 0] - m[0, 1]) / s])
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def quaternion_to_matrix(quaternion: Sequence[float]) -> np.ndarray:
    """3x3 rotation matrix of a quaternion (x, y, z, w); it need not be normalised."""
    x, y, z, w = np.asarray(quaternion, dtype=np.float64) / np.linalg.norm(quaternion)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternions_to_matrices(quaternions: np.ndarray) -> np.ndarray:
    """``quaternion_to_matrix`` of (n, 4) quaternions at once: (n, 3, 3)."""
    q = np.asarray(quaternions, dtype=np.float64)
    x, y, z, w = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], axis=1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], axis=1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], axis=1),
    ], axis=1)


def rotation_angle(a: np.ndarray, b: np.ndarray) -> float:
    """Angle (rad) of the rotation between two 3x3 rotation matrices."""
    cosine = (np.trace(np.asarray(a).T @ np.asarray(b)) - 1.0) / 2.0
    return float(np.arccos(np.clip(cosine, -1.0, 1.0)))


def rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis times angle (rad) of a 3x3 rotation matrix (the log map)."""
    angle = rotation_angle(np.eye(3), rotation)
    skew = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0],
                     rotation[1, 0] - rotation[0, 1]])
    if angle < 1e-9:
        return 0.5 * skew
    if np.pi - angle < 1e-6:
        # Near half a turn the skew part vanishes: take the axis from the diagonal.
        axis = np.sqrt(np.maximum((np.diag(rotation) + 1.0) / 2.0, 0.0))
        k = int(np.argmax(axis))
        axis[[i for i in range(3) if i != k]] *= np.sign(
            [rotation[k, i] + rotation[i, k] for i in range(3) if i != k])
        return angle * axis / np.linalg.norm(axis)
    return angle / (2.0 * np.sin(angle)) * skew


def rotation_vectors(rotations: np.ndarray) -> np.ndarray:
    """``rotation_vector`` of ``m`` rotation matrices (m, 3, 3) at once: (m, 3)."""
    cosine = (np.trace(rotations, axis1=1, axis2=2) - 1.0) / 2.0
    angle = np.arccos(np.clip(cosine, -1.0, 1.0))
    skew = np.stack([rotations[:, 2, 1] - rotations[:, 1, 2], rotations[:, 0, 2] - rotations[:, 2, 0],
                     rotations[:, 1, 0] - rotations[:, 0, 1]], axis=1)
    small = angle < 1e-9
    factor = np.where(small, 0.5, angle / (2.0 * np.sin(np.where(small, 1.0, angle))))
    vectors = factor[:, None] * skew
    for row in np.flatnonzero(np.pi - angle < 1e-6):
        vectors[row] = rotation_vector(rotations[row])
    return vectors


def axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    """The 3x3 rotation by ``angle`` (rad) about the unit vector ``axis`` (Rodrigues' formula)."""
    skew = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * skew + (1 - math.cos(angle)) * skew @ skew


def rotation_matrix(rotation_vector: np.ndarray) -> np.ndarray:
    """The 3x3 rotation matrix of an axis-angle vector (the exp map)."""
    angle = float(np.linalg.norm(rotation_vector))
    if angle < 1e-12:
        return np.eye(3)
    return axis_angle_matrix(rotation_vector / angle, angle)


def rotation_matrices(rotation_vectors: np.ndarray) -> np.ndarray:
    """``rotation_matrix`` of (n, 3) axis-angle vectors at once: (n, 3, 3)."""
    vectors = np.asarray(rotation_vectors, dtype=np.float64)
    angle = np.linalg.norm(vectors, axis=1)
    axis = vectors / np.where(angle < 1e-12, 1.0, angle)[:, None]
    skew = np.zeros((len(vectors), 3, 3))
    skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -axis[:, 2], axis[:, 1], -axis[:, 0]
    skew[:, 1, 0], skew[:, 2, 0], skew[:, 2, 1] = axis[:, 2], -axis[:, 1], axis[:, 0]
    return (np.eye(3)[None] + np.sin(angle)[:, None, None] * skew
            + (1 - np.cos(angle))[:, None, None] * skew @ skew)


def half_turn(direction: np.ndarray) -> np.ndarray:
    """A rotation by pi that takes the unit vector ``direction`` to its opposite."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(direction[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    axis = np.cross(direction, helper)
    axis /= np.linalg.norm(axis)
    return 2.0 * np.outer(axis, axis) - np.eye(3)


def rot_x(angle: float) -> np.ndarray:
    """The 3x3 turn by ``angle`` (rad) about x."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """The 3x3 turn by ``angle`` (rad) about y."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """The 3x3 turn by ``angle`` (rad) about z, the vertical."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
