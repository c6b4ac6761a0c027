"""The simulated arm's world: a PyBullet client, the arm's model and what stands around it.

The arm (``urdf/mico.urdf``) stands at the origin of the world, which is the
driver's ``mico_link_base`` frame, beside a table with a few blocks and a
bowl (``Scene``). ``build_world`` loads them into a physics client and looks
the arm's joints up by name; ``simulation.MicoSimulation`` moves the arm.
The client is created once by the caller (``connect``) and passed in, never
held globally, so tests can run several simulations side by side.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Dict, List, Tuple

import numpy as np

ARM_JOINTS = tuple(f'mico_joint_{i}' for i in range(1, 7))
FINGER_JOINTS = ('mico_joint_finger_1', 'mico_joint_finger_2')
TOOL_LINK = 'mico_end_effector'


def connect(gui: bool = False) -> int:
    """A new PyBullet physics client: headless (DIRECT) unless ``gui``."""
    import pybullet
    return pybullet.connect(pybullet.GUI if gui else pybullet.DIRECT)


def disconnect(client: int) -> None:
    import pybullet
    if pybullet.isConnected(physicsClientId=client):
        pybullet.disconnect(physicsClientId=client)


@dataclass(frozen=True)
class Scene:
    """The world around the arm; positions in ``mico_link_base`` (m).

    blocks: (x, y) of each cube standing on the table; bowl: (x, y) of the
    bowl, or empty for none. ``object_jitter`` moves each object by a random
    offset (standard deviation, m) drawn from the simulation's seed.
    """

    table: bool = True
    table_height: float = 0.0
    table_centre: Tuple[float, float] = (0.55, 0.0)
    table_size: Tuple[float, float] = (0.7, 1.4)
    blocks: Tuple[Tuple[float, float], ...] = ((0.45, -0.2), (0.45, 0.2))
    block_size: float = 0.05
    bowl: Tuple[float, ...] = (0.55, 0.0)
    object_jitter: float = 0.0

    def __post_init__(self):
        for index, block in enumerate(self.blocks):
            if not _is_point(block):
                raise ValueError(f'block {index} must be [x, y] in metres, got {block!r}')
        if not (_is_point(self.bowl) or (isinstance(self.bowl, (list, tuple)) and len(self.bowl) == 0)):
            raise ValueError(f'bowl must be [x, y] in metres or [] for none, got {self.bowl!r}')
        if not (0.005 <= self.block_size <= 0.3):
            raise ValueError(f'block_size must be 0.005 to 0.3 m, got {self.block_size!r}')


def _is_point(value) -> bool:
    try:
        return len(value) == 2 and all(math.isfinite(float(v)) for v in value)
    except (TypeError, ValueError):
        return False


@dataclass
class World:
    """What ``build_world`` made: PyBullet body ids and the arm's joint and link indices."""

    robot: int
    arm_indices: List[int]
    finger_indices: List[int]
    tool_link: int
    objects: Dict[str, int]      # 'table', 'block_1', ..., 'bowl'
    noise: np.random.Generator   # the joint-measurement noise's own stream


