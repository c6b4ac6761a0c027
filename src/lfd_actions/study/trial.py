"""The timing of one trial: from the first input to success, or to the time limit.

``TrialClock`` is told when the scene is ready, every Joy reading (is it an
input?) and when the task's detector began to pass; ``outcome`` then says
when the trial is over and how it went:

* the clock starts at the first Joy reading that is an input (``joy_active``:
  a button pressed, or an axis away from its rest by more than the deadzone);
* success: the detector's success began ``seconds`` after the start (its
  one-second confirmation is not counted), within the time limit;
* failure: the time limit passed since the start, or, with nobody at the
  pad, since the scene was ready, or the operator gave up (``abandon``: a
  program that ended without the task done); ``seconds`` is then the limit.

``InputEffort`` is the row's ``input_effort``: the pad's deflection
integrated over the trial's time (s). A reading's deflection is the sum,
over its axes, of how far each is from its rest (sticks 0 to 1; a trigger
half its travel from +1, and 0 before its first touch, when it reads 0),
plus 1 for each button held down; it holds until the next reading, for at
most ``hold`` seconds (a pad that stops publishing is at rest).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Optional, Sequence, Set, Tuple

DEFAULT_TIME_LIMIT = 300.0  # s


def joy_active(axes: Sequence[float], buttons: Sequence[int], trigger_axes: Sequence[int] = (),
               threshold: float = 0.2) -> bool:
    """Is this Joy reading an input: a button down, or an axis off its rest by more than ``threshold``?

    Sticks rest at 0; triggers (``trigger_axes``) at +1, or 0 before their first touch.
    """
    if any(buttons):
        return True
    for index, value in enumerate(axes):
        rests = (0.0, 1.0) if index in trigger_axes else (0.0,)
        if min(abs(value - rest) for rest in rests) > threshold:
            return True
    return False


class InputEffort:
    """The integral of the pad's deflection over time (s); ``add`` every Joy reading."""

    def __init__(self, trigger_axes: Sequence[int] = (), hold: float = 0.25):
        self.trigger_axes, self.hold = tuple(trigger_axes), hold
        self._touched: Set[int] = set()
        self._readings: List[Tuple[float, float]] = []  # (time, deflection)

    def deflection(self, axes: Sequence[float], buttons: Sequence[int]) -> float:
        total = float(sum(1 for b in buttons if b))
        for index, value in enumerate(axes):
            value = float(value)
            if index in self.trigger_axes:
                if value != 0.0:
                    self._touched.add(index)
                total += min(1.0, abs(1.0 - value) / 2.0) if index in self._touched else 0.0
            else:
                total += min(1.0, abs(value))
        return total

    def add(self, axes: Sequence[float], buttons: Sequence[int], now: float) -> None:
        self._readings.append((now, self.deflection(axes, buttons)))

    def total(self, start: float, end: float) -> float:
        """The effort from ``start`` to ``end`` (s of full deflection)."""
        effort = 0.0
        for (time, value), later in zip(self._readings, self._readings[1:] + [(math.inf, 0.0)]):
            since, until = max(time, start), min(later[0], time + self.hold, end)
            if until > since:
                effort += value * (until - since)
        return effort


@dataclass(frozen=True)
class Outcome:
    seconds: float
    success: bool
    inputs: int  # Joy readings that were inputs


class TrialClock:
    """One trial's clock; ``time_limit`` in seconds (> 0)."""

    def __init__(self, time_limit: float = DEFAULT_TIME_LIMIT):
        if not time_limit > 0:
            raise ValueError(f'time_limit must be > 0 s, got {time_limit!r}')
        self.time_limit = time_limit
        self.ready_at: Optional[float] = None
        self.started_at: Optional[float] = None
        self.inputs = 0
        self._success_since: Optional[float] = None
        self._abandoned = False

    def ready(self, now: float) -> None:
        if self.ready_at is None:
            self.ready_at = now

    def joy(self, now: float, active: bool) -> None:
        if not active:
            return
        self.inputs += 1
        if self.started_at is None:
            self.started_at = now

    def success(self, since: float) -> None:
        """The detector declared success, which began at ``since``."""
        if self._success_since is None:
            self._success_since = since

    def abandon(self) -> None:
        """The operator gave up: unless success was declared already, the trial has failed."""
        self._abandoned = True

    def outcome(self, now: float) -> Optional[Outcome]:
        """How the trial went, once it is over; None while it runs."""
        if self.ready_at is None:
            return None
        if self._abandoned and self._success_since is None:
            return Outcome(self.time_limit, False, self.inputs)
        if self.started_at is None:
            if now - self.ready_at >= self.time_limit:
                return Outcome(self.time_limit, False, 0)
            return None
        if self._success_since is not None:
            seconds = max(0.0, self._success_since - self.started_at)
            if seconds <= self.time_limit:
                return Outcome(seconds, True, self.inputs)
        if now - self.started_at >= self.time_limit:
            return Outcome(self.time_limit, False, self.inputs)
        return None
