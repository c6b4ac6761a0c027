"""Plans of scripted demonstrations: the four primitives as a person with the joystick makes them.

No ROS, no arm here: a plan is a list of phases (rests, moves, arcs, finger
motions) drawn from one ``numpy.random.Generator``; ``demonstrator`` carries
it out.

What the primitives look like was read off the real recordings
(``../shared/data/real``), not invented:

* **lift**: the closed hand rises 0.16-0.40 m at 0.075-0.12 m/s, keeping
  its orientation (real: 0.17-0.42 m, 0.08-0.12 m/s);
* **push**: the hand moves 0.15-0.30 m along where it points, level and a
  little down, at 0.08-0.14 m/s (real: 0.2-0.3 m along the hand, 1-4 cm
  lower at the end);
* **sweep**: the hand swings sideways across the workspace on an arc about
  the base, 1.4-2.8 rad at 0.2-0.33 rad/s, turning with the arc and drifting
  a little inwards. The real sweeps are such arcs (their orientation turns
  about the vertical by as much as their azimuth, mostly joint 1 moving),
  not straight lines;
* **grasp**: the hand opens (about 1.2 s at the real fingers' speed), waits,
  dips 0-2 cm, and closes again; the arm barely moves.

Each starts after a rest of 0.35-0.8 s and the recording ends just after
the motion, like the real ones. Speeds ease in and out over 0.15-0.35 s and
carry a slow random wobble (5-10% of the speed, as a thumb on a stick does).
Everything is drawn from one ``numpy.random.Generator``: a seed gives the
same plans. Start poses are drawn near the real ones: the home pose turned
about the base (on the right, or on the left for a quarter of the lifts,
pushes and grasps and half the sweeps, as in the lab), 0.28-0.5 m out and
0.2-0.6 m high. In a chain each primitive starts where the one before left
the hand; a chain in which the reach would cut a lift or a push to under
0.1 m (real lifts travel 0.165 m or more, pushes 0.186 m) is drawn again, as a person
leaves room for what comes next (``draw_chain``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import kinematics as kin
from ..rotations import quaternion_to_matrix, rot_z, rotation_matrix

PRIMITIVES = ('lift', 'push', 'sweep', 'grasp')
REACH = 0.62  # m from the shoulder: the hand stays inside it (the arm spans 0.69 m)
HOME_POSITION, _HOME_QUATERNION = kin.forward_kinematics(kin.HOME_JOINTS)
HOME_ROTATION = quaternion_to_matrix(_HOME_QUATERNION)
HOME_AZIMUTH = math.atan2(HOME_POSITION[1], HOME_POSITION[0])


def envelope(t: float, duration: float, ramp: float) -> float:
    """0 to 1 and back: raised-cosine ease-in and ease-out of ``ramp`` seconds."""
    if t <= 0.0 or t >= duration:
        return 0.0
    ramp = min(ramp, duration / 2)
    edge = min(t, duration - t)
    return 1.0 if edge >= ramp else 0.5 - 0.5 * math.cos(math.pi * edge / ramp)


def wobble(rng: np.random.Generator, duration: float, rate: float, scale: float,
           correlation: float = 0.4) -> np.ndarray:
    """A slow random velocity error (n, 3), standard deviation ``scale``: an Ornstein-Uhlenbeck walk."""
    count = max(1, int(math.ceil(duration * rate)) + 1)
    keep = math.exp(-1.0 / (rate * correlation))
    noise = rng.normal(0.0, scale * math.sqrt(1 - keep ** 2), (count, 3))
    values = np.empty((count, 3))
    values[0] = rng.normal(0.0, scale, 3)
    for k in range(1, count):
        values[k] = keep * values[k - 1] + noise[k]
    return values


# --- phases -------------------------------------------------------------------------

@dataclass
class Rest:
    """Hands off the joystick: nothing is sent."""

    duration: float


@dataclass
class Move:
    """A straight move at ``velocity`` (m/s), eased in and out, with a wobble."""

    duration: float
    velocity: np.ndarray
    ramp: float
    jitter: np.ndarray  # (n, 3) m/s at the command rate

    def twist(self, t: float, rate: float, position: np.ndarray) -> np.ndarray:
        scale = envelope(t, self.duration, self.ramp)
        wobble_now = self.jitter[min(int(t * rate), len(self.jitter) - 1)]
        return np.concatenate([(self.velocity + wobble_now) * scale, np.zeros(3)])


@dataclass
class Arc:
    """A swing about the base's vertical axis at ``omega`` (rad/s), hand turning with it."""

    duration: float
    omega: float
    radial_speed: float  # m/s, + outwards
    ramp: float
    jitter: np.ndarray

    def twist(self, t: float, rate: float, position: np.ndarray) -> np.ndarray:
        scale = envelope(t, self.duration, self.ramp)
        horizontal = np.array([position[0], position[1], 0.0])
        radius = max(np.linalg.norm(horizontal), 1e-6)
        tangential = self.omega * np.array([-position[1], position[0], 0.0])
        radial = self.radial_speed * horizontal / radius
        wobble_now = self.jitter[min(int(t * rate), len(self.jitter) - 1)]
        linear = (tangential + radial + wobble_now) * scale
        return np.concatenate([linear, [0.0, 0.0, self.omega * scale]])


