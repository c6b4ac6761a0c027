"""Recordings built from pieces of constant velocity: their change points are known.

Shared by the segmentation and live tests: ``recording`` from pieces, and
``stored_primitives``, three of each primitive made the same way.
"""
import numpy as np

from lfd_actions.classify.synthetic import FINGERS_CLOSED, FINGERS_OPEN, JOINTS_PER_METRE
from lfd_actions.dataset import Demonstration

RATE = 40.0
START_TOOL = np.array([0.3, -0.2, 0.4])
START_JOINTS = np.array([-1.4, -1.4, 0.6, -0.7, 1.8, 2.8])
ORIENTATION = np.array([0.614, 0.339, 0.388, 0.598]) / np.linalg.norm([0.614, 0.339, 0.388, 0.598])


def recording(pieces, noise=0.0, seed=0, stale=False):
    """A recording from pieces (seconds, tool velocity m/s, finger rate rad/s).

    Velocities are constant within a piece, so the change points are known:
    the cumulative durations. Joints follow the tool through the synthetic
    generator's linear map.
    """
    rng = np.random.default_rng(seed)
    velocity_rows, finger_rows = [], []
    for duration, velocity, finger_rate in pieces:
        count = int(round(duration * RATE))
        velocity_rows.append(np.repeat(np.asarray(velocity, dtype=float)[None, :], count, axis=0))
        finger_rows.append(np.full(count, float(finger_rate)))
    velocity = np.concatenate(velocity_rows)
    finger_rate = np.concatenate(finger_rows)
    n = velocity.shape[0]
    tool = START_TOOL + np.cumsum(velocity, axis=0) / RATE + rng.normal(scale=noise, size=(n, 3))
    fingers = FINGERS_CLOSED + np.cumsum(finger_rate) / RATE
    arm = START_JOINTS + (tool - START_TOOL) @ JOINTS_PER_METRE.T
    joints = np.concatenate([arm, fingers[:, None], fingers[:, None]], axis=1)
    times = 1.5e9 + np.arange(n) / RATE
    if stale:
        times[0] -= 20.0
    velocities = np.gradient(joints, times, axis=0)
    orientations = np.repeat(ORIENTATION[None, :], n, axis=0)
    return Demonstration.from_arrays(times, joints, velocities, np.zeros_like(joints), tool,
                                     orientations, source='test')


UP, FORWARD, SIDE = np.array([0, 0, 0.1]), np.array([0.1, 0, 0]), np.array([0, 0.1, 0])
STILL = np.zeros(3)


OPENING = (FINGERS_OPEN - FINGERS_CLOSED) / 0.8   # rad/s: the hand opens in 0.8 s


def lift(scale=1.0):
    """A piece: 0.2 m up, in 2 s times ``scale``."""
    return (2.0 * scale, UP / scale, 0)


def grasp(hold=0.6):
    """Pieces: the hand opens, holds open ``hold`` s with the arm still, and closes."""
    return [(0.8, STILL, OPENING), (hold, STILL, 0), (0.8, STILL, -OPENING)]


def stored_primitives():
    """Three of each primitive, 0.2 m each (a grasp: open, hold 0.6 s, close), labelled."""
    rest = [(0.5, STILL, 0)]
    stored = []
    for scale in (0.8, 1.0, 1.25):
        stored.append(('lift', rest + [lift(scale)] + rest))
        stored.append(('push', rest + [(2.0 * scale, FORWARD / scale, 0)] + rest))
        stored.append(('sweep', rest + [(2.0 * scale, SIDE / scale, 0)] + rest))
        stored.append(('grasp', rest + grasp(0.6 * scale) + rest))
    demos = []
    for index, (label, pieces) in enumerate(stored):
        demo = recording(pieces, noise=0.0001, seed=index)
        demo.label = label
        demos.append(demo)
    return demos
