"""The robot side's command guard: only what the operator means now reaches the driver.

The pure core of ``command_guard`` (no rospy). When the teleop runs on
another computer, its velocity commands, finger goals and home requests
cross the network by TCP. A link that drops keeps what was sent meanwhile
and delivers it when it comes back, seconds late, often after the operator
has let go: the driver would execute it. The guard sits on the robot's
computer, between the operator's stamped commands and the driver, and lets
a command through only while it is fresh:

* **Age** (``check_stamps``): a command stamped more than ``max_age`` before
  the robot's clock, or more than ``max_age`` after it, is refused. This
  needs the two clocks to agree (chrony or similar); when they do not, every
  command is refused and ``clock_offset`` says by how much they disagree, so
  the guard reports a clock fault instead of dropping commands silently.
* **Pace** (``check_pace``): after a silence of ``silence`` seconds, nothing
  is forwarded until commands spanning ``resume_span`` seconds of stamps
  have arrived at least half as spread out in time as they were sent. A
  backlog arrives all at once; an operator's stream arrives at its own pace.
  This rule needs no clock, but a backlog that trickles in (a weak wireless
  link coming back) can pass it: the age rule is the one that holds.
* Whenever a command is refused after a moving one was forwarded, and when
  forwarded commands stop for ``timeout`` seconds, the driver gets one zero.

Finger goals and home requests are judged by age alone (``fresh_request``):
one request is no stream to pace.
"""
from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import dataclass
from typing import Deque, Optional, Sequence, Tuple

Vector = Tuple[float, ...]
ZERO: Vector = (0.0,) * 6
# Commands a steady stream must show before their common age counts as a clock offset.
CLOCK_EVIDENCE = 5
WAITING = 'resuming after a silence: waiting for'


@dataclass(frozen=True)
class GuardSettings:
    """The guard's rules (seconds)."""

    max_age: float = 0.2
    check_stamps: bool = True
    check_pace: bool = True
    silence: float = 0.25
    resume_span: float = 0.1
    timeout: float = 0.2
    clock_window: float = 1.0

    def __post_init__(self):
        for name in ('max_age', 'silence', 'resume_span', 'timeout', 'clock_window'):
            if not getattr(self, name) > 0:
                raise ValueError(f'{name} must be > 0, got {getattr(self, name)!r}')
        if not (self.check_stamps or self.check_pace):
            raise ValueError('check_stamps and check_pace are both off: the guard would pass '
                             'a stale backlog on to the driver')


@dataclass
class Verdict:
    """What to send the driver for one command (None: nothing) and why it was refused.

    ``routine``: held by design (the pace rule waiting after a silence, as at
    every new stick push), not a fault worth a warning.
    """

    command: Optional[Vector] = None
    refused: str = ''
    routine: bool = False