@dataclass
class Fingers:
    """Open or close the hand through the fingers action, and wait for it."""

    goal: str  # 'open' or 'closed'
    duration: Optional[float] = None


@dataclass
class PrimitivePlan:
    label: str
    phases: List[object]
    parameters: Dict[str, float] = field(default_factory=dict)

    @property
    def moving_duration(self) -> float:
        return sum(p.duration for p in self.phases if isinstance(p, (Move, Arc)))


# --- planning -----------------------------------------------------------------------

def _room_along(position: np.ndarray, direction: np.ndarray, reach: float = REACH) -> float:
    """How far the hand can go from ``position`` along unit ``direction`` inside the reach sphere."""
    offset = position - kin.SHOULDER
    b = float(offset @ direction)
    c = float(offset @ offset) - reach ** 2
    disc = b * b - c
    return max(0.0, -b + math.sqrt(disc)) if disc > 0 else 0.0


def plan_primitive(label: str, rng: np.random.Generator, position: np.ndarray, rotation: np.ndarray,
                   rate: float, lead_rest: Tuple[float, float] = (0.35, 0.8),
                   ceiling: Optional[float] = None) -> PrimitivePlan:
    """A randomised plan of ``label`` starting from the hand at ``position``/``rotation``.

    ``ceiling`` (m) caps the height a lift ends at (``CHAIN_CEILING`` when
    more primitives follow it in a chain).

    It takes exactly one number from ``rng`` (the seed of its own generator),
    so the plans that follow do not depend on how this one turned out.
    """
    if label not in PRIMITIVES:
        raise ValueError(f'primitive must be one of {", ".join(PRIMITIVES)}, got {label!r}')
    rng = np.random.default_rng(int(rng.integers(2 ** 63)))
    position = np.asarray(position, dtype=np.float64)
    phases: List[object] = [Rest(float(rng.uniform(*lead_rest)))]
    ramp = float(rng.uniform(0.15, 0.35))
    tail = Rest(float(rng.uniform(0.0, 0.15)))
    if label == 'lift':
        speed = float(rng.uniform(0.075, 0.12))
        room = _room_along(position, np.array([0.0, 0.0, 1.0])) - 0.02
        if ceiling is not None:
            room = min(room, ceiling - position[2])
        distance = float(np.clip(rng.uniform(0.16, 0.40), 0.05, max(room, 0.05)))
        sideways = rng.normal(0.0, 0.03, 2) * speed
        velocity = np.array([sideways[0], sideways[1], speed])
        duration = distance / speed + ramp
        phases.append(Move(duration, velocity, ramp, wobble(rng, duration, rate, 0.06 * speed)))
        parameters = {'distance': distance, 'speed': speed}
    elif label == 'push':
        speed = float(rng.uniform(0.08, 0.14))
        pointing = kin.approach_axis(rotation).copy()
        pointing[2] = 0.0
        if np.linalg.norm(pointing) < 0.3:  # hand pointing up or down: push outwards instead
            pointing = np.array([position[0], position[1], 0.0])
        heading = math.atan2(pointing[1], pointing[0]) + float(rng.normal(0.0, 0.25))
        direction = np.array([math.cos(heading), math.sin(heading), 0.0])
        room = _room_along(position, direction) - 0.02
        distance = float(np.clip(rng.uniform(0.15, 0.30), 0.05, max(room, 0.05)))
        drop = float(rng.uniform(0.0, 0.035))
        duration = distance / speed + ramp
        velocity = direction * speed + np.array([0.0, 0.0, -drop / duration])
        phases.append(Move(duration, velocity, ramp, wobble(rng, duration, rate, 0.07 * speed)))
        parameters = {'distance': distance, 'speed': speed, 'heading': heading, 'drop': drop}
    elif label == 'sweep':
        azimuth = math.atan2(position[1], position[0])
        # Towards the other side: from the right (azimuth below the middle) anticlockwise.
        sign = 1.0 if azimuth < 0.3 else -1.0
        angle = float(rng.uniform(1.4, 2.8))
        omega = sign * float(rng.uniform(0.2, 0.33))
        duration = angle / abs(omega) + ramp
        radius = float(np.hypot(position[0], position[1]))
        inwards = float(np.clip(rng.uniform(-0.02, 0.15), -0.02, max(radius - 0.25, 0.0)))
        phases.append(Arc(duration, omega, -inwards / duration, ramp,
                          wobble(rng, duration, rate, 0.05 * abs(omega) * radius)))
        parameters = {'angle': angle, 'omega': omega, 'inwards': inwards}
    else:
        hold = float(rng.uniform(0.1, 0.6))
        dip = float(rng.uniform(0.0, 0.02))
        phases.append(Fingers('open'))
        if dip > 0.002:
            dip_speed = 0.02
            dip_ramp = 0.1
            duration = dip / dip_speed + dip_ramp
            phases.append(Move(duration, np.array([0.0, 0.0, -dip_speed]), dip_ramp,
                               wobble(rng, duration, rate, 0.1 * dip_speed)))
        phases.append(Rest(hold))
        phases.append(Fingers('closed'))
        parameters = {'hold': hold, 'dip': dip}
    phases.append(tail)
    return PrimitivePlan(label, phases, parameters)


