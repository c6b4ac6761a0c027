"""What the simulation tells about the objects around the arm, and puts where asked.

A part of ``simulation.MicoSimulation`` (its base class), apart so that each
module stays short: the objects' poses and velocities, which one the hand
holds, and placing one at rest (for tests and scripted scenes). PyBullet is
only touched by the thread that steps the simulation.
"""
from __future__ import annotations

from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .scene import ObjectState


class ObjectAccess:
    """Object queries of a simulation with ``_pb``, ``client``, ``objects``, ``grasp``, ``_lock``, ``_inbox``."""

    def object_pose(self, name: str) -> Tuple[np.ndarray, np.ndarray]:
        """Position and quaternion of a scene object (``table``, ``block_1``, ``bowl``, ...)."""
        position, orientation = self._pb.getBasePositionAndOrientation(self.objects[name],
                                                                       physicsClientId=self.client)
        return np.array(position), np.array(orientation)

    @property
    def held_object(self) -> Optional[str]:
        """The object the hand grasps (``grasp``), or None."""
        return self.grasp.held

    def object_states(self) -> Dict[str, ObjectState]:
        """Every object but the table: pose, velocity and whether the hand holds it (stepping thread)."""
        pb, states = self._pb, {}
        for name, body in self.objects.items():
            if name == 'table':
                continue
            position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=self.client)
            linear, angular = pb.getBaseVelocity(body, physicsClientId=self.client)
            states[name] = ObjectState(np.array(position), np.array(orientation), np.array(linear),
                                       np.array(angular), held=name == self.grasp.held)
        return states

    def place_object(self, name: str, position: Sequence[float],
                     orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0)) -> None:
        """Put an object at rest at a pose (stepping thread; tests and scripted scenes)."""
        if name == self.grasp.held:
            self.grasp.release()
        body = self.objects[name]
        self._pb.resetBasePositionAndOrientation(body, list(position), list(orientation),
                                                 physicsClientId=self.client)
        self._pb.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0], physicsClientId=self.client)
        # A sleeping object would stay where it was put, even in the air.
        self._pb.changeDynamics(body, -1, activationState=self._pb.ACTIVATION_STATE_WAKE_UP,
                                physicsClientId=self.client)

    def take_events(self) -> List[str]:
        """What the grasp did since the last call (any thread), oldest first."""
        with self._lock:
            events, self._inbox.events = self._inbox.events, []
        return events
