"""Keeping a simulation to the wall clock, and saying when it cannot (no ROS here).

``RealTimePacer`` is asked after each step how long to sleep so that
simulated time runs ``factor`` times as fast as the wall clock. When the
steps take longer than that (a busy machine, the PyBullet window drawing),
the simulation falls behind: it then runs flat out to catch up, but never
more than ``max_debt`` simulated seconds, so that a stall is not followed by
a burst of fast motion; what is beyond is lost (the wall clock went on).

It watches its own speed over the last ``window`` wall seconds and says so
once when that falls under ``1 - slack`` of the factor (the speed and how
far behind, in simulated seconds), and once when it has kept up again for
``recover_after`` seconds (so a machine that is busy on and off gets one
warning, not one a second). ``PacerReport`` carries the sleep and the
messages; the node logs them. ``set_factor`` changes the factor on the way
(``mico_sim``'s ``~set_real_time_factor``: the demonstrator slows a
simulation it cannot keep up with).
"""
from __future__ import annotations

import collections
from dataclasses import dataclass
from typing import Deque, Optional, Tuple


RECENT = 0.25  # wall s: the speed a warning quotes is over this much


@dataclass(frozen=True)
class PacerReport:
    """What one step changed: the sleep before the next and, at most once per episode, a message."""

    sleep: float  # wall seconds
    message: str = ''
    behind: bool = False  # in an episode of falling behind
    speed: float = 1.0  # over the last window, of the factor asked (1: on time)


def _checked(factor: float) -> float:
    if not factor >= 0:  # NaN too
        raise ValueError(f'real-time factor must be 0 or more, got {factor!r}')
    return factor


class RealTimePacer:
    """Sleep times that keep simulated time at ``factor`` x the wall clock; reports when it cannot.

    ``factor`` 0 runs as fast as possible (no sleeping, never behind).
    """

    def __init__(self, factor: float, window: float = 1.0, slack: float = 0.05, max_debt: float = 0.2,
                 first_look: float = 0.5, recover_after: float = 5.0):
        self.factor, self.window, self.slack, self.max_debt = _checked(factor), window, slack, max_debt
        self.first_look = first_look  # s of wall history before the speed is judged
        self.recover_after = recover_after  # s on time before an episode is over (no flurry of warnings)
        self._on_time_since: Optional[float] = None
        self.lost = 0.0  # simulated seconds given up since the start (beyond max_debt)
        self.episodes = 0  # times it fell behind
        self.worst = 0.0  # lowest speed in the current episode, x real time
        self._history: Deque[Tuple[float, float]] = collections.deque()
        self._anchor: Optional[Tuple[float, float]] = None
        self._behind = False
        self._episode_lost = 0.0

    def set_factor(self, factor: float, wall: float, simulated: float) -> None:
        """Run at ``factor`` from here on (as asked while running); ValueError for a negative one."""
        self.factor = _checked(factor)
        self._behind, self._on_time_since, self._episode_lost = False, None, 0.0
        self.restart(wall, simulated)

    def restart(self, wall: float, simulated: float) -> None:
        """Start afresh from here (after a pause: the wall time in between is no delay)."""
        self._anchor = (wall, simulated)
        self._history.clear()
        self._history.append((wall, simulated))

    def step(self, wall: float, simulated: float) -> PacerReport:
        """After a step that reached ``simulated`` s at ``wall`` s: how long to sleep, and what to say."""
        if self._anchor is None:
            self.restart(wall, simulated)
        if self.factor == 0:
            return PacerReport(0.0)
        anchor_wall, anchor_sim = self._anchor
        due = anchor_sim + (wall - anchor_wall) * self.factor  # where simulated time should be
        sleep = 0.0
        if simulated > due:
            sleep = (simulated - due) / self.factor
        elif due - simulated > self.max_debt:  # give up what is beyond the debt: no burst later
            dropped = due - simulated - self.max_debt
            self.lost += dropped
            self._episode_lost += dropped
            self._anchor = (anchor_wall, anchor_sim - dropped)
        message, behind, speed = self._judge(wall + sleep, simulated)
        return PacerReport(sleep, message, behind, speed)

    def _judge(self, wall: float, simulated: float) -> Tuple[str, bool, float]:
        history = self._history
        history.append((wall, simulated))
        while len(history) > 2 and wall - history[1][0] >= self.window:
            history.popleft()
        span = wall - history[0][0]
        if span < self.first_look:
            return '', self._behind, 1.0
        speed = (simulated - history[0][1]) / span / self.factor  # of the factor
        if not self._behind and speed < 1.0 - self.slack:
            self._behind, self.worst, self.episodes = True, speed, self.episodes + 1
            short = (1.0 - speed) * span * self.factor
            recent = next(point for point in history if wall - point[0] <= RECENT)
            now = (simulated - recent[1]) / max(wall - recent[0], 1e-9)
            return (f'falling behind real time: {now:.2f}x over the last {wall - recent[0]:.2f} s '
                    f'(asked {self.factor:g}x), {short:.2f} s of simulated time short over the last '
                    f'{span:.1f} s'), True, speed
        if self._behind:
            self.worst = min(self.worst, speed)
            if speed < 1.0 - self.slack or span < self.window:
                self._on_time_since = None
            elif self._on_time_since is None:
                self._on_time_since = wall
            if self._on_time_since is not None and wall - self._on_time_since >= self.recover_after:
                self._behind, self._on_time_since = False, None
                lost, self._episode_lost = self._episode_lost, 0.0
                return (f'keeping up with real time again (at worst {self.worst * self.factor:.2f}x; '
                        f'{lost:.2f} s of simulated time given up)'), False, speed
        return '', self._behind, speed