# The real starts: a quarter of lifts, pushes and grasps on the left, half
# the sweeps (which go across the workspace, so their direction follows).
LEFT_SHARE = {'lift': 0.25, 'push': 0.25, 'sweep': 0.5, 'grasp': 0.25}


def start_sides(plan: Sequence[Sequence[str]], rng: np.random.Generator) -> List[bool]:
    """Whether each demonstration of ``plan`` starts on the left.

    Per primitive, the share of left starts is ``LEFT_SHARE`` (rounded) and
    their order is shuffled, so a few dozen demonstrations cover both sides
    as the real ones do, whatever the seed. Takes one number from ``rng``.
    """
    rng = np.random.default_rng(int(rng.integers(2 ** 63)))
    sides: Dict[str, List[bool]] = {}
    for label in sorted({labels[0] for labels in plan}):
        count = sum(1 for labels in plan if labels[0] == label)
        lefts = int(round(LEFT_SHARE.get(label, 0.25) * count))
        quota = [True] * lefts + [False] * (count - lefts)
        rng.shuffle(quota)
        sides[label] = quota
    return [sides[labels[0]].pop() for labels in plan]


RADIUS_RANGE = {'lift': (0.28, 0.42), 'push': (0.28, 0.38), 'sweep': (0.32, 0.5), 'grasp': (0.28, 0.5)}
HEIGHT_RANGE = {'lift': (0.2, 0.45), 'push': (0.2, 0.55), 'sweep': (0.2, 0.6), 'grasp': (0.2, 0.6)}
# In a chain, a lift ends no higher than this, so that what follows it
# (a push outwards above all) still has room inside the reach.
CHAIN_CEILING = 0.55
# The least travel of a lift and of a push in a chain: a chain that the reach
# would cut shorter is drawn again (``draw_chain``) and one that still stopped
# short is made again (``cut_short``). Below what ``plan_primitive`` draws at
# least (0.16 / 0.15 m): long chains would not fit the workspace otherwise.
MIN_TRAVEL = {'lift': 0.10, 'push': 0.10}
CHAIN_DRAWS = 200


