"""Dynamic movement primitives in plain numpy: position (Ijspeert et al. 2013), orientation (Ude et al. 2014).

A DMP is a critically damped spring pulling the state to its goal, plus a
forcing term learned from one demonstration that fades with a phase ``x``
running from 1 to 0.01 over the demonstration's duration ``tau``::

    tau x'  = -alpha_x x
    tau z'  = alpha_z (beta_z (g - y) - z) + S f(x)         tau y' = z
    tau eta' = alpha_z (beta_z 2 log(g * conj(q)) - eta) + f_o(x)   tau q' = eta * q / 2

``f(x) = sum_i psi_i(x) w_i x / sum_i psi_i(x)`` with Gaussian bases spread
evenly in time. Played back with the demonstration's start and goal, the
DMP reproduces it; with another goal it keeps its shape. ``S`` is where
the variants differ: Ijspeert's per-axis ``diag(g - y0)`` blows a small
demonstrated offset up into a large one (a lift's 2 mm sideways drift
becomes the whole move if the new goal lies sideways); here ``S`` is the
similarity (rotation and uniform scale) taking the demonstrated
displacement to the new one, and the identity when either is too small to
have a direction. Scaling a displacement down by ``s`` thus scales the
whole path about its start by ``s`` exactly (the system is linear).

The forcing term depends on time only (the phase runs open loop), so a
rollout computes it for every step at once and integrates the spring in
closed form per step. Quaternions are (x, y, z, w), as in the dataset.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..rotations import (axis_angle_matrix, half_turn, normalise_quaternions, quaternion_conjugate,
                         quaternion_log, quaternion_multiply, unwrap_quaternions)

ALPHA_Z = 25.0
BETA_Z = ALPHA_Z / 4.0  # critically damped
PHASE_END = 0.01  # the phase at t = tau: the forcing term has faded
ALPHA_X = -math.log(PHASE_END)
N_BASIS = 40
RIDGE = 1e-6  # of the basis functions' Gram matrix's mean diagonal: keeps the fit well posed
# Beyond tau the spring alone finishes the move (critically damped, 1/e in 2 tau / alpha_z):
# a rollout runs on until it has settled (within SETTLED_DISTANCE of the goal and slower
# than SETTLED_SPEED), at most SETTLE more of tau.
SETTLE = 1.0  # of tau
SETTLED_DISTANCE = 0.002  # m or rad: what the tracking counts as arrived (tracking.SETTLED)
SETTLED_SPEED = 0.005  # m/s or rad/s
# Displacements shorter than this (m, rad) have no direction to rotate.
MIN_DIRECTED = 0.01


def _bases(duration: float, count: int) -> Tuple[np.ndarray, np.ndarray]:
    """Centres (in phase) and widths of ``count`` Gaussians spread evenly in time over ``duration``."""
    centres = np.exp(-ALPHA_X * np.linspace(0.0, 1.0, count))
    gaps = np.abs(np.diff(centres))
    gaps = np.append(gaps, gaps[-1])
    widths = 1.0 / (0.55 * gaps) ** 2
    return centres, widths


def _design(phase: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Rows ``psi_i(x) x / sum_i psi_i(x)`` for each phase value: the forcing term is this times w."""
    psi = np.exp(-widths[None, :] * (phase[:, None] - centres[None, :]) ** 2)
    return psi * phase[:, None] / np.maximum(psi.sum(axis=1, keepdims=True), 1e-300)


def _fit(phase: np.ndarray, targets: np.ndarray, centres: np.ndarray, widths: np.ndarray) -> np.ndarray:
    """Weights (count, d) minimising the forcing term's squared error, lightly regularised."""
    design = _design(phase, centres, widths)
    gram = design.T @ design
    ridge = RIDGE * max(float(np.trace(gram)) / len(gram), 1e-12)
    return np.linalg.solve(gram + ridge * np.eye(len(gram)), design.T @ targets)


def resample(times: np.ndarray, values: np.ndarray, dt: float) -> Tuple[np.ndarray, np.ndarray]:
    """``values`` (n, d) linearly interpolated onto an even grid of step ``dt`` from ``times[0]``."""
    times = np.asarray(times, dtype=np.float64) - float(times[0])
    grid = np.arange(0.0, times[-1] + 0.5 * dt, dt)
    grid[-1] = min(grid[-1], times[-1])
    return grid, np.column_stack([np.interp(grid, times, column) for column in np.asarray(values).T])


def similarity(demonstrated: np.ndarray, wanted: np.ndarray) -> np.ndarray:
    """The rotation and uniform scale taking ``demonstrated`` to ``wanted`` (3-vectors), or the identity."""
    demonstrated, wanted = np.asarray(demonstrated, float), np.asarray(wanted, float)
    length, new_length = float(np.linalg.norm(demonstrated)), float(np.linalg.norm(wanted))
    if length < MIN_DIRECTED or new_length < MIN_DIRECTED:
        return np.eye(3)
    a, b = demonstrated / length, wanted / new_length
    axis = np.cross(a, b)
    sine, cosine = float(np.linalg.norm(axis)), float(a @ b)
    if sine < 1e-9:
        rotation = np.eye(3) if cosine > 0 else half_turn(a)
    else:
        rotation = axis_angle_matrix(axis / sine, math.atan2(sine, cosine))
    return (new_length / length) * rotation


