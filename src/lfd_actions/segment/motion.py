"""Stage 1 of segmentation: speeds, still spans and candidate boundaries of a recording.

Tool speed, arm joint speed and finger speed are differences across
``speed_window`` (which averages out sensor noise). A sample is *moving*
once any speed rises above its ``*_start`` threshold, and stays so until all
fall below their ``*_stop`` thresholds (hysteresis: noise around one
threshold does not flicker). Pauses shorter than ``min_pause`` and motions
shorter than ``min_motion`` do not count. A *stop* is an instant inside a
motion at which the arm comes to rest: its speed between the samples either
side (no window) falls below the ``*_stop`` thresholds, as when a person
lets go of the stick and pushes it again. Candidates are both edges of every
pause (and ``lead_in`` before the next motion), every stop, every start and end of a
finger motion (gripper changes), every marked dip of the tool or joint speed
(people ease off the stick between primitives even when they never stop),
and every sharp turn of the tool's travel direction (change points of the
direction: lift, push and sweep go different ways). No candidate lies
inside a gripper motion (one that turns back is two), nor inside a grasp:
an opening of the hand and the closing after it, the arm still between.
``segmentation`` picks among the candidates.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from ..classify.features import FeatureOptions, clean_samples
from ..dataset import Demonstration
from .options import SegmentationOptions


@dataclass
class Motion:
    """What the motion analysis saw, in the recording's sample indices."""

    times: np.ndarray            # every sample's time (s)
    tool_speed: np.ndarray       # m/s
    joint_speed: np.ndarray      # rad/s
    finger_speed: np.ndarray     # rad/s
    moving: np.ndarray           # bool, after hysteresis and minimum durations
    first: int                   # first sample used (a stale first sample is skipped)
    pauses: List[Tuple[int, int]] = field(default_factory=list)   # still spans [a, b) between motions
    candidates: List[int] = field(default_factory=list)            # proposed boundaries
    pause_candidates: List[int] = field(default_factory=list)      # those lying in a pause
    stops: List[int] = field(default_factory=list)                 # instants of rest inside a motion
    grasps: List[Tuple[int, int]] = field(default_factory=list)    # a hand's opening to its closing [a, b)

    @property
    def rest_candidates(self) -> List[int]:
        """Candidates where a repeat may be cut: in a pause, at a stop, or where a grasp begins or ends."""
        edges = {c for span in self.grasps for c in span}
        return sorted(set(self.pause_candidates) | set(self.stops) | (edges & set(self.candidates)))


def window_speed(values: np.ndarray, times: np.ndarray, half: int) -> np.ndarray:
    """Rate of change |v[i+h] - v[i-h]| / (t[i+h] - t[i-h]) (rows of values; ends clamped).

    ``values`` is (n,) or (n, d); a 2-D row change is measured by its norm.
    """
    n = times.shape[0]
    if n < 2:
        return np.zeros(n)
    index = np.arange(n)
    ahead = np.minimum(index + half, n - 1)
    behind = np.maximum(index - half, 0)
    change = values[ahead] - values[behind]
    if change.ndim == 2:
        change = np.linalg.norm(change, axis=1)
    else:
        change = np.abs(change)
    elapsed = times[ahead] - times[behind]
    with np.errstate(divide='ignore', invalid='ignore'):
        speed = np.where(elapsed > 0, change / np.where(elapsed > 0, elapsed, 1.0), 0.0)
    return speed


def hysteresis(high: np.ndarray, low: np.ndarray) -> np.ndarray:
    """Moving from where ``high`` holds until neither ``high`` nor ``low`` holds.

    ``high``: some speed above its start threshold; ``low``: some speed
    above its stop threshold.
    """
    moving = np.zeros(high.shape[0], dtype=bool)
    state = False
    for i in range(high.shape[0]):
        if state:
            state = bool(low[i])
        else:
            state = bool(high[i])
        moving[i] = state
    return moving