class CommandGuard:
    """Judges each arriving velocity command; feed it commands and ticks."""

    def __init__(self, settings: GuardSettings = GuardSettings()):
        self.settings = settings
        self.forwarded = 0
        self.refused = 0
        self.clock_offset: Optional[float] = None   # s the robot's clock is ahead of the sender's
        self._moving = False
        self._last_forward: Optional[float] = None
        self._last_arrival: Optional[float] = None
        self._last_stamp: Optional[float] = None
        self._resume_from: Optional[Tuple[float, float]] = None   # (stamp, arrival)
        self._recent: Deque[Tuple[float, float]] = deque()          # (arrival, stamp)

    # -- velocity commands ----------------------------------------------------
    def on_command(self, stamp: float, arrival: float, velocity: Sequence[float]) -> Verdict:
        """A command stamped ``stamp`` by the sender arrived at ``arrival`` (robot clock)."""
        velocity = tuple(float(v) for v in velocity)
        if len(velocity) != 6 or not all(math.isfinite(v) for v in velocity + (stamp,)):
            return self._refuse(f'command {velocity} stamped {stamp} is not six finite numbers')
        silent = self._last_arrival is None or arrival - self._last_arrival > self.settings.silence
        if self._last_stamp is not None and stamp <= self._last_stamp:
            if self._last_stamp - stamp <= self.settings.max_age:
                return self._refuse(f'command stamped {stamp:.3f}, not after the previous one '
                                    f'({self._last_stamp:.3f}): out of order or repeated')
            # Further back: the sender's clock was set back (or another sender took over).
            # Judge it as a new stream rather than refuse it until the old stamps are passed.
            silent = True
        self._last_stamp, self._last_arrival = stamp, arrival
        self._remember(arrival, stamp)
        # Both rules see every command: the pace rule's state must follow the stream.
        too_old = self._stamp_problem(stamp, arrival)
        unpaced = self._pace_problem(stamp, arrival, silent)
        reason = too_old or unpaced
        if reason:
            return self._refuse(reason, routine=not too_old and unpaced.startswith(WAITING))
        self.forwarded += 1
        self.clock_offset = None
        self._moving = any(velocity)
        self._last_forward = arrival
        return Verdict(command=velocity)

    def tick(self, now: float) -> Verdict:
        """Zero once when forwarded commands stopped ``timeout`` ago while moving."""
        if self._moving and now - self._last_forward > self.settings.timeout:
            self._moving = False
            return Verdict(command=ZERO, refused=f'no fresh command for {self.settings.timeout:g} '
                                                 's: commanding zero')
        return Verdict()

    # -- single requests (finger goals, home) -----------------------------------
    def fresh_request(self, stamp: float, now: float) -> str:
        """'' if a request stamped ``stamp`` may run at ``now``; else why not."""
        if not self.settings.check_stamps:
            return ''
        if not math.isfinite(stamp) or stamp <= 0:
            return f'request has no stamp ({stamp}): not run'
        return self._age_problem(now - stamp, 'request')

    # -- the rules ------------------------------------------------------------
    def _stamp_problem(self, stamp: float, arrival: float) -> str:
        if not self.settings.check_stamps:
            return ''
        problem = self._age_problem(arrival - stamp, 'command')
        if problem:
            self.clock_offset = self._steady_offset()
            if self.clock_offset is not None:
                side = 'behind' if self.clock_offset > 0 else 'ahead of'
                return (f'every command of the last {self.settings.clock_window:g} s arrived '
                        f'{abs(self.clock_offset):.2f} s off at a steady pace: the operator\'s '
                        f'clock seems {abs(self.clock_offset):.2f} s {side} the robot\'s '
                        f'(tolerance ~max_age {self.settings.max_age:g} s). Commands are refused '
                        'until the clocks agree: synchronise them (chrony)')
        return problem

    def _age_problem(self, age: float, what: str) -> str:
        limit = self.settings.max_age
        if age > limit:
            return f'{what} sent {age:.2f} s ago (more than ~max_age {limit:g} s): not run'
        if age < -limit:
            return (f'{what} stamped {-age:.2f} s in the future (more than ~max_age {limit:g} s): '
                    'not run; is the operator\'s clock ahead?')
        return ''

    def _pace_problem(self, stamp: float, arrival: float, silent: bool) -> str:
        if not self.settings.check_pace:
            return ''
        if silent:
            self._resume_from = (stamp, arrival)
        if self._resume_from is None:
            return ''
        first_stamp, first_arrival = self._resume_from
        sent_over, arrived_over = stamp - first_stamp, arrival - first_arrival
        if sent_over < self.settings.resume_span - 1e-6:   # (stamps are float sums)
            return (f'{WAITING} {self.settings.resume_span:g} s of commands arriving at the pace '
                    'they were sent')
        if arrived_over < 0.5 * sent_over:
            # A backlog: commands sent over sent_over seconds arrived together. Start again.
            self._resume_from = (stamp, arrival)
            return (f'{sent_over:.2f} s of commands arrived within {arrived_over:.3f} s after a '
                    'silence: a backlog (a link that came back?), not an operator')
        self._resume_from = None
        return ''

    def _remember(self, arrival: float, stamp: float) -> None:
        self._recent.append((arrival, stamp))
        while self._recent and arrival - self._recent[0][0] > self.settings.clock_window:
            self._recent.popleft()

    def _steady_offset(self) -> Optional[float]:
        """The common age of recent commands if they show a clock offset, not a backlog.

        A clock offset: at least CLOCK_EVIDENCE commands over most of the window,
        arriving as spread out as they were sent, all beyond the tolerance on the
        same side, their ages within the tolerance of each other.
        """
        recent = list(self._recent)
        if len(recent) < CLOCK_EVIDENCE:
            return None
        arrived_over = recent[-1][0] - recent[0][0]
        sent_over = recent[-1][1] - recent[0][1]
        if arrived_over < 0.5 * self.settings.clock_window or arrived_over < 0.5 * sent_over:
            return None
        ages = [arrival - stamp for arrival, stamp in recent]
        limit = self.settings.max_age
        one_side = all(age > limit for age in ages) or all(age < -limit for age in ages)
        if not one_side or max(ages) - min(ages) > limit:
            return None
        return statistics.median(ages)

    def _refuse(self, reason: str, routine: bool = False) -> Verdict:
        self.refused += not routine
        if self._moving:
            self._moving = False
            return Verdict(command=ZERO, refused=reason, routine=routine)
        return Verdict(refused=reason, routine=routine)