@dataclass
class PositionDMP:
    """A DMP of a d-dimensional state (tool position, finger angles), learned from one demonstration."""

    weights: np.ndarray  # (count, d)
    duration: float      # tau (s)
    start: np.ndarray    # y0 of the demonstration
    goal: np.ndarray     # g of the demonstration
    centres: np.ndarray
    widths: np.ndarray

    @classmethod
    def fit(cls, times: np.ndarray, values: np.ndarray, dt: float = 0.01,
            count: int = N_BASIS) -> 'PositionDMP':
        """Learn from samples ``values`` (n, d) at ``times`` (s, increasing)."""
        grid, values = resample(times, values, dt)
        duration = float(grid[-1])
        if duration <= 0 or len(grid) < 4:
            raise ValueError(f'a demonstration of {duration:.3f} s is too short to learn from')
        velocity = np.gradient(values, dt, axis=0)
        acceleration = np.gradient(velocity, dt, axis=0)
        start, goal = values[0].copy(), values[-1].copy()
        targets = (duration ** 2 * acceleration
                   - ALPHA_Z * (BETA_Z * (goal - values) - duration * velocity))
        centres, widths = _bases(duration, count)
        phase = np.exp(-ALPHA_X * grid / duration)
        return cls(_fit(phase, targets, centres, widths), duration, start, goal, centres, widths)

    def rollout(self, start: Optional[np.ndarray] = None, goal: Optional[np.ndarray] = None,
                duration: Optional[float] = None, dt: float = 0.01, scaling: str = 'similarity',
                forcing_scale: Optional[np.ndarray] = None):
        """Times, positions, velocities and accelerations from ``start`` to ``goal`` over ``duration``.

        ``scaling``: 'similarity' (3-D states: the forcing term rotated and
        scaled with the displacement) or 'none' (the forcing term as learned);
        ``forcing_scale`` (d x d) overrides both.
        """
        start = self.start if start is None else np.asarray(start, dtype=np.float64)
        goal = self.goal if goal is None else np.asarray(goal, dtype=np.float64)
        tau = self.duration if duration is None else float(duration)
        if forcing_scale is None:
            if scaling == 'similarity' and len(start) == 3:
                forcing_scale = similarity(self.goal - self.start, goal - start)
            else:
                forcing_scale = np.eye(len(start))
        times = np.arange(0.0, tau * (1.0 + SETTLE) + 0.5 * dt, dt)
        phase = np.exp(-ALPHA_X * times / tau)
        forcing = _design(phase, self.centres, self.widths) @ self.weights @ np.asarray(forcing_scale).T
        positions, velocities, accelerations = _integrate_spring(start, goal, forcing, tau, dt)
        n = _settled(times, tau, np.linalg.norm(goal - positions, axis=1), np.linalg.norm(velocities, axis=1))
        return times[:n], positions[:n], velocities[:n], accelerations[:n]


def _settled(times: np.ndarray, tau: float, distance: np.ndarray, speed: np.ndarray) -> int:
    """How many steps to keep: up to the first after ``tau`` at which the state has settled."""
    calm = (times >= tau) & (distance < SETTLED_DISTANCE) & (speed < SETTLED_SPEED)
    return int(np.argmax(calm)) + 1 if calm.any() else len(times)


def _integrate_spring(start, goal, forcing, tau, dt):
    """Semi-implicit Euler of ``tau z' = alpha (beta (g - y) - z) + f``, ``tau y' = z``."""
    n, d = forcing.shape
    positions, velocities, accelerations = np.empty((n, d)), np.empty((n, d)), np.empty((n, d))
    # Exact per step is not needed: dt is 100 times smaller than the spring's time constant.
    y, z = start.astype(np.float64).copy(), np.zeros(d)
    spring = ALPHA_Z * BETA_Z * goal
    for k in range(n):
        zdot = (spring - ALPHA_Z * BETA_Z * y - ALPHA_Z * z + forcing[k]) / tau
        positions[k], velocities[k], accelerations[k] = y, z / tau, zdot / tau
        z = z + zdot * dt
        y = y + z / tau * dt
    return positions, velocities, accelerations


# --- orientation ------------------------------------------------------------------------

