"""The simulated hand's grip: an object squeezed by both fingers moves with the hand.

The fingers, their friction and their motors are physics, and they do close
on an object and lift it by friction alone. But PyBullet touches a box
phalanx to a block at a point or along one edge, so a block held that way
pivots about the line between the two contacts and, carried at full speed,
swings round or slips out; a real MICO's rubber pads touch over an area.
So the hand adds a grasp constraint, engaged only while the grip is real:

* it engages on an object (anything that moves: blocks, the bowl, the cup,
  the spheres) when **both** fingers touch it, each pressing with at least
  ``SQUEEZE_FORCE``, and both are squeezing (their goal lies beyond where
  they are, ``SQUEEZE_MARGIN``): the object is fixed to the hand where it
  is, so nothing jumps;
* its force is capped (``HOLD_FORCE``: about what the pads' friction, 1.0,
  holds under the two fingers' squeeze of some 23 N each: 2 N m at a
  contact about 85 mm from the hinge), so an object that hits something
  hard enough is torn away as it would slip;
* it is released at once when either finger's goal opens (lies more than
  ``OPEN_MARGIN`` short of where the finger is), and when either finger has
  lost contact for ``RELEASE_AFTER`` (a short debounce, as the contact solver
  may drop a contact for a step). Fingers told to stop where they are (a
  goal cancelled, or replaced by the next one, as the driver's action does)
  keep holding, as a real hand stopped on an object does: a stopped finger
  overshoots its goal by up to some 8 mrad, and the smallest opening a
  driver is asked for (a D-pad step, 600 counts) is 84 mrad.

``Grasp.update`` runs once per control period of the simulation.
"""
from __future__ import annotations

from typing import Dict, Optional, Sequence, Set

import numpy as np

SQUEEZE_FORCE = 1.0  # N, normal force each finger must press with
SQUEEZE_MARGIN = 0.005  # rad, the finger goal beyond the finger: squeezing
OPEN_MARGIN = 0.03  # rad, the finger goal short of the finger: opening
HOLD_FORCE = 50.0  # N, most the constraint may pull with
RELEASE_AFTER = 0.02  # s without contact of one finger: released
FINGER_FRICTION = 1.0  # the pads' lateral friction (rubber on wood or plastic)


class Grasp:
    """Which object the hand holds, engaged and released by the rules above."""

    def __init__(self, pb, client: int, robot: int, hand_link: int, finger_links: Sequence[int],
                 objects: Dict[str, int], enabled: bool = True):
        self._pb, self._client = pb, client
        self._robot, self._hand = robot, hand_link
        self._fingers = list(finger_links)
        self._names = {body: name for name, body in objects.items()
                       if pb.getDynamicsInfo(body, -1, physicsClientId=client)[0] > 0}
        self.enabled = enabled
        self.held: Optional[str] = None
        self.grasps = 0  # how many times a grasp engaged
        self._constraint: Optional[int] = None
        self._lost_for = 0.0
        for link in self._fingers:
            pb.changeDynamics(robot, link, lateralFriction=FINGER_FRICTION, physicsClientId=client)

    def update(self, squeezing: Sequence[bool], opening: Sequence[bool], dt: float) -> Optional[str]:
        """One check, given per finger whether it squeezes and whether it opens (the
        functions below): 'grasped NAME', 'released NAME' or None."""
        if not self.enabled:
            return None
        if self.held is not None:
            if any(opening):
                return self.release()
            body = self._body(self.held)
            touching = [self._pressing(link, 0.0) for link in self._fingers]
            if all(body in found for found in touching):
                self._lost_for = 0.0
                return None
            self._lost_for += dt
            return self.release() if self._lost_for >= RELEASE_AFTER - 1e-9 else None
        if not all(squeezing):
            return None
        touching = [self._pressing(link, SQUEEZE_FORCE) for link in self._fingers]
        both = set.intersection(*touching) if touching else set()
        if not both:
            return None
        body = min(both)  # several at once (spheres): any one, the same every run
        self._engage(body)
        return f'grasped {self.held}'

    def release(self) -> Optional[str]:
        """Let go of what the hand holds (the fingers' goal opened, or the world was reset)."""
        if self.held is None:
            return None
        name, self.held = self.held, None
        if self._constraint is not None:
            self._pb.removeConstraint(self._constraint, physicsClientId=self._client)
            self._constraint = None
        self._lost_for = 0.0
        return f'released {name}'

    def _pressing(self, link: int, least: float) -> Set[int]:
        """Bodies this finger touches, pressing on each with at least ``least`` (N)."""
        forces: Dict[int, float] = {}
        for contact in self._pb.getContactPoints(bodyA=self._robot, linkIndexA=link,
                                                 physicsClientId=self._client):
            body = contact[2]
            if body in self._names:
                forces[body] = forces.get(body, 0.0) + contact[9]
        return {body for body, force in forces.items() if force >= least}

    def _body(self, name: str) -> int:
        return next(body for body, known in self._names.items() if known == name)

    def _engage(self, body: int) -> None:
        pb, client = self._pb, self._client
        # The constraint's frames are relative to the centres of mass: the
        # hand link's (getLinkState 0, 1) and the object's base.
        hand_position, hand_orientation = pb.getLinkState(self._robot, self._hand,
                                                          physicsClientId=client)[:2]
        position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
        inverse = pb.invertTransform(hand_position, hand_orientation)
        relative_position, relative_orientation = pb.multiplyTransforms(
            inverse[0], inverse[1], position, orientation)
        self._constraint = pb.createConstraint(
            self._robot, self._hand, body, -1, pb.JOINT_FIXED, [0, 0, 0],
            parentFramePosition=relative_position, childFramePosition=[0, 0, 0],
            parentFrameOrientation=relative_orientation, physicsClientId=client)
        pb.changeConstraint(self._constraint, maxForce=HOLD_FORCE, physicsClientId=client)
        self.held = self._names[body]
        self.grasps += 1
        self._lost_for = 0.0


def squeezing(goal: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Per finger: is its goal further closed than the finger is (it pushes on)?"""
    return np.asarray(goal) > np.asarray(angles) + SQUEEZE_MARGIN


def opening(goal: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Per finger: is its goal further open than the finger is (it lets go)?"""
    return np.asarray(goal) < np.asarray(angles) - OPEN_MARGIN