def build_world(pb, client: int, urdf_path: str, scene: Scene, seed: int, time_step: float) -> World:
    """Reset ``client``'s world and load the arm and ``scene`` into it.

    ``seed`` draws the objects' jitter and then seeds the noise stream, so
    that the same seed gives the same world and the same noise.
    """
    pb.resetSimulation(physicsClientId=client)
    pb.setGravity(0, 0, -9.81, physicsClientId=client)
    pb.setPhysicsEngineParameter(fixedTimeStep=time_step, numSolverIterations=30,
                                 deterministicOverlappingPairs=1, physicsClientId=client)
    rng = np.random.default_rng(seed)
    robot = pb.loadURDF(urdf_path, [0, 0, 0], useFixedBase=True,
                             flags=pb.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    indices = {pb.getJointInfo(robot, i, physicsClientId=client)[1].decode(): i
               for i in range(pb.getNumJoints(robot, physicsClientId=client))}
    links = {pb.getJointInfo(robot, i, physicsClientId=client)[12].decode(): i
             for i in range(pb.getNumJoints(robot, physicsClientId=client))}
    missing = [n for n in ARM_JOINTS + FINGER_JOINTS if n not in indices]
    if missing or TOOL_LINK not in links:
        raise ValueError(f'{urdf_path} lacks {", ".join(missing or [TOOL_LINK])}')
    arm_indices = [indices[n] for n in ARM_JOINTS]
    finger_indices = [indices[n] for n in FINGER_JOINTS]
    tool_link = links[TOOL_LINK]
    for index in arm_indices + finger_indices:
        pb.changeDynamics(robot, index, linearDamping=0, angularDamping=0, jointDamping=0.05,
                          physicsClientId=client)
    objects = {}
    top = scene.table_height
    if scene.table:
        half = [scene.table_size[0] / 2, scene.table_size[1] / 2, 0.02]
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.6, 0.45, 0.3, 1],
                                      physicsClientId=client)
        objects['table'] = pb.createMultiBody(
            0, shape, visual, [scene.table_centre[0], scene.table_centre[1], top - 0.02],
            physicsClientId=client)
    for number, (x, y) in enumerate(scene.blocks):
        dx, dy = rng.normal(0.0, scene.object_jitter, 2) if scene.object_jitter > 0 else (0.0, 0.0)
        half = [scene.block_size / 2] * 3
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=[0.8, 0.2, 0.2, 1],
                                      physicsClientId=client)
        body = pb.createMultiBody(0.1, shape, visual, [x + dx, y + dy, top + scene.block_size / 2],
                                  physicsClientId=client)
        pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
        objects[f'block_{number + 1}'] = body
    if scene.bowl:
        dx, dy = rng.normal(0.0, scene.object_jitter, 2) if scene.object_jitter > 0 else (0.0, 0.0)
        objects['bowl'] = _make_bowl(pb, client, scene.bowl[0] + dx, scene.bowl[1] + dy, top)
    noise = np.random.default_rng(rng.integers(2 ** 32))
    return World(robot, arm_indices, finger_indices, tool_link, objects, noise)


def _make_bowl(pb, client: int, x: float, y: float, top: float, radius: float = 0.08,
               height: float = 0.05, walls: int = 12) -> int:
    """A bowl: a disc and a ring of thin slabs, one rigid body."""
    kinds = [pb.GEOM_CYLINDER]
    sizes = {'radii': [radius], 'lengths': [0.006], 'halfExtents': [[0, 0, 0]]}
    positions = [[0, 0, 0.003]]
    orientations = [[0, 0, 0, 1]]
    chord = 2 * radius * math.sin(math.pi / walls) + 0.004
    for k in range(walls):
        angle = 2 * math.pi * k / walls
        kinds.append(pb.GEOM_BOX)
        sizes['radii'].append(0)
        sizes['lengths'].append(0)
        sizes['halfExtents'].append([0.003, chord / 2, height / 2])
        positions.append([radius * math.cos(angle), radius * math.sin(angle), height / 2])
        orientations.append(pb.getQuaternionFromEuler([0, 0, angle]))
    shape = pb.createCollisionShapeArray(kinds, radii=sizes['radii'], halfExtents=sizes['halfExtents'],
                                         lengths=sizes['lengths'], collisionFramePositions=positions,
                                         collisionFrameOrientations=orientations, physicsClientId=client)
    visual = pb.createVisualShapeArray(kinds, radii=sizes['radii'], halfExtents=sizes['halfExtents'],
                                       lengths=sizes['lengths'], visualFramePositions=positions,
                                       visualFrameOrientations=orientations, physicsClientId=client)
    body = pb.createMultiBody(0.3, shape, visual, [x, y, top], physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
    return body