def speeds_moving(tool_speed: np.ndarray, joint_speed: np.ndarray, finger_speed: np.ndarray,
                  options: SegmentationOptions) -> np.ndarray:
    """Moving by the speeds' hysteresis: from any above its start threshold till all are below their stop's."""
    high = ((tool_speed > options.tool_speed_start) | (joint_speed > options.joint_speed_start)
            | (finger_speed > options.finger_speed_start))
    low = ((tool_speed > options.tool_speed_stop) | (joint_speed > options.joint_speed_stop)
           | (finger_speed > options.finger_speed_stop))
    return hysteresis(high, low)


def raw_moving(motion: 'Motion', options: SegmentationOptions) -> np.ndarray:
    """Moving by the speeds' hysteresis alone (no minimum durations): the live recogniser's latest guess."""
    return speeds_moving(motion.tool_speed, motion.joint_speed, motion.finger_speed, options)


def runs(mask: np.ndarray) -> List[Tuple[int, int, bool]]:
    """Maximal runs [a, b) of equal values: (a, b, value)."""
    n = mask.shape[0]
    if n == 0:
        return []
    edges = np.flatnonzero(mask[1:] != mask[:-1]) + 1
    starts = np.concatenate([[0], edges])
    stops = np.concatenate([edges, [n]])
    return [(int(a), int(b), bool(mask[a])) for a, b in zip(starts, stops)]


def _drop_short(mask: np.ndarray, times: np.ndarray, value: bool, shortest: float,
                keep_ends: bool) -> np.ndarray:
    """Flip runs of ``value`` lasting less than ``shortest`` seconds.

    With ``keep_ends`` a run touching either end of the recording is kept
    (a short rest before the first motion is still a rest).
    """
    mask = mask.copy()
    n = mask.shape[0]
    for a, b, v in runs(mask):
        if v != value:
            continue
        if keep_ends and (a == 0 or b == n):
            continue
        duration = times[b - 1] - times[a] if b - a > 1 else 0.0
        if b < n:
            duration = times[b] - times[a]
        if duration < shortest:
            mask[a:b] = not value
    return mask


def _median_interval(times: np.ndarray) -> float:
    if times.shape[0] < 2:
        return 0.025
    gaps = np.diff(times)
    gaps = gaps[gaps > 0]
    return float(np.median(gaps)) if gaps.size else 0.025


