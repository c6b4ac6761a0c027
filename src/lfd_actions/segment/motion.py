"""Stage 1 of segmentation: speeds, still spans and candidate boundaries of a recording.

Tool speed, arm joint speed and finger speed are differences across
``speed_window`` (which averages out sensor noise). A sample is *moving*
once any speed rises above its ``*_start`` threshold, and stays so until all
fall below their ``*_stop`` thresholds (hysteresis: noise around one
threshold does not flicker). Pauses shorter than ``min_pause`` and motions
shorter than ``min_motion`` do not count. Candidates are both edges of every
pause (and ``lead_in`` before the next motion), every start and end of a
finger motion (gripper changes), every marked dip of the tool or joint speed
(people ease off the stick between primitives even when they never stop),
and every sharp turn of the tool's travel direction (change points of the
direction: lift, push and sweep go different ways). ``segmentation`` picks
among the candidates.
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
    high = ((tool_speed > options.tool_speed_start) | (joint_speed > options.joint_speed_start)
            | (finger_speed > options.finger_speed_start))
    low = ((tool_speed > options.tool_speed_stop) | (joint_speed > options.joint_speed_stop)
           | (finger_speed > options.finger_speed_stop))
    moving = hysteresis(high, low)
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
    for a, b, value in runs(fingers):
        if value:
            candidates.update(c for c in (a, b) if 0 < c < n)

    window = max(1, int(round(options.proposal_window / interval)))
    for signal in (tool_speed, joint_speed):
        candidates.update(_dips(signal, moving, window, options.dip_ratio))
    candidates.update(_turns(used[:, 25:28], moving, window, options.turn_angle))

    motion.candidates = sorted(c + first for c in candidates if 0 < c < n)
    motion.pause_candidates = sorted(c + first for c in pause_candidates if 0 < c < n)
    return motion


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
