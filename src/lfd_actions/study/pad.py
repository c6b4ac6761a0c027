"""Playing a pad: the Joy reading that makes a layout ask for given speeds and presses.

The inverse of ``teleop.core``'s mapping, for the scripted operator: it is
given a fraction of full speed for motion targets (``linear_x`` ..
``angular_z``) and a set of action targets to press (``fingers_close``,
``next_mode``, ...), and sets the pad's sticks, triggers and buttons so that
the teleop, reading them through the same layout, gets just that.

* A motion target is played on one of its axis entries that can reach the
  fraction (within the stick's travel), deflected past the deadzone as the
  teleop's rescaling needs. A target mapped only to buttons (the bumpers'
  yaw) is held down while the fraction asked is over ``BUTTON_THRESHOLD``
  of the button's, and let go below, as a person taps a bumper.
* An action target has every one of its entries pressed (a chord).
* Only entries of the layout's current control ``mode`` are used; the
  operator switches modes itself (``next_mode``).
* Everything else rests: sticks at 0, triggers (``trigger_axes``) at +1.

``parse_step`` and ``pad_readings`` are the ``pad`` command's: steps typed
as ``linear_z:3`` (up at full speed for 3 s) or ``fingers_open:2``, played
through the same layout.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

from ..teleop.joy_layout import ACTION_TARGETS, ARM_TARGETS, MOTION_TARGETS, PRESS_THRESHOLD, Entry, Layout

Reading = Tuple[List[float], List[int]]
BUTTON_THRESHOLD = 0.15


class PadPlayer:
    """Builds Joy readings for ``layout`` (deadzone as the teleop's ``~deadzone``)."""

    def __init__(self, layout: Layout, deadzone: float = 0.2, n_axes: int = 8, n_buttons: int = 11):
        self.layout, self.deadzone = layout, deadzone
        axes = [e.index for e in layout.entries if e.kind == 'axis'] + list(layout.trigger_axes)
        buttons = [e.index for e in layout.entries if e.kind == 'button']
        self.n_axes = max([n_axes] + [i + 1 for i in axes])
        self.n_buttons = max([n_buttons] + [i + 1 for i in buttons])

    def rest(self) -> Reading:
        axes = [0.0] * self.n_axes
        for axis in self.layout.trigger_axes:
            axes[axis] = 1.0
        return axes, [0] * self.n_buttons

    def reading(self, fractions: Dict[str, float], presses: Iterable[str] = (), mode: str = '') -> Reading:
        """Sticks and buttons for these motion fractions and action presses, in ``mode``.

        Raises ValueError for a target the layout does not map in ``mode``.
        """
        axes, buttons = self.rest()
        for target in presses:
            entries = self.layout.entries_for(target, mode)
            if not entries:
                raise ValueError(f'{self.layout.source} maps no {target} in {mode or "any"} mode')
            for entry in entries:
                self._press(entry, axes, buttons)
        for target, fraction in fractions.items():
            if target not in MOTION_TARGETS:
                raise ValueError(f'{target} is not a motion target')
            if fraction == 0.0:
                continue
            entries = self.layout.entries_for(target, mode)
            if not entries:
                raise ValueError(f'{self.layout.source} maps no {target} in {mode or "any"} mode')
            placed = self._on_axis(entries, fraction)
            if placed is not None:
                axes[placed[0]] = placed[1]
            else:
                self._button(target, entries, fraction, buttons)
        return axes, buttons

    def maps(self, target: str, mode: str = '') -> bool:
        return bool(self.layout.entries_for(target, mode))

    def _on_axis(self, entries, fraction: float) -> Optional[Tuple[int, float]]:
        # The entry's value must land where the teleop's deadzone rescaling
        # gives back the fraction: |v| = deadzone + (1 - deadzone) |f|.
        wanted = math.copysign(self.deadzone + (1.0 - self.deadzone) * min(abs(fraction), 1.0), fraction)
        for entry in entries:
            if entry.kind != 'axis' or entry.scale == 0.0:
                continue
            reading = (wanted - entry.offset) / entry.scale
            if -1.0 - 1e-9 <= reading <= 1.0 + 1e-9:
                return entry.index, max(-1.0, min(1.0, reading))
        return None

    def _button(self, target: str, entries, fraction: float, buttons: List[int]) -> None:
        matching = [e for e in entries if e.kind == 'button' and e.scale * fraction > 0]
        if not matching:
            raise ValueError(f'{self.layout.source} cannot drive {target} at {fraction:+.2f}')
        entry = matching[0]
        if abs(fraction / entry.scale) >= BUTTON_THRESHOLD:
            buttons[entry.index] = 1

    @staticmethod
    def _press(entry: Entry, axes: List[float], buttons: List[int]) -> None:
        if entry.kind == 'button':
            buttons[entry.index] = 1 if entry.scale * 1.0 + entry.offset >= PRESS_THRESHOLD else 0
            return
        for reading in (1.0, -1.0):
            if entry.scale * reading + entry.offset >= PRESS_THRESHOLD:
                axes[entry.index] = reading
                return
        raise ValueError(f'{entry.describe()} can never be pressed')


# A pad played from a terminal (the ``pad`` command): steps of what the teleop
# is to do, each held for a time, as a person without a pad would script it.
MAX_STEP = 600.0  # s: a longer step is a typing mistake


@dataclass(frozen=True)
class PadStep:
    """``fractions`` of full speed and ``presses`` held for ``seconds``; both empty: rest."""

    seconds: float
    fractions: Dict[str, float] = field(default_factory=dict)
    presses: Tuple[str, ...] = ()


def parse_step(word: str) -> PadStep:
    """One step, ``TARGET[=FRACTION][,TARGET...]:SECONDS`` or ``rest:SECONDS``.

    A motion target (``linear_x`` .. ``angular_z``) runs at FRACTION of full
    speed (-1 to 1, default 1); an action target (``fingers_open``, ``home``,
    ...) is pressed. ValueError says what is wrong with the word.
    """
    what, colon, seconds_text = word.rpartition(':')
    if not colon or not what:
        raise ValueError(f'{word!r}: a step is TARGET[=FRACTION][,TARGET...]:SECONDS, '
                         'for example linear_z:3 or fingers_open:2')
    try:
        seconds = float(seconds_text)
    except ValueError:
        raise ValueError(f'{word!r}: {seconds_text!r} is not a number of seconds') from None
    if not 0.0 < seconds <= MAX_STEP:
        raise ValueError(f'{word!r}: a step lasts more than 0 and at most {MAX_STEP:g} s')
    if what == 'rest':
        return PadStep(seconds)
    fractions: Dict[str, float] = {}
    presses: List[str] = []
    for item in what.split(','):
        target, equals, fraction_text = item.partition('=')
        if target in ARM_TARGETS:
            try:
                fraction = float(fraction_text) if equals else 1.0
            except ValueError:
                raise ValueError(f'{word!r}: {fraction_text!r} is not a fraction of full speed') from None
            if not -1.0 <= fraction <= 1.0 or math.isnan(fraction):
                raise ValueError(f'{word!r}: {target} takes a fraction of full speed from -1 to 1')
            fractions[target] = fraction
        elif target in ACTION_TARGETS and target not in ('deadman', 'mode_switch'):
            if equals:
                raise ValueError(f'{word!r}: {target} is pressed, it takes no fraction')
            presses.append(target)
        else:
            raise ValueError(f'{word!r}: unknown target {target!r} (motion: {", ".join(ARM_TARGETS)}; '
                             f'pressed: {", ".join(t for t in ACTION_TARGETS if t not in ("deadman", "mode_switch"))})')
    return PadStep(seconds, fractions, tuple(presses))


def pad_readings(player: PadPlayer, steps: Sequence[PadStep], rate: float,
                 mode: str = '') -> List[Reading]:
    """The Joy readings, one per tick at ``rate`` (Hz), that play ``steps``; ValueError for a
    target the layout does not map."""
    readings: List[Reading] = []
    for step in steps:
        reading = player.reading(step.fractions, step.presses, mode)
        readings.extend([reading] * max(1, int(round(step.seconds * rate))))
    return readings