@dataclass
class OrientationDMP:
    """Ude et al.'s quaternion DMP.

    The spring acts on ``2 log(g * conj(q))``, the angular velocity integrates on the sphere.
    """

    weights: np.ndarray  # (count, 3)
    duration: float
    start: np.ndarray
    goal: np.ndarray
    centres: np.ndarray
    widths: np.ndarray

    @classmethod
    def fit(cls, times: np.ndarray, quaternions: np.ndarray, dt: float = 0.01,
            count: int = N_BASIS) -> 'OrientationDMP':
        """Learn from unit quaternions (n, 4) at ``times``."""
        q = unwrap_quaternions(quaternions)
        grid, q = resample(times, q, dt)
        q = normalise_quaternions(q)
        duration = float(grid[-1])
        if duration <= 0 or len(grid) < 4:
            raise ValueError(f'a demonstration of {duration:.3f} s is too short to learn from')
        # Angular velocity (world frame) from neighbouring orientations.
        steps = quaternion_log(quaternion_multiply(q[1:], quaternion_conjugate(q[:-1]))) / dt
        omega = np.vstack([steps[:1], 0.5 * (steps[1:] + steps[:-1]), steps[-1:]])
        omega[0] = 0.0 if np.linalg.norm(steps[0]) < 1e-9 else omega[0]
        omega_dot = np.gradient(omega, dt, axis=0)
        start, goal = q[0].copy(), q[-1].copy()
        towards_goal = quaternion_log(quaternion_multiply(goal[None, :], quaternion_conjugate(q)))
        targets = duration ** 2 * omega_dot - ALPHA_Z * (BETA_Z * towards_goal - duration * omega)
        centres, widths = _bases(duration, count)
        phase = np.exp(-ALPHA_X * grid / duration)
        return cls(_fit(phase, targets, centres, widths), duration, start, goal, centres, widths)

    def rollout(self, start: Optional[np.ndarray] = None, goal: Optional[np.ndarray] = None,
                duration: Optional[float] = None, dt: float = 0.01, forcing_scale: float = 1.0):
        """Times, quaternions, angular velocities (rad/s, world frame) and their rates."""
        start = self.start if start is None else normalise_quaternions(np.asarray(start, float))
        goal = self.goal if goal is None else normalise_quaternions(np.asarray(goal, float))
        tau = self.duration if duration is None else float(duration)
        times = np.arange(0.0, tau * (1.0 + SETTLE) + 0.5 * dt, dt)
        phase = np.exp(-ALPHA_X * times / tau)
        forcing = forcing_scale * (_design(phase, self.centres, self.widths) @ self.weights)
        quaternions, omegas, omega_dots = _integrate_rotation(start, goal, forcing, tau, dt)
        away = np.linalg.norm(quaternion_log(quaternion_multiply(goal[None, :], quaternion_conjugate(quaternions))),
                              axis=1)
        n = _settled(times, tau, away, np.linalg.norm(omegas, axis=1))
        times, quaternions, omegas, omega_dots = times[:n], quaternions[:n], omegas[:n], omega_dots[:n]
        return times, quaternions, omegas, omega_dots


def _integrate_rotation(start, goal, forcing, tau, dt):
    """Semi-implicit Euler of Ude's system on plain floats (numpy is slow on single quaternions)."""
    n = len(forcing)
    quaternions, omegas, omega_dots = np.empty((n, 4)), np.empty((n, 3)), np.empty((n, 3))
    qx, qy, qz, qw = (float(v) for v in start)
    gx, gy, gz, gw = (float(v) for v in goal)
    ex = ey = ez = 0.0
    spring, damping = ALPHA_Z * BETA_Z, ALPHA_Z
    forces = forcing.tolist()
    for k in range(n):
        # g * conj(q), then its rotation vector (the shorter way round)
        rx = -gw * qx + gx * qw - gy * qz + gz * qy
        ry = -gw * qy + gx * qz + gy * qw - gz * qx
        rz = -gw * qz - gx * qy + gy * qx + gz * qw
        rw = gw * qw + gx * qx + gy * qy + gz * qz
        if rw < 0:
            rx, ry, rz, rw = -rx, -ry, -rz, -rw
        sine = math.sqrt(rx * rx + ry * ry + rz * rz)
        factor = 2.0 * math.atan2(sine, rw) / sine if sine > 1e-12 else 2.0
        fx, fy, fz = forces[k]
        dx = (spring * rx * factor - damping * ex + fx) / tau
        dy = (spring * ry * factor - damping * ey + fy) / tau
        dz = (spring * rz * factor - damping * ez + fz) / tau
        quaternions[k] = (qx, qy, qz, qw)
        omegas[k] = (ex / tau, ey / tau, ez / tau)
        omega_dots[k] = (dx / tau, dy / tau, dz / tau)
        ex, ey, ez = ex + dx * dt, ey + dy * dt, ez + dz * dt
        # q <- exp(omega dt / 2) * q
        vx, vy, vz = ex / tau * dt, ey / tau * dt, ez / tau * dt
        angle = math.sqrt(vx * vx + vy * vy + vz * vz)
        half = 0.5 * angle
        scale = math.sin(half) / angle if angle > 1e-12 else 0.5
        ax, ay, az, aw = vx * scale, vy * scale, vz * scale, math.cos(half)
        qx, qy, qz, qw = (aw * qx + ax * qw + ay * qz - az * qy,
                          aw * qy - ax * qz + ay * qw + az * qx,
                          aw * qz + ax * qy - ay * qx + az * qw,
                          aw * qw - ax * qx - ay * qy - az * qz)
        norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
        qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    return quaternions, omegas, omega_dots
