"""The simulated arm of the performing tests, keeping every twist it was sent."""
import os

import numpy as np

from lfd_actions.arm.simulation import MicoSimulation
from lfd_actions.perform.simulated import SimulatedArm

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))


class Watched(SimulatedArm):
    """The simulated arm, keeping every twist sent (time, twist)."""

    def __init__(self, sim):
        super().__init__(sim)
        self.sent = []

    def send_twist(self, twist):
        self.sent.append((self.now(), np.asarray(twist, dtype=float).copy()))
        super().send_twist(twist)


def watched_arm(client) -> Watched:
    """A ``Watched`` arm of the package's MICO model in the PyBullet ``client``."""
    return Watched(MicoSimulation(client, os.path.join(ROOT, 'urdf', 'mico.urdf')))
