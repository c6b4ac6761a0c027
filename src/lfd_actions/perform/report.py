"""What ``rosrun lfd_actions perform`` prints: one line per primitive, or one JSON object (no ROS here)."""
from __future__ import annotations

import json
from typing import Dict, List, Sequence

FIELDS = ('label', 'success', 'message', 'recognized', 'tracking_error_rms', 'tracking_error_max', 'seconds',
          'reposition_distance')


def outcome_line(outcome: Dict) -> str:
    """``lift      performed (recognized lift)  tracking 1.2 mm rms, 3.4 mm max  4.1 s``, or why not."""
    if not outcome['success']:
        return f'{outcome["label"]:<10} {outcome["message"]}'
    recognized = f' (recognized {outcome["recognized"]})' if outcome.get('recognized') else ''
    return (f'{outcome["label"]:<10} {outcome["message"]}{recognized}  tracking '
            f'{1000 * outcome["tracking_error_rms"]:.1f} mm rms, {1000 * outcome["tracking_error_max"]:.1f} mm max'
            f'  {outcome["seconds"]:.1f} s')


def json_report(outcomes: Sequence[Dict]) -> str:
    """``{"primitives": [{"label", "success", "message", "recognized", "tracking_error_rms", ...}, ...]}``;
    ``reposition_distance`` (m the hand moved to the primitive's start first) is 0 when absent."""
    primitives: List[Dict] = [{name: outcome.get(name, 0.0) for name in FIELDS} for outcome in outcomes]
    return json.dumps({'primitives': primitives}, sort_keys=False)


def parse_speed(text: str) -> float:
    """The ``--speed`` value: a number in (0, 3]."""
    try:
        value = float(text)
    except ValueError:
        raise ValueError(f'--speed must be a number, got {text!r}') from None
    if not 0 < value <= 3.0:
        raise ValueError(f'--speed must be in (0, 3], got {text}')
    return value
