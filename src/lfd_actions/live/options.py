"""How the live recogniser decides: ``LiveOptions`` and its parameter table.

The motion thresholds, the part limits and the search's stride and stretch
are the segmentation's (``segment.options.SegmentationOptions``): the live
recogniser proposes and scores parts as ``classify_action -g`` does. These
are what only the live recogniser needs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields

from ..parameters import Parameter


ZERO_ALLOWED = ('confirm', 'first_margin')


@dataclass(frozen=True)
class LiveOptions:
    """The live recogniser's own settings (SI units; see LIVE_PARAMETERS)."""

    context: float = 2.0          # s
    max_gap: float = 1.0          # s
    max_starts: int = 8
    commit_after: float = 0.5     # s
    hold: float = 2.0             # s
    done_progress: float = 0.85
    min_travel: float = 0.005     # m
    confirm: float = 0.0          # s
    first_confidence: float = 0.5
    first_margin: float = 0.02
    stick: float = 0.1
    max_samples: int = 100000

    def __post_init__(self):
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0 \
                    or (value == 0 and item.name not in ZERO_ALLOWED):
                raise ValueError(f'{item.name} must be a finite number > 0, got {value!r}')
        for name in ('max_starts', 'max_samples'):
            if not isinstance(getattr(self, name), int):
                raise ValueError(f'{name} must be an integer, got {getattr(self, name)!r}')
        if self.done_progress > 1 or self.first_confidence > 1:
            raise ValueError('done_progress and first_confidence are at most 1, got '
                             f'{self.done_progress!r} and {self.first_confidence!r}')


_DEFAULTS = LiveOptions()
_MEANINGS = {
    'context': ('s', 'the motion proposals are looked for in this much of the latest samples'),
    'max_gap': ('s', 'a longer gap between samples ends the part in progress and starts afresh'),
    'max_starts': ('', 'most possible starts of the next part followed at once'),
    'commit_after': ('s', 'a new part that has led for this long ends the part before it'),
    'hold': ('s', 'a part still for this long is over'),
    'done_progress': ('', 'a part still for a pause is over once this far through its match'),
    'min_travel': ('m', 'a part is named once it has gone this far from its start (the '
                        'per-sample distance\'s metres: tool travel, joint and finger angles)'),
    'confirm': ('s', 'a new label is shown once it has been the verdict for this long (0 allowed: '
                     'at once)'),
    'first_confidence': ('', 'a part is first named when this share of the votes agree (later, '
                              'a majority changes its name)'),
    'first_margin': ('', 'a part is first named when its label\'s nearest match is this fraction '
                         'nearer than every other label\'s (0 allowed: strictly nearer)'),
    'stick': ('', 'the label on show stays until another\'s nearest match is this fraction '
                   'nearer'),
    'max_samples': ('', 'samples kept for the final partition (a guard against a stream that '
                        'never rests)'),
}
LIVE_PARAMETERS = [
    Parameter(name, getattr(_DEFAULTS, name), unit, meaning,
              minimum=1 if isinstance(getattr(_DEFAULTS, name), int) else 0.0)
    for name, (unit, meaning) in _MEANINGS.items()
]
