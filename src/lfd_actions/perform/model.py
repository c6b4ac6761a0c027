"""Plans followed on the arm's kinematic model, one or many at once (no ROS here).

What ``primitive.kinematic_check`` asks of one plan and ``start.find_start``
of a hundred candidate starts: whether the joints can follow the tool
path, joint rates resolved from the planned twist plus feedback on the error
(as the firmware does: damped least squares, the joints' limits and speed
limits), at ``RATE``. A row fails when its tool comes more than
``tolerance`` off its reference, or when the arm comes near a singularity
(the Jacobian's smallest singular value below ``SINGULAR_FLOOR``, or below
nine tenths of where it began when it began lower: a row may leave a
singularity, not go deeper into one): there the
damping lets the model through, but the arm does not follow as the model
does (measured: plans the model followed within 5.5 mm through a
singularity were tracked 11 and 20 mm off on the simulator; docs/perform.md).
Failed rows are dropped as they fail, so the rows that can be followed cost
the most.
"""
from __future__ import annotations

from typing import Callable, Tuple

import numpy as np

from .. import rotations as rot
from ..arm import kinematics as kin

RATE = 25.0        # Hz of the model's steps
TOLERANCE = 0.004  # m off the plan: the arm cannot follow it
GAIN = 2.0 / 0.5   # 1/s of feedback on the pose error
SINGULAR_FLOOR = 0.012  # the Jacobian's smallest singular value the arm may come down to

# reference(step, rows) -> positions (r, 3), velocities (r, 3), rotations (r, 3, 3), angular
# velocities (r, 3) of those rows at that step, and whether each row is still under way (r,)
Reference = Callable[[int, np.ndarray], Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]


def follow(reference: Reference, joints: np.ndarray, steps: int, rate: float = RATE,
           tolerance: float = TOLERANCE, floor: float = SINGULAR_FLOOR
           ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Rows of references followed from ``joints`` (m, 6) over ``steps`` steps.

    Returns, per row, the step at which it failed (-1: followed), the worst
    error up to then (m), the joints where it ended (at the failure for a
    failed row), whether it failed at a singularity, and the most of its
    speed limit any joint was asked for (a share: above 1, the rates were
    scaled down to the limit and the tool slowed; up to the failure).
    """
    q = np.array(joints, dtype=np.float64)[:, :6]
    count = len(q)
    failed_at = np.full(count, -1)
    worst = np.zeros(count)
    singular = np.zeros(count, dtype=bool)
    needs = np.zeros(count)
    lowest = np.full(count, floor)  # each row's floor
    rows = np.arange(count)
    dt = 1.0 / rate
    for step in range(steps):
        if not len(rows):
            break
        positions, velocities, rotations, omegas, active = reference(step, rows)
        if not active.any():
            break
        rows, positions, velocities = rows[active], positions[active], velocities[active]
        rotations, omegas = rotations[active], omegas[active]
        tools, jacs = kin.jacobians(q[rows])
        error = positions - tools[:, :3, 3]
        worst[rows] = np.maximum(worst[rows], np.linalg.norm(error, axis=1))
        off = worst[rows] > tolerance
        if off.any():
            failed_at[rows[off]] = step
            keep = ~off
            rows, error, velocities, omegas = rows[keep], error[keep], velocities[keep], omegas[keep]
            rotations, tools, jacs = rotations[keep], tools[keep], jacs[keep]
            if not len(rows):
                break
        rotation_error = rot.rotation_vectors(rotations @ tools[:, :3, :3].transpose(0, 2, 1))
        twists = np.concatenate([velocities + GAIN * error, omegas + GAIN * rotation_error], axis=1)
        rates, smallest, need = kin.resolve_twists(q[rows], twists, dt, jacs)
        needs[rows] = np.maximum(needs[rows], need)
        if step == 0:
            lowest[rows] = np.minimum(floor, 0.9 * smallest)
        near = smallest < lowest[rows]
        if near.any():
            failed_at[rows[near]], singular[rows[near]] = step, True
            rows, rates = rows[~near], rates[~near]
        q[rows] = q[rows] + rates * dt
    return failed_at, worst, q, singular, needs


def problem(worst: float, seconds: float, singular: bool = False) -> str:
    """What a failed row means."""
    if singular:
        return f'the arm cannot follow it: it comes to a singularity after {seconds:.1f} s'
    return (f'the arm cannot follow it: {1000 * worst:.0f} mm off the plan after {seconds:.1f} s '
            '(a joint limit or a singularity)')