def plan_start(labels, rng: np.random.Generator, left: Optional[bool] = None) -> Tuple[np.ndarray, np.ndarray]:
    """A start pose (position, rotation) near the real recordings' for a primitive or a chain.

    ``labels`` is one primitive or the chain's list; a chain starts where
    each of its primitives could (the ranges' overlap). ``left`` picks the
    side; None draws it with the first primitive's ``LEFT_SHARE``. Takes
    one number from ``rng``, like ``plan_primitive``.
    """
    labels = [labels] if isinstance(labels, str) else list(labels)
    rng = np.random.default_rng(int(rng.integers(2 ** 63)))
    draw = rng.uniform()
    if left is None:
        left = draw < LEFT_SHARE.get(labels[0], 0.25)
    turn = float(rng.uniform(1.3, 2.1) if left else rng.uniform(-0.6, 0.5))
    radius_range = (max(RADIUS_RANGE.get(label, (0.28, 0.45))[0] for label in labels),
                    min(RADIUS_RANGE.get(label, (0.28, 0.45))[1] for label in labels))
    height_range = (max(HEIGHT_RANGE.get(label, (0.2, 0.6))[0] for label in labels),
                    min(HEIGHT_RANGE.get(label, (0.2, 0.6))[1] for label in labels))
    radius = float(rng.uniform(*radius_range))
    height = float(rng.uniform(*height_range))
    azimuth = HOME_AZIMUTH + turn
    position = np.array([radius * math.cos(azimuth), radius * math.sin(azimuth), height])
    tilt = rng.normal(0.0, 0.04, 3)
    rotation = rotation_matrix(tilt) @ rot_z(turn) @ HOME_ROTATION
    return position, rotation


def lead_and_ceiling(index: int, count: int, pauses: bool):
    """The rest before primitive ``index`` of ``count`` in a recording, and its lift ceiling."""
    lead = (0.35, 0.8) if index == 0 else ((0.5, 1.5) if pauses else (0.0, 0.1))
    return lead, (CHAIN_CEILING if index + 1 < count else None)


def planned_end(plan: PrimitivePlan, position: np.ndarray,
                rotation: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Where ``plan`` leaves the hand, near enough to plan what follows (no wobble, no lag)."""
    values = plan.parameters
    position = np.array(position, dtype=np.float64)
    if plan.label == 'lift':
        return position + np.array([0.0, 0.0, values['distance']]), rotation
    if plan.label == 'push':
        heading, distance = values['heading'], values['distance']
        return position + np.array([distance * math.cos(heading), distance * math.sin(heading),
                                    -values['drop']]), rotation
    if plan.label == 'sweep':
        turn = math.copysign(values['angle'], values['omega'])
        azimuth = math.atan2(position[1], position[0]) + turn
        radius = float(np.hypot(position[0], position[1])) - values['inwards']
        return (np.array([radius * math.cos(azimuth), radius * math.sin(azimuth), position[2]]),
                rot_z(turn) @ rotation)
    return position - np.array([0.0, 0.0, values['dip']]), rotation


def chain_has_room(labels: Sequence[str], target: Tuple[np.ndarray, np.ndarray],
                   seeds: Sequence[int], pauses: bool, rate: float) -> bool:
    """Whether every lift and push of the chain gets its full travel (none cut short by the reach)."""
    position, rotation = target
    for index, (label, seed) in enumerate(zip(labels, seeds)):
        plan = plan_primitive(label, np.random.default_rng(seed), position, rotation, rate,
                              *lead_and_ceiling(index, len(labels), pauses))
        if plan.parameters.get('distance', math.inf) < MIN_TRAVEL.get(label, 0.0):
            return False
        position, rotation = planned_end(plan, position, rotation)
    return True


def draw_chain(labels: Sequence[str], rng: np.random.Generator, left: Optional[bool], pauses: bool,
               rate: float) -> Tuple[Tuple[np.ndarray, np.ndarray], List[int]]:
    """A start pose and the primitives' seeds for one demonstration.

    A person demonstrating a chain leaves room for what comes next: a chain
    in which the reach would cut a lift or a push short of its least travel
    (``MIN_TRAVEL``) is drawn again, up to ``CHAIN_DRAWS`` times (then the
    last draw is kept). A single primitive takes the first draw.
    """
    for _ in range(CHAIN_DRAWS):
        target = plan_start(labels, rng, left)
        seeds = [int(rng.integers(2 ** 63)) for _ in labels]
        if len(labels) == 1 or chain_has_room(labels, target, seeds, pauses, rate):
            break
    return target, seeds


def schedule(primitives: Sequence[str], count: int, chain: bool) -> List[List[str]]:
    """The demonstrations to make: ``count`` of each primitive, interleaved, or ``count`` chains."""
    for label in primitives:
        if label not in PRIMITIVES:
            raise ValueError(f'primitive must be one of {", ".join(PRIMITIVES)}, got {label!r}')
    if not primitives:
        raise ValueError('no primitives given')
    if chain:
        return [list(primitives) for _ in range(count)]
    return [[label] for _ in range(count) for label in primitives]
