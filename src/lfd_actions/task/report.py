"""What ``perform --task`` prints: one line per step, or one JSON object (no ROS here)."""
from __future__ import annotations

import json
from typing import Dict, Sequence

FIELDS = ('label', 'frame', 'success', 'message', 'seconds', 'error')


def step_line(number: int, step: Dict) -> str:
    """`` 3. lift     to block_1   performed (0.8 mm from its goal)  1.0 s``, or why not."""
    timing = f'  {step["seconds"]:.1f} s' if step['success'] else ''
    return f'{number:2d}. {step["label"]:<8s} to {step["frame"]:<10s} {step["message"]}{timing}'


def task_json(task: str, success: bool, message: str, steps: Sequence[Dict]) -> str:
    """``{"task", "success", "message", "steps": [{"label", "frame", "success", "message", "seconds", "error"}]}``."""
    return json.dumps({'task': task, 'success': success, 'message': message,
                       'steps': [{name: step[name] for name in FIELDS} for step in steps]})
