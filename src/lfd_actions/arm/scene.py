"""The simulated arm's world: a PyBullet client, the arm's model and what stands around it.

The arm (``urdf/mico.urdf``) stands at the origin of the world, which is the
driver's ``mico_link_base`` frame, beside a table with a few blocks, a
bowl and, for the study's pouring task, a cup of small spheres (``Scene``).
``build_world`` loads them into a physics client and looks the arm's joints
up by name; ``simulation.MicoSimulation`` moves the arm.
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
# The objects' shapes (m, kg); the study's detectors judge by the same numbers.
BOWL_RADIUS, BOWL_HEIGHT, BOWL_BASE = 0.08, 0.05, 0.006
CUP_RADIUS, CUP_HEIGHT, CUP_MASS = 0.025, 0.08, 0.1
SPHERE_RADIUS, SPHERE_MASS = 0.006, 0.002
BLOCK_MASS = 0.1
TABLE_THICKNESS = 0.04
RING_WALLS, WALL_THICKNESS = 12, 0.006  # a bowl's or cup's wall: this many slabs this thick
# The colours (r, g, b, a) the PyBullet window and the RViz markers (scene_markers) show.
TABLE_COLOUR = (0.6, 0.45, 0.3, 1.0)
BLOCK_COLOUR = (0.8, 0.2, 0.2, 1.0)
BOWL_COLOUR = (0.6, 0.6, 0.65, 1.0)
CUP_COLOUR = (0.2, 0.4, 0.8, 1.0)
SPHERE_COLOUR = (0.9, 0.8, 0.3, 1.0)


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
    bowl, or empty for none; cup: (x, y) of a cup holding ``spheres`` small
    spheres, or empty for none. ``object_jitter`` moves each object by a
    random offset (standard deviation, m) drawn from the simulation's seed.
    """

    table: bool = True
    table_height: float = 0.0
    table_centre: Tuple[float, float] = (0.55, 0.0)
    table_size: Tuple[float, float] = (0.7, 1.4)
    blocks: Tuple[Tuple[float, float], ...] = ((0.45, -0.2), (0.45, 0.2))
    block_size: float = 0.05
    bowl: Tuple[float, ...] = (0.55, 0.0)
    object_jitter: float = 0.0
    cup: Tuple[float, ...] = ()
    spheres: int = 0

    def __post_init__(self):
        for index, block in enumerate(self.blocks):
            if not _is_point(block):
                raise ValueError(f'block {index} must be [x, y] in metres, got {block!r}')
        if not (_is_point(self.bowl) or (isinstance(self.bowl, (list, tuple)) and len(self.bowl) == 0)):
            raise ValueError(f'bowl must be [x, y] in metres or [] for none, got {self.bowl!r}')
        if not (_is_point(self.cup) or (isinstance(self.cup, (list, tuple)) and len(self.cup) == 0)):
            raise ValueError(f'cup must be [x, y] in metres or [] for none, got {self.cup!r}')
        if not (isinstance(self.spheres, int) and 0 <= self.spheres <= SPHERES_IN_A_CUP):
            raise ValueError(f'spheres must be 0 to {SPHERES_IN_A_CUP}, got {self.spheres!r}')
        if self.spheres and not self.cup:
            raise ValueError('spheres need a cup to stand in')
        if not (0.005 <= self.block_size <= 0.3):
            raise ValueError(f'block_size must be 0.005 to 0.3 m, got {self.block_size!r}')


def _is_point(value) -> bool:
    try:
        return len(value) == 2 and all(math.isfinite(float(v)) for v in value)
    except (TypeError, ValueError):
        return False


SPHERES_IN_A_CUP = 60


