"""How a recording is partitioned: ``SegmentationOptions`` and its parameter table.

``SEGMENTATION_PARAMETERS`` (name, default, unit, meaning) is what the
``classify_action`` node's ``~segmentation`` dictionary may hold; ``motion``
and ``segmentation`` say how each option is used.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Dict

from ..parameters import Parameter

METHODS = ('joint', 'motion')
PART_COSTS = ('raw', 'per_sample')


_CHOICES = {'method': METHODS, 'part_cost': PART_COSTS}
_FLAGS = ('allow_repeats', 'stops', 'whole_grasps', 'slope_constraint')


@dataclass(frozen=True)
class SegmentationOptions:
    """How a recording is partitioned (SI units; see SEGMENTATION_PARAMETERS)."""

    tool_speed_start: float = 0.02     # m/s
    tool_speed_stop: float = 0.01      # m/s
    joint_speed_start: float = 0.1     # rad/s, norm over the 6 arm joints
    joint_speed_stop: float = 0.05     # rad/s
    finger_speed_start: float = 0.1    # rad/s, fastest finger
    finger_speed_stop: float = 0.05    # rad/s
    speed_window: float = 0.15         # s
    min_pause: float = 0.3             # s
    min_motion: float = 0.2            # s
    lead_in: float = 0.5               # s
    dip_ratio: float = 0.5
    turn_angle: float = 1.0472         # rad (60 degrees)
    proposal_window: float = 0.5       # s
    min_segment: float = 1.0           # s
    max_segment: float = 30.0          # s
    max_segments: int = 8
    max_stretch: float = 3.0
    search_stride: int = 2
    slope_constraint: bool = False
    segment_penalty: float = 0.0
    allow_repeats: bool = True
    stops: bool = True
    whole_grasps: bool = True
    part_cost: str = 'raw'
    method: str = 'joint'

    def __post_init__(self):
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name in _FLAGS:
                if not isinstance(value, bool):
                    raise ValueError(f'{item.name} must be true or false, got {value!r}')
                continue
            if item.name in _CHOICES:
                if value not in _CHOICES[item.name]:
                    raise ValueError(f'{item.name} must be one of {_CHOICES[item.name]}, got {value!r}')
                continue
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0:
                raise ValueError(f'{item.name} must be a finite number >= 0, got {value!r}')
        for name in ('tool_speed', 'joint_speed', 'finger_speed'):
            start, stop = getattr(self, name + '_start'), getattr(self, name + '_stop')
            if stop > start or start <= 0:
                raise ValueError(f'{name}_start must be > 0 and >= {name}_stop, '
                                 f'got {start!r} and {stop!r}')
        if not isinstance(self.search_stride, int) or self.search_stride < 1:
            raise ValueError(f'search_stride must be an integer >= 1, got {self.search_stride!r}')
        if not isinstance(self.max_segments, int) or self.max_segments < 1:
            raise ValueError(f'max_segments must be an integer >= 1, got {self.max_segments!r}')
        if self.max_stretch < 1:
            raise ValueError(f'max_stretch must be >= 1, got {self.max_stretch!r}')
        if self.speed_window <= 0:
            raise ValueError(f'speed_window must be > 0, got {self.speed_window!r}')
        if self.max_segment < self.min_segment:
            raise ValueError(f'max_segment ({self.max_segment!r}) must be >= min_segment '
                             f'({self.min_segment!r})')

    @classmethod
    def from_parameters(cls, values: Dict[str, object]) -> 'SegmentationOptions':
        """Options from resolved parameters (names as in SEGMENTATION_PARAMETERS)."""
        names = {item.name for item in fields(cls)}
        return cls(**{name: value for name, value in values.items() if name in names})


_DEFAULTS = SegmentationOptions()
_MEANINGS = {
    'tool_speed_start': ('m/s', 'tool speed above which the arm starts moving'),
    'tool_speed_stop': ('m/s', 'tool speed below which it may be still again (hysteresis)'),
    'joint_speed_start': ('rad/s', 'arm joint speed (norm over 6 joints) above which the arm moves'),
    'joint_speed_stop': ('rad/s', 'arm joint speed below which it may be still again'),
    'finger_speed_start': ('rad/s', 'finger speed above which the hand moves'),
    'finger_speed_stop': ('rad/s', 'finger speed below which the hand may be still again'),
    'speed_window': ('s', 'speeds are differences across this window (averages out noise)'),
    'min_pause': ('s', 'shorter still spans are not pauses'),
    'min_motion': ('s', 'shorter motions are noise'),
    'lead_in': ('s', 'rest kept before a motion, as the stored primitives have'),
    'dip_ratio': ('', 'a speed minimum below this fraction of the peaks on both sides is a '
                      'candidate (0: no dips)'),
    'turn_angle': ('rad', 'a turn of the tool\'s travel direction by more than this is a '
                          'candidate (pi or more: no turns)'),
    'proposal_window': ('s', 'a dip is measured against the peaks, a turn between the travels, '
                              'within this before and after a sample'),
    'min_segment': ('s', 'shortest part'),
    'max_segment': ('s', 'longest part'),
    'max_segments': ('', 'most parts in one recording'),
    'max_stretch': ('', 'a part is compared only with stored primitives at most this many times '
                        'longer or shorter'),
    'search_stride': ('', 'the search compares every n-th sample (1: all); the parts it chooses '
                          'are classified on all their samples'),
    'slope_constraint': ('', 'the search keeps warping paths\' slopes within 1/2 and 2 (Sakoe-Chiba P=1)'),
    'segment_penalty': ('m', 'added to a partition\'s cost for each part (0: none)'),
    'allow_repeats': ('', 'let neighbouring parts have the same label where the arm rests between them '
                          '(a pause or a stop; false: never)'),
    'stops': ('', 'an instant of rest inside a motion (the speed between neighbouring samples below the '
                  'stop thresholds) is a candidate where a repeat may be cut (false: pauses only)'),
    'whole_grasps': ('', 'a grasp (the hand opening, holding and closing, the arm still between) and '
                         'a gripper motion are never cut inside (false: only gripper motions)'),
    'part_cost': ('', 'raw: a part costs its DTW cost to the stored primitive (both lengths); '
                      'per_sample: as if the stored one were as long as the part (no cost per part)'),
    'method': ('', 'joint: search partitions scored by the classifier; motion: cut at pauses'),
}
SEGMENTATION_PARAMETERS = [
    Parameter(name, getattr(_DEFAULTS, name), unit, meaning,
              choices=_CHOICES.get(name, ()),
              minimum=None if name in _CHOICES or name in _FLAGS
              else (1 if name in ('max_segments', 'search_stride') else 0.0))
    for name, (unit, meaning) in _MEANINGS.items()
]
