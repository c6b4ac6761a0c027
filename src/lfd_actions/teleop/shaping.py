"""How the teleop shapes its commands: deadzone, speed clamps, acceleration limit, mode switch, output gate.

Each is a small rule of ``core.TeleopCore`` with its own state, tested on
its own:

* ``apply_deadzone``: an axis value inside the deadzone counts as 0, and
  outside it ramps from 0 at the edge to 1 at full deflection (no jump).
* ``clamp_norm``: the norm of a velocity is clamped, its direction kept.
* ``AccelerationLimiter``: speeding up is limited; slowing down and stopping
  are immediate, so the limit can never keep the arm moving after the
  sticks are released.
* ``ModeSwitch``: Back + Start held for ``mode_hold`` with every motion
  input centred toggles arm and base mode.
* ``OutputGate``: a stream publishes while moving, one zero on release, and
  zeros while the input is stale.
"""
from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

Vector = Tuple[float, ...]


def apply_deadzone(value: float, deadzone: float) -> float:
    """0 inside the deadzone; outside, rescaled to start at 0 from its edge (1 stays 1)."""
    magnitude = abs(value)
    if magnitude <= deadzone:
        return 0.0
    return math.copysign((magnitude - deadzone) / (1.0 - deadzone), value)


def clamp_norm(vector: Sequence[float], limit: float) -> Vector:
    """``vector`` scaled down, direction kept, so that its norm is at most ``limit``."""
    norm = math.sqrt(sum(v * v for v in vector))
    if norm <= limit or norm == 0.0:
        return tuple(float(v) for v in vector)
    return tuple(v * limit / norm for v in vector)


def limit_growth(current: float, target: float, max_step: float) -> float:
    """One component after a tick: speeding up by at most ``max_step``, slowing at once.

    A reversal stops first (at once) and then speeds up from zero.
    """
    if target == 0.0 or (current != 0.0 and (current > 0) != (target > 0)):
        current = 0.0
    if abs(target) <= abs(current):
        return target
    return math.copysign(min(abs(target), abs(current) + max_step), target)


class AccelerationLimiter:
    """Limits how fast each component of a velocity may grow (per second)."""

    def __init__(self, accelerations: Sequence[float]):
        self.accelerations = tuple(accelerations)
        self.current: Vector = (0.0,) * len(self.accelerations)

    def reset(self) -> None:
        self.current = (0.0,) * len(self.accelerations)

    def step(self, target: Sequence[float], dt: float) -> Vector:
        self.current = tuple(
            t if a == 0 else limit_growth(c, t, a * dt)   # acceleration 0: no limit
            for c, t, a in zip(self.current, target, self.accelerations))
        return self.current


class ModeSwitch:
    """Back + Start held for ``hold`` seconds toggles arm/base, once per hold.

    While the hold is long enough but a motion input is off centre, the switch
    is refused (said once) and happens as soon as everything is centred, if
    the chord is still held.
    """

    def __init__(self, hold: float, mode: str = 'arm'):
        self.hold = hold
        self.mode = mode
        self.reset()

    def reset(self) -> None:
        self._since: Optional[float] = None
        self._done = False
        self._refused = False

    def update(self, chord_held: bool, centred: bool, now: float) -> Optional[str]:
        """'switched' or 'refused' when that happens, else None."""
        if not chord_held:
            self.reset()
            return None
        if self._since is None:
            self._since = now
        if self._done or now - self._since < self.hold:
            return None
        if not centred:
            if self._refused:
                return None
            self._refused = True
            return 'refused'
        self.mode = 'base' if self.mode == 'arm' else 'arm'
        self._done = True
        return 'switched'


class OutputGate:
    """When a command stream publishes: while moving; one zero on release; zeros when stale."""

    def __init__(self, size: int):
        self.zero: Vector = (0.0,) * size
        self.active = False
        self.ever_published = False

    def fresh(self, command: Vector) -> Optional[Vector]:
        if any(command):
            self.active = self.ever_published = True
            return command
        if self.active:
            self.active = False
            return self.zero
        return None

    def stale(self) -> Optional[Vector]:
        # Zero on every tick: the driver (or a dropped connection) must never be
        # left with a moving command, and a late subscriber still hears it.
        self.active = False
        return self.zero if self.ever_published else None