@dataclass(frozen=True)
class ObjectState:
    """Where a scene object is and how it moves (``mico_link_base``; m, m/s, rad/s).

    ``held``: the hand grasps it (``grasp.Grasp``).
    """

    position: np.ndarray
    orientation: np.ndarray  # quaternion x, y, z, w
    linear_velocity: np.ndarray
    angular_velocity: np.ndarray
    held: bool = False

    @property
    def speed(self) -> float:
        return float(np.linalg.norm(self.linear_velocity))

    @property
    def tilt(self) -> float:
        """Angle between the object's z axis and the vertical (rad)."""
        x, y, _z, _w = self.orientation
        return float(np.arccos(np.clip(1.0 - 2.0 * (x * x + y * y), -1.0, 1.0)))


@dataclass
class World:
    """What ``build_world`` made: PyBullet body ids and the arm's joint and link indices."""

    robot: int
    arm_indices: List[int]
    finger_indices: List[int]
    tool_link: int
    objects: Dict[str, int]      # 'table', 'block_1', ..., 'bowl', 'cup', 'sphere_1', ...
    noise: np.random.Generator   # the joint-measurement noise's own stream
    hand_link: int = -1          # the link after joint 6, which the fingers hinge on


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
        half = [scene.table_size[0] / 2, scene.table_size[1] / 2, TABLE_THICKNESS / 2]
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=list(TABLE_COLOUR),
                                      physicsClientId=client)
        objects['table'] = pb.createMultiBody(
            0, shape, visual, [scene.table_centre[0], scene.table_centre[1], top - TABLE_THICKNESS / 2],
            physicsClientId=client)
    for number, (x, y) in enumerate(scene.blocks):
        dx, dy = rng.normal(0.0, scene.object_jitter, 2) if scene.object_jitter > 0 else (0.0, 0.0)
        half = [scene.block_size / 2] * 3
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=half, physicsClientId=client)
        visual = pb.createVisualShape(pb.GEOM_BOX, halfExtents=half, rgbaColor=list(BLOCK_COLOUR),
                                      physicsClientId=client)
        body = pb.createMultiBody(BLOCK_MASS, shape, visual, [x + dx, y + dy, top + scene.block_size / 2],
                                  physicsClientId=client)
        pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
        objects[f'block_{number + 1}'] = body
    if scene.bowl:
        dx, dy = rng.normal(0.0, scene.object_jitter, 2) if scene.object_jitter > 0 else (0.0, 0.0)
        objects['bowl'] = _make_bowl(pb, client, scene.bowl[0] + dx, scene.bowl[1] + dy, top)
    if scene.cup:
        # Drawn after the others, so that adding a cup moves no other object.
        dx, dy = rng.normal(0.0, scene.object_jitter, 2) if scene.object_jitter > 0 else (0.0, 0.0)
        x, y = scene.cup[0] + dx, scene.cup[1] + dy
        objects['cup'] = _make_ring(pb, client, x, y, top, CUP_RADIUS, CUP_HEIGHT, CUP_MASS, CUP_COLOUR)
        for number, (sx, sy, sz) in enumerate(_sphere_places(scene.spheres)):
            shape = pb.createCollisionShape(pb.GEOM_SPHERE, radius=SPHERE_RADIUS, physicsClientId=client)
            visual = pb.createVisualShape(pb.GEOM_SPHERE, radius=SPHERE_RADIUS,
                                          rgbaColor=list(SPHERE_COLOUR), physicsClientId=client)
            body = pb.createMultiBody(SPHERE_MASS, shape, visual, [x + sx, y + sy, top + sz],
                                      physicsClientId=client)
            pb.changeDynamics(body, -1, lateralFriction=0.5, rollingFriction=1e-4, physicsClientId=client)
            objects[f'sphere_{number + 1}'] = body
    for name, body in objects.items():
        if name != 'table':
            # An object left at rest sleeps (Bullet skips its contacts and
            # solver rows) until something awake touches it: half the cost
            # of a step of an arm at rest, and the arm itself never sleeps.
            pb.changeDynamics(body, -1, activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING,
                              physicsClientId=client)
    noise = np.random.default_rng(rng.integers(2 ** 32))
    hand_link = arm_indices[-1]
    return World(robot, arm_indices, finger_indices, tool_link, objects, noise, hand_link)


