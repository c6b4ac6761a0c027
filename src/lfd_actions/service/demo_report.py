"""The table `make demo` prints: what was performed, what the service said.

Pure formatting and bookkeeping; the node ``lfd_actions.nodes.demo_report``
does the calling.
"""
from __future__ import annotations

from dataclasses import dataclass
from statistics import median
from typing import List, Sequence


@dataclass
class DemoCall:
    """One demonstration sent to /classify_action and its answer."""

    performed: str
    classified: str
    confidence: float
    seconds: float
    success: bool
    message: str = ''

    @property
    def correct(self) -> bool:
        return self.success and self.performed == self.classified


def format_calls(calls: Sequence[DemoCall]) -> str:
    """performed vs. classified, confidence and time per call, then totals."""
    lines = [f'{"#":>3}  {"performed":<10} {"classified":<12} {"confidence":>10} {"time":>9}']
    for number, call in enumerate(calls, start=1):
        classified = call.classified if call.success else f'FAILED: {call.message}'
        mark = '' if call.correct or not call.success else '  <- wrong'
        lines.append(f'{number:>3}  {call.performed:<10} {classified:<12} '
                     f'{100 * call.confidence:>9.0f}% {1000 * call.seconds:>7.1f} ms{mark}')
    if calls:
        right = sum(call.correct for call in calls)
        times = [call.seconds for call in calls if call.success]
        middle = f'{1000 * median(times):.1f} ms' if times else '-'
        lines.append(f'{right} of {len(calls)} classified as performed; median time per call {middle}')
    return '\n'.join(lines)


def new_lines(previous: int, current: int) -> List[int]:
    """Indices of the dataset lines that appeared since the last look."""
    return list(range(previous, current)) if current > previous else []


def format_live_change(seconds: float, label: str, progress: float, confidence: float) -> str:
    """One line of the live label as it changes: time, label, progress (and vote share)."""
    if label == 'idle':
        return f'{seconds:7.1f} s  {label:<8}'
    return f'{seconds:7.1f} s  {label:<8} {100 * progress:3.0f}% through its match, vote {100 * confidence:.0f}%'


def format_partition(truth: Sequence[str], segments) -> str:
    """The final partition (from the service's segment: true answer) against the truth."""
    found = [s.label for s in segments]
    lines = [f'Final partition: {"|".join(found) or "-"} (performed {"|".join(truth)}: '
             f'{"right" if found == list(truth) else "not quite"})']
    for segment in segments:
        lines.append(f'  samples [{segment.start_index}:{segment.end_index})  {segment.label:<8} '
                     f'{100 * segment.confidence:.0f}%')
    return '\n'.join(lines)


def format_performed(parts, origin: float) -> str:
    """When the demonstrator performed each part, on the live lines' clock (before: getting ready)."""
    if not parts:
        return ''
    spans = ', '.join(f'{label} {lo - origin:.1f}-{hi - origin:.1f} s' for label, lo, hi in parts)
    return f'Performed (on the times above; before it, the arm moved to its start): {spans}'
