"""What a goal's performing comes to: each primitive's answer, its part of the recording, the whole (no ROS here).

``goal_result`` turns the performer's outcomes and what was recorded
meanwhile into the plain values of a ``PerformAction`` result: one
``PartResult`` per requested primitive (a ``PrimitiveOutcome`` message but
for the classifier's name), the samples of each performed primitive, the
whole goal's recording from the first performed primitive to the last
(labelled ``a|b|c``; each performed part's ``start_index``..``end_index``
counted in it), and the tracking errors over all primitives.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np

from ..dataset import Demonstration
from .performer import Outcome


@dataclass
class PartResult:
    """One requested primitive, as the action's result reports it."""

    label: str
    success: bool
    message: str
    tracking_error_rms: float  # m
    tracking_error_max: float  # m
    seconds: float
    scale: float               # of the demonstrated displacement; 0 without a plan
    start_index: int = 0       # its samples: whole.samples[start_index:end_index] when performed
    end_index: int = 0
    repositioned: bool = False  # performed after a move to a start from which it fits
    reposition_distance: float = 0.0  # m, how far that move took the hand
    reposition_seconds: float = 0.0
    reposition_start_index: int = 0  # the move's samples, of whole as start_index (0, 0: none)
    reposition_end_index: int = 0


@dataclass
class GoalResult:
    """A goal's answer: its parts, the performed ones' samples, the whole, the errors."""

    parts: List[PartResult]
    success: bool
    message: str
    tracking_error_rms: float = 0.0  # m, over all primitives
    tracking_error_max: float = 0.0
    performed: List[Tuple[int, Demonstration]] = field(default_factory=list)  # (index in parts, its samples)
    whole: Optional[Demonstration] = None  # from the first performed part to the last, labelled a|b|c


def goal_result(outcomes: Sequence[Outcome], recording: Optional[Demonstration]) -> GoalResult:
    """The result of ``outcomes``, with the parts of ``recording`` (the driver's samples meanwhile; None: none).

    A primitive with a plan and two samples or more of the recording between
    its start and end counts as performed; the indices of the others are
    those of the recording as a whole (0 without a plan or a recording).
    """
    parts, performed, errors = [], [], []
    for outcome in outcomes:
        moved = outcome.reposition
        part = PartResult(outcome.label, outcome.success, outcome.message, outcome.tracking_error_rms,
                          outcome.tracking_error_max, outcome.seconds,
                          outcome.plan.scale if outcome.plan else 0.0, repositioned=moved is not None,
                          reposition_distance=outcome.reposition_distance,
                          reposition_seconds=max(0.0, moved.end - moved.start) if moved is not None else 0.0)
        if outcome.tracking is not None:
            errors.extend(outcome.tracking.errors)
        if recording is not None and outcome.plan is not None:
            part.start_index = int(np.searchsorted(recording.times, outcome.start, 'left'))
            part.end_index = int(np.searchsorted(recording.times, outcome.end, 'right'))
            if moved is not None:
                part.reposition_start_index = int(np.searchsorted(recording.times, moved.start, 'left'))
                part.reposition_end_index = min(part.start_index,
                                                int(np.searchsorted(recording.times, moved.end, 'right')))
            if part.end_index - part.start_index >= 2:
                performed.append((len(parts), recording.sliced(part.start_index, part.end_index)))
        parts.append(part)
    whole = None
    if recording is not None and performed:
        # the whole: from the first part (or the move to its start) to the last part's end
        opening = parts[performed[0][0]]
        first = opening.reposition_start_index if opening.repositioned else opening.start_index
        last = parts[performed[-1][0]].end_index
        whole = recording.sliced(first, last, '|'.join(parts[index].label for index, _ in performed))
        for index, _ in performed:
            parts[index].start_index -= first
            parts[index].end_index -= first
            if parts[index].repositioned:
                parts[index].reposition_start_index -= first
                parts[index].reposition_end_index -= first
    failed = [o for o in outcomes if not o.success]
    moves = [f'{o.label} after repositioning {100 * o.reposition_distance:.0f} cm' for o in outcomes
             if o.success and o.reposition is not None]
    message = ('performed ' + ', '.join(o.label for o in outcomes) +
               (f' ({"; ".join(moves)})' if moves else '')) if not failed else \
        '; '.join(f'{o.label}: {o.message}' for o in failed)
    return GoalResult(parts, bool(outcomes) and not failed, message,
                      float(np.sqrt(np.mean(np.square(errors)))) if errors else 0.0,
                      float(np.max(errors)) if errors else 0.0, performed, whole)