def _sphere_places(count: int) -> List[Tuple[float, float, float]]:
    """Where ``count`` spheres start in the cup: layers of a centre and a ring of six."""
    places: List[Tuple[float, float, float]] = []
    pitch = 2 * SPHERE_RADIUS + 0.001
    ring = pitch  # six around one, touching
    layer = 0
    while len(places) < count:
        z = BOWL_BASE + SPHERE_RADIUS + 0.001 + layer * pitch
        twist = (layer % 2) * math.pi / 6
        spots = [(0.0, 0.0)] + [(ring * math.cos(twist + k * math.pi / 3),
                                 ring * math.sin(twist + k * math.pi / 3)) for k in range(6)]
        places += [(sx, sy, z) for sx, sy in spots[:count - len(places)]]
        layer += 1
    return places


def _make_bowl(pb, client: int, x: float, y: float, top: float) -> int:
    return _make_ring(pb, client, x, y, top, BOWL_RADIUS, BOWL_HEIGHT, 0.3, BOWL_COLOUR)


@dataclass(frozen=True)
class Part:
    """One solid of a compound object, in the object's frame.

    ``kind`` 'cylinder' (size: radius, length) or 'box' (size: half extents).
    """

    kind: str
    size: Tuple[float, ...]
    position: Tuple[float, float, float]
    orientation: Tuple[float, float, float, float]  # quaternion x, y, z, w


def ring_parts(radius: float, height: float) -> List[Part]:
    """A bowl or a cup: a disc and a ring of ``RING_WALLS`` thin slabs."""
    parts = [Part('cylinder', (radius, BOWL_BASE), (0.0, 0.0, BOWL_BASE / 2), (0.0, 0.0, 0.0, 1.0))]
    chord = 2 * radius * math.sin(math.pi / RING_WALLS) + 0.004
    for k in range(RING_WALLS):
        angle = 2 * math.pi * k / RING_WALLS
        parts.append(Part('box', (WALL_THICKNESS / 2, chord / 2, height / 2),
                          (radius * math.cos(angle), radius * math.sin(angle), height / 2),
                          (0.0, 0.0, math.sin(angle / 2), math.cos(angle / 2))))
    return parts


def _make_ring(pb, client: int, x: float, y: float, top: float, radius: float, height: float,
               mass: float, colour: Tuple[float, ...]) -> int:
    """A bowl or a cup (``ring_parts``), one rigid body."""
    parts = ring_parts(radius, height)
    kinds = [pb.GEOM_CYLINDER if p.kind == 'cylinder' else pb.GEOM_BOX for p in parts]
    radii = [p.size[0] if p.kind == 'cylinder' else 0 for p in parts]
    lengths = [p.size[1] if p.kind == 'cylinder' else 0 for p in parts]
    half_extents = [list(p.size) if p.kind == 'box' else [0, 0, 0] for p in parts]
    positions = [list(p.position) for p in parts]
    orientations = [list(p.orientation) for p in parts]
    shape = pb.createCollisionShapeArray(kinds, radii=radii, halfExtents=half_extents,
                                         lengths=lengths, collisionFramePositions=positions,
                                         collisionFrameOrientations=orientations, physicsClientId=client)
    visual = pb.createVisualShapeArray(kinds, radii=radii, halfExtents=half_extents,
                                       lengths=lengths, visualFramePositions=positions,
                                       visualFrameOrientations=orientations,
                                       rgbaColors=[list(colour)] * len(kinds), physicsClientId=client)
    body = pb.createMultiBody(mass, shape, visual, [x, y, top], physicsClientId=client)
    pb.changeDynamics(body, -1, lateralFriction=0.8, physicsClientId=client)
    return body
