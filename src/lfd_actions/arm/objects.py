"""The objects around the simulated arm: their poses and velocities, which one the hand holds, placing one.

``SceneObjects`` is given what it reads (the PyBullet module, the client,
the objects' bodies by name and the hand's grasp) by the simulation that
builds the world (``simulation.MicoSimulation``, which offers its methods
as its own). PyBullet is only touched by the thread that steps the
simulation.
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .grasp import Grasp
from .scene import ObjectState


class SceneObjects:
    """The scene's objects in one physics client, and the grasp that may hold one of them."""

    def __init__(self, pb, client: int, bodies: Dict[str, int], grasp: Grasp):
        self._pb, self.client, self.bodies, self.grasp = pb, client, bodies, grasp

    def pose(self, name: str) -> Tuple[np.ndarray, np.ndarray]:
        """Position and quaternion of a scene object (``table``, ``block_1``, ``bowl``, ...)."""
        position, orientation = self._pb.getBasePositionAndOrientation(self.bodies[name],
                                                                       physicsClientId=self.client)
        return np.array(position), np.array(orientation)

    @property
    def held(self) -> Optional[str]:
        """The object the hand grasps, or None."""
        return self.grasp.held

    def states(self) -> Dict[str, ObjectState]:
        """Every object but the table: pose, velocity and whether the hand holds it (stepping thread)."""
        pb, states = self._pb, {}
        for name, body in self.bodies.items():
            if name == 'table':
                continue
            position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
            linear, angular = pb.getBaseVelocity(body, physicsClientId=self.client)
            states[name] = ObjectState(np.array(position), np.array(orientation), np.array(linear),
                                       np.array(angular), held=name == self.grasp.held)
        return states

    def place(self, name: str, position: Sequence[float],
              orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0)) -> None:
        """Put an object at rest at a pose (stepping thread; tests and scripted scenes)."""
        if name == self.grasp.held:
            self.grasp.release()
        body = self.bodies[name]
        self._pb.resetBasePositionAndOrientation(body, list(position), list(orientation),
                                                 physicsClientId=self.client)
        self._pb.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        # A sleeping object would stay where it was put, even in the air.
        self._pb.changeDynamics(body, -1, activationState=self._pb.ACTIVATION_STATE_WAKE_UP,
                                physicsClientId=self.client)
