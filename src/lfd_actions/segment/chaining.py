"""Join single-primitive demonstrations into one recording, ground truth known.

Group recordings with known parts are rare (the real ones have no labels),
so the segmenter is measured on recordings built from labelled primitives:

* each primitive's stale first sample is dropped;
* between two primitives the arm eases off smoothly: over ``transition``
  seconds the tool and joints carry on with the previous primitive's final
  velocity, decaying linearly to zero (so positions and velocities have no
  jump), while the fingers move with a minimum-jerk profile to where the
  next primitive's fingers start;
* optionally the arm then rests for ``pause`` seconds;
* the next primitive is moved so that it starts exactly where the arm is,
  as if made there: turned about the base's vertical axis to the arm's
  azimuth and shifted out or up (tool positions and orientations), arm joint
  angles shifted by a constant, the hand turned by a constant rotation of
  its own so that the orientation carries on, times shifted. So its travel
  seen from where it starts (``features.travel_features``) is what it was
  alone.

Without pauses, each primitive's own leading and trailing rest can be cut
off first (``trim_rest``), so the arm never stops for long between parts:
the hard case of a person who goes from one primitive straight to the next.

The truth about a boundary is an interval: from the previous primitive's
last sample to the next one's first. A cut anywhere in it is right (in a
pause nothing happens that belongs to either part).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..classify.features import FeatureOptions, clean_samples, start_frame_angle
from ..dataset import Demonstration, GROUP_SEPARATOR
from ..rotations import normalise_quaternions, quaternion_conjugate, quaternion_multiply, rot_z, z_turn
from .motion import analyse_motion
from .options import SegmentationOptions

TRANSITION = 0.2  # s


@dataclass
class Chain:
    """A recording of several primitives and where each one begins and ends.

    ``boundaries``: for each join, (last time of the previous primitive,
    first time of the next), on the recording's clock.
    ``parts``: sample ranges [start, end) of each primitive's own samples.
    ``sources``: each primitive's ``source`` (where it was read from).
    """

    demo: Demonstration
    boundaries: List[Tuple[float, float]] = field(default_factory=list)
    parts: List[Tuple[int, int]] = field(default_factory=list)
    sources: List[str] = field(default_factory=list)    # where each primitive came from

    @property
    def labels(self) -> List[str]:
        return self.demo.labels


def _median_interval(times: np.ndarray) -> float:
    gaps = np.diff(times)
    gaps = gaps[gaps > 0]
    return float(np.median(gaps)) if gaps.size else 0.025


def trim_rest(demo: Demonstration, keep: float = 0.0, options=None) -> Demonstration:
    """``demo`` without its leading and trailing rest (keeping ``keep`` seconds of each).

    Rest is what ``motion.analyse_motion`` calls still; a recording that
    never moves is returned unchanged.
    """
    motion = analyse_motion(demo, options or SegmentationOptions())
    moving = np.flatnonzero(motion.moving)
    if moving.size == 0:
        return demo
    times = demo.times
    start, stop = int(moving[0]), int(moving[-1]) + 1
    while start > motion.first and times[int(moving[0])] - times[start - 1] <= keep + 1e-9:
        start -= 1
    while stop < len(demo) and times[stop] - times[int(moving[-1])] <= keep + 1e-9:
        stop += 1
    start = max(start, motion.first)
    return Demonstration(demo.samples[start:stop].copy(), demo.label, demo.source)


def _rates(samples: np.ndarray, columns, angles: bool = False, span: int = 3) -> np.ndarray:
    """Final rate of change of some columns, over the last ``span`` intervals.

    With ``angles`` a change is taken modulo 2 pi (joint positions wrap).
    """
    n = samples.shape[0]
    h = min(span, n - 1)
    width = samples[:, columns].shape[1]
    if h < 1:
        return np.zeros(width)
    elapsed = samples[-1, 0] - samples[-1 - h, 0]
    if elapsed <= 0:
        return np.zeros(width)
    change = samples[-1, columns] - samples[-1 - h, columns]
    if angles:
        change = (change + np.pi) % (2 * np.pi) - np.pi
    return change / elapsed


ARM = slice(1, 19, 3)          # arm joint positions (6)
FINGERS = slice(19, 25, 3)     # finger positions (2)
VELOCITIES = slice(2, 26, 3)
TOOL = slice(25, 28)
ORIENTATION = slice(28, 32)


def _transition(last: np.ndarray, previous: np.ndarray, fingers_to: np.ndarray,
                count: int, interval: float) -> np.ndarray:
    """``count`` samples easing the arm from ``last`` (moving) to rest."""
    tool_rate = _rates(previous, TOOL)
    arm_rate = _rates(previous, ARM, angles=True)
    duration = count * interval
    rows = np.repeat(last[-1][None, :], count, axis=0)
    for k in range(count):
        u = (k + 1) / count
        travelled = duration * (u - 0.5 * u * u)   # integral of a linearly decaying velocity
        rows[k, 0] = last[-1, 0] + (k + 1) * interval
        rows[k, TOOL] = last[-1, TOOL] + tool_rate * travelled
        rows[k, ARM] = last[-1, ARM] + arm_rate * travelled
        rows[k, VELOCITIES] = last[-1, VELOCITIES] * (1.0 - u)
        ease = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5
        rows[k, FINGERS] = last[-1, FINGERS] + (fingers_to - last[-1, FINGERS]) * ease
    return rows


def _rest(last: np.ndarray, count: int, interval: float) -> np.ndarray:
    rows = np.repeat(last[None, :], count, axis=0)
    rows[:, 0] = last[0] + interval * np.arange(1, count + 1)
    rows[:, VELOCITIES] = 0.0
    return rows


def _shifted(samples: np.ndarray, anchor: np.ndarray, interval: float) -> np.ndarray:
    """``samples`` moved so that their first sample continues from ``anchor``."""
    moved = samples.copy()
    moved[:, 0] = samples[:, 0] - samples[0, 0] + anchor[0] + interval
    angle = start_frame_angle(anchor[TOOL]) - start_frame_angle(samples[0, TOOL])
    turned = samples[:, TOOL] @ rot_z(angle).T
    moved[:, TOOL] = turned + (anchor[TOOL] - turned[0])
    moved[:, ARM] += anchor[ARM] - samples[0, ARM]
    base_turn = z_turn(angle)
    orientations = quaternion_multiply(base_turn[None, :], normalise_quaternions(samples[:, ORIENTATION]))
    target = normalise_quaternions(anchor[ORIENTATION][None, :])[0]
    # The hand's own turn (on the right) that makes the orientation carry on.
    hand_turn = quaternion_multiply(quaternion_conjugate(orientations[0]), target)
    moved[:, ORIENTATION] = quaternion_multiply(orientations, hand_turn[None, :])
    return moved


def chain(demos: Sequence[Demonstration], transition: float = TRANSITION,
          pauses: Optional[Sequence[float]] = None, source: str = 'chain') -> Chain:
    """One recording of ``demos`` in a row, labelled ``a|b|c`` by construction.

    ``pauses[i]`` (seconds, default 0) is the rest after the i-th join's
    transition. Every demonstration must be labelled with a single label.
    """
    if not demos:
        raise ValueError('nothing to chain')
    for demo in demos:
        if not demo.label or GROUP_SEPARATOR in demo.label:
            raise ValueError(f'demonstration {demo.source} must have one label to be chained, '
                             f'got {demo.label!r}')
    pauses = list(pauses) if pauses is not None else [0.0] * (len(demos) - 1)
    if len(pauses) != len(demos) - 1:
        raise ValueError(f'{len(demos)} demonstrations need {len(demos) - 1} pauses, got {len(pauses)}')
    parts = [clean_samples(d.samples, FeatureOptions()) for d in demos]
    for demo, part in zip(demos, parts):
        if part.shape[0] < 2:
            raise ValueError(f'demonstration {demo.source} has fewer than 2 samples')
    pieces = [parts[0].copy()]
    ranges = [(0, parts[0].shape[0])]
    boundaries = []
    length = parts[0].shape[0]
    for part, pause in zip(parts[1:], pauses):
        done = pieces[-1]
        interval = _median_interval(done[:, 0])
        count = max(2, int(round(transition / interval)))
        bridge = _transition(done[-1:], done, part[0, FINGERS], count, interval)
        rest = _rest(bridge[-1], int(round(pause / interval)), interval)
        anchor = rest[-1] if rest.shape[0] else bridge[-1]
        moved = _shifted(part, anchor, interval)
        boundaries.append((float(done[-1, 0]), float(moved[0, 0])))
        pieces.extend([bridge, rest, moved])
        length += bridge.shape[0] + rest.shape[0]
        ranges.append((length, length + moved.shape[0]))
        length += moved.shape[0]
    samples = np.concatenate(pieces, axis=0)
    label = GROUP_SEPARATOR.join(d.label for d in demos)
    return Chain(Demonstration(samples, label, source), boundaries, ranges, [d.source for d in demos])


def random_chains(pool: Sequence[Demonstration], count: int, primitives: int,
                  rng: np.random.Generator, pause: Tuple[float, float] = (0.0, 0.0),
                  trim: bool = False, transition: float = TRANSITION,
                  source: str = 'chain', repeats: bool = True) -> List[Chain]:
    """``count`` chains of ``primitives`` demonstrations drawn from ``pool``.

    Labels are drawn uniformly and independently, as a person picks the next
    primitive, so the same label may come twice or more in a row (with
    ``repeats`` false, never twice in a row); each demonstration at most once
    per chain. Pauses (the holds between primitives) are uniform in
    ``pause`` (seconds). With ``trim`` each demonstration's own leading and
    trailing rest is cut off first.
    """
    by_label: dict = {}
    for demo in pool:
        by_label.setdefault(demo.label, []).append(demo)
    labels = sorted(by_label)
    if len(labels) < 2 and primitives > 1 and not repeats:
        raise ValueError('chains without repeats need demonstrations of at least two labels')
    chains = []
    for number in range(count):
        sequence: List[str] = []
        for _ in range(primitives):
            choices = [label for label in labels if repeats or not sequence or label != sequence[-1]]
            sequence.append(choices[int(rng.integers(len(choices)))])
        chosen = []
        used = set()
        for label in sequence:
            candidates = [i for i in range(len(by_label[label])) if (label, i) not in used]
            if not candidates:
                candidates = list(range(len(by_label[label])))
            pick = candidates[int(rng.integers(len(candidates)))]
            used.add((label, pick))
            chosen.append(by_label[label][pick])
        if trim:
            chosen = [trim_rest(d) for d in chosen]
        pauses = [float(rng.uniform(*pause)) for _ in range(primitives - 1)]
        chains.append(chain(chosen, transition, pauses, f'{source}:{number + 1}'))
    return chains