def analyse_motion(demo: Demonstration, options: SegmentationOptions = SegmentationOptions(),
                   features: FeatureOptions = FeatureOptions()) -> Motion:
    """Speeds, moving/still spans and candidate boundaries of a recording."""
    samples = np.asarray(demo.samples, dtype=np.float64)
    first = samples.shape[0] - clean_samples(samples, features).shape[0]
    used = samples[first:]
    times = used[:, 0]
    n = used.shape[0]
    interval = _median_interval(times)
    half = max(1, int(round(options.speed_window / (2.0 * interval))))
    joint_positions = used[:, 1:25:3]
    arm = np.unwrap(joint_positions[:, :6], axis=0) if n else joint_positions[:, :6]
    tool_speed = window_speed(used[:, 25:28], times, half)
    joint_speed = window_speed(arm, times, half)
    finger_speed = np.maximum(window_speed(joint_positions[:, 6], times, half),
                              window_speed(joint_positions[:, 7], times, half)) if n else np.zeros(0)
    moving = speeds_moving(tool_speed, joint_speed, finger_speed, options)
    # A window difference widens a motion by the window and narrows a pause
    # by as much: compare true durations.
    widening = 2 * half * interval
    moving = _drop_short(moving, times, True, options.min_motion + widening, keep_ends=False)
    moving = _drop_short(moving, times, False, max(0.0, options.min_pause - widening),
                         keep_ends=True)

    pad = np.zeros(first)
    motion = Motion(times=samples[:, 0].copy(),
                    tool_speed=np.concatenate([pad, tool_speed]),
                    joint_speed=np.concatenate([pad, joint_speed]),
                    finger_speed=np.concatenate([pad, finger_speed]),
                    moving=np.concatenate([np.zeros(first, dtype=bool), moving]),
                    first=first)
    if not moving.any():
        return motion

    lead = int(round(options.lead_in / interval))
    candidates = set()
    pause_candidates = set()
    for a, b, value in runs(moving):
        if value or a == 0 or b == n:
            continue
        motion.pauses.append((a + first, b + first))
        for c in (a, b, max(a, b - lead)):
            pause_candidates.add(c)
    candidates |= pause_candidates

    # Gripper state changes: where the fingers start or stop moving.
    fingers = hysteresis(finger_speed > options.finger_speed_start,
                         finger_speed > options.finger_speed_stop)
    fingers = _drop_short(fingers, times, True, options.min_motion + widening, keep_ends=False)
    finger_rate = _signed_rate(joint_positions[:, 6:8], times, half)
    finger_motions = [piece for a, b, value in runs(fingers) if value
                      for piece in _one_way(a, b, finger_rate, options.finger_speed_stop)]
    for a, b in finger_motions:
        candidates.update(c for c in (a, b) if 0 < c < n)
    arm_moving = (tool_speed > options.tool_speed_start) | (joint_speed > options.joint_speed_start)
    grasps = _grasps(finger_motions, joint_positions[:, 6:8], arm_moving) if options.whole_grasps else []

    window = max(1, int(round(options.proposal_window / interval)))
    changes = set(_turns(used[:, 25:28], moving, window, options.turn_angle))
    for signal in (tool_speed, joint_speed):
        changes.update(_dips(signal, moving, window, options.dip_ratio))
    stops = _stops(used, times, moving, half, options) if options.stops else []
    # A dip or a turn within the speed window of a stop is that stop, blurred by the window.
    candidates.update(c for c in changes if all(abs(c - stop) > half for stop in stops))
    candidates.update(stops)
    # A gripper motion, and a grasp's opening and closing, are one event each: never cut inside.
    inside = [(a, b) for a, b in finger_motions + grasps]
    candidates = {c for c in candidates if not any(a < c < b for a, b in inside)}
    stops = [c for c in stops if c in candidates]
    motion.grasps = [(a + first, b + first) for a, b in grasps]

    motion.candidates = sorted(c + first for c in candidates if 0 < c < n)
    motion.pause_candidates = sorted(c + first for c in pause_candidates if 0 < c < n)
    motion.stops = sorted(c + first for c in stops if 0 < c < n)
    return motion


def _signed_rate(fingers: np.ndarray, times: np.ndarray, half: int) -> np.ndarray:
    """The fingers' mean rate of change across the window (rad/s; positive: closing)."""
    n = times.shape[0]
    index = np.arange(n)
    ahead, behind = np.minimum(index + half, n - 1), np.maximum(index - half, 0)
    elapsed = times[ahead] - times[behind]
    change = (fingers[ahead] - fingers[behind]).mean(axis=1) if n else np.zeros(0)
    return np.where(elapsed > 0, change / np.where(elapsed > 0, elapsed, 1.0), 0.0)


def _one_way(a: int, b: int, rate: np.ndarray, slowest: float) -> List[Tuple[int, int]]:
    """A finger motion [a, b) split where it turns back (closing, then opening at once)."""
    signs = np.sign(rate[a:b]) * (np.abs(rate[a:b]) > slowest)
    moving = np.flatnonzero(signs)
    pieces, start = [], a
    for i, j in zip(moving[:-1], moving[1:]):
        if signs[i] != signs[j]:
            turn = a + i + 1 + int(np.argmin(np.abs(rate[a + i + 1:a + j + 1])))
            pieces.append((start, turn))
            start = turn
    pieces.append((start, b))
    return [(p, q) for p, q in pieces if q > p]


def _grasps(finger_motions: List[Tuple[int, int]], fingers: np.ndarray,
            arm_moving: np.ndarray) -> List[Tuple[int, int]]:
    """Spans [a, b) from an opening of the hand to the closing after it, the arm still between.

    That is a grasp: the hand opens, holds, and closes, one event that a cut
    must not split. The fingers' angles grow as the hand closes (as the
    features take them). An opening pairs with the next finger motion only,
    and only if that closes the hand: a closing alone (a recording that
    starts with the hand open) pairs with nothing, and two grasps in a row
    stay two.
    """
    spans = []
    for (a, b), (c, d) in zip(finger_motions[:-1], finger_motions[1:]):
        opens = np.sum(fingers[b - 1] - fingers[a]) < 0
        closes = np.sum(fingers[d - 1] - fingers[c]) > 0
        if opens and closes and not arm_moving[b:c].any():
            spans.append((a, d))
    return spans


def _stops(used: np.ndarray, times: np.ndarray, moving: np.ndarray, half: int,
           options: SegmentationOptions) -> List[int]:
    """Instants inside a motion at which the arm (tool and arm joints) comes to rest.

    The speed is the change between the samples either side of each one
    (the finest the samples allow; ``speed_window`` averages an instant of
    rest away). Below both ``tool_speed_stop`` and ``joint_speed_stop`` the
    arm is at rest; each run of such samples inside a motion gives its
    slowest sample. The fingers do not count: a grasp moves them with the
    arm at rest.
    """
    if used.shape[0] < 3:
        return []
    tool = window_speed(used[:, 25:28], times, 1)
    arm = window_speed(np.unwrap(used[:, 1:19:3], axis=0), times, 1)
    resting = (tool < options.tool_speed_stop) & (arm < options.joint_speed_stop)
    slowness = np.maximum(tool / options.tool_speed_stop, arm / options.joint_speed_stop)
    found = []
    for start, stop, value in runs(moving):
        if not value:
            continue
        # The window widens a motion by ``half`` samples: rest there is the rest around it.
        for a, b, still in runs(resting[start:stop]):
            if still and a > half and start + b < stop - half:
                found.append(start + a + int(np.argmin(slowness[start + a:start + b])))
    return found


def _dips(signal: np.ndarray, moving: np.ndarray, window: int, ratio: float) -> List[int]:
    """Local minima of a speed, while moving, well below the peaks on both sides."""
    n = signal.shape[0]
    if n < 3:
        return []
    inner = np.arange(1, n - 1)
    local = moving[1:-1] & (signal[1:-1] <= signal[:-2]) & (signal[1:-1] <= signal[2:])
    # The largest value in the window before each sample and in the window after it.
    padded = np.concatenate([np.full(window, -np.inf), signal, np.full(window, -np.inf)])
    windows = np.lib.stride_tricks.sliding_window_view(padded, window)
    left = windows[inner]                 # signal[i - window:i]
    right = windows[inner + window + 1]   # signal[i + 1:i + 1 + window]
    below = signal[1:-1] < ratio * np.minimum(left.max(axis=1), right.max(axis=1))
    found = [int(i) for i in inner[local & below]]
    return _thin(found, signal, window // 2)


def _turns(positions: np.ndarray, moving: np.ndarray, window: int, angle: float) -> List[int]:
    """Samples where the tool's direction of travel turns by more than ``angle``.

    The travel over the ``window`` samples before is compared with the travel
    over the ``window`` after; only travels of at least 1 cm count, so a
    still or jittering tool has no direction.
    """
    n = positions.shape[0]
    scores = np.zeros(n)
    if n > 2 * window:
        middle = np.arange(window, n - window)
        before = positions[middle] - positions[middle - window]
        after = positions[middle + window] - positions[middle]
        nb = np.linalg.norm(before, axis=1)
        na = np.linalg.norm(after, axis=1)
        valid = moving[middle] & (nb >= 0.01) & (na >= 0.01)
        with np.errstate(divide='ignore', invalid='ignore'):
            cosine = np.einsum('ij,ij->i', before, after) / (nb * na)
        angles = np.arccos(np.clip(np.where(valid, cosine, 1.0), -1.0, 1.0))
        scores[middle] = np.where(valid, angles, 0.0)
    inner = scores[1:-1]
    peaks = (inner > angle) & (inner >= scores[:-2]) & (inner >= scores[2:])
    found = [int(i) + 1 for i in np.flatnonzero(peaks)]
    return _thin(found, -scores, window // 2)


def _thin(found: List[int], signal: np.ndarray, spacing: int) -> List[int]:
    """Keep the lowest of candidates closer than ``spacing`` samples (deterministic)."""
    kept: List[int] = []
    for i in sorted(found, key=lambda k: (signal[k], k)):
        if all(abs(i - j) > spacing for j in kept):
            kept.append(i)
    return sorted(kept)
