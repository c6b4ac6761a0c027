"""Xbox teleoperation of the MICO arm: Joy readings in, driver commands out.

The pure core of ``xbox_teleop`` (no rospy). ``TeleopCore.on_joy`` takes each
``sensor_msgs/Joy`` reading with its arrival time; ``TeleopCore.tick`` runs at
the driver's command rate and says what to publish: an arm twist, a base
twist, a finger goal, a home request, a mode change and log lines.

Safety rules, all tested without ROS (the shaping of commands is ``shaping``):

* Deadzone with rescaling: an axis value inside the deadzone counts as 0, and
  outside it ramps from 0 at the edge to 1 at full deflection (no jump).
* Speed clamps on the norm of the linear and of the angular velocity (the
  direction is kept), then an acceleration limit on speeding up only:
  slowing down and stopping are immediate, so the limit can never keep the
  arm moving after the sticks are released.
* Triggers that read 0 before their first touch count as at rest.
* No Joy for ``joy_timeout`` (by arrival time: drivers repeat old stamps):
  zero on every tick until fresh input. Release of every input: one zero,
  then silence. Shutdown: zero.
* The assistance button (``assist_toggle``) is a press, reported once in
  arm mode (``Commands.assist_toggle``); the core does nothing else with it.
* Base mode needs Back + Start held for ``mode_hold`` with every motion input
  centred; the base moves only while the deadman is held, the arm gets zero.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Set, Tuple

from .config import TeleopSettings
from .joy_layout import ARM_TARGETS, MOTION_TARGETS, PRESS_THRESHOLD, TRIGGER_REST, Entry, Layout
from .shaping import AccelerationLimiter, ModeSwitch, OutputGate, Vector, apply_deadzone, clamp_norm

ARM_ZERO: Vector = (0.0,) * 6
BASE_ZERO: Vector = (0.0, 0.0)
MODES = ('arm', 'base')


@dataclass
class Commands:
    """What one tick asks the node to do; None means publish nothing."""

    arm: Optional[Vector] = None
    base: Optional[Vector] = None
    fingers: Optional[float] = None
    home: bool = False
    mode: Optional[str] = None
    control_mode: Optional[str] = None  # the layout's control mode, when it changed
    assist_toggle: bool = False  # the assistance button was pressed (``assist.Assistant.toggle``)
    log: List[Tuple[str, str]] = field(default_factory=list)


class TeleopCore:
    """The teleop's state: feed it Joy readings and ticks, publish what it returns."""

    def __init__(self, layout: Layout, settings: TeleopSettings):
        self.layout = layout
        self.settings = settings
        s = settings
        self.arm_limiter = AccelerationLimiter((s.max_linear_acceleration,) * 3
                                               + (s.max_angular_acceleration,) * 3)
        self.base_limiter = AccelerationLimiter((s.max_linear_acceleration,
                                                 s.max_angular_acceleration))
        self.arm_gate = OutputGate(6)
        self.base_gate = OutputGate(2)
        self.mode_switch = ModeSwitch(s.mode_hold)
        self.control_mode = layout.modes[0] if layout.modes else ''
        self._pending_next_mode = False
        self._axes: List[float] = []
        self._buttons: List[int] = []
        self._shape: Optional[Tuple[int, int]] = None
        self._ignored: Set[int] = set()        # ids of entries the pad cannot serve
        self._ignored_triggers: Set[int] = set()
        self._touched: Set[int] = set()        # trigger axes seen away from 0
        self._reported: Set[str] = set()
        self._last_arrival: Optional[float] = None
        self._last_tick: Optional[float] = None
        self._stale = False
        self._edges_armed = False
        self._held: Dict[str, bool] = {}
        self._pending_home = False
        self._pending_toggle = False
        self._pending_finger: Optional[float] = None
        self._finger_reported: Optional[float] = None
        self._finger_goal: Optional[float] = None
        self._step_direction = 0
        self._next_step = math.inf

    @property
    def mode(self) -> str:
        return self.mode_switch.mode

    # -- input ------------------------------------------------------------
    def on_joy(self, axes: Sequence[float], buttons: Sequence[int], now: float) -> List[str]:
        """Take one Joy reading that arrived at ``now``; returns problems to log (each once)."""
        problems = []
        clean_axes = []
        for index, value in enumerate(axes):
            value = float(value)
            if not math.isfinite(value):
                problems += self._once(f'axis {index} read {value}: taken as 0')
                value = 0.0
            clean_axes.append(value)
        self._axes = clean_axes
        self._buttons = [int(b) for b in buttons]
        shape = (len(self._axes), len(self._buttons))
        if shape != self._shape:
            self._shape = shape
            found = self.layout.problems_for(*shape)
            self._ignored = {id(entry) for entries, _ in found for entry in entries}
            problems += [text for _, text in found for text in self._once(text)]
            bad = self.layout.trigger_problems_for(shape[0])
            self._ignored_triggers = {axis for axis, _ in bad}
            problems += [text for _, text in bad for text in self._once(text)]
        for axis in self.layout.trigger_axes:
            if axis < len(self._axes) and self._axes[axis] != 0.0:
                self._touched.add(axis)
        self._last_arrival = now
        self._catch_edges()
        return problems

    def set_finger_position(self, raw: float) -> None:
        """The fingers' position as the driver reports it (raw counts)."""
        if math.isfinite(raw):
            self._finger_reported = float(raw)

    def _once(self, text: str) -> List[str]:
        if text in self._reported:
            return []
        self._reported.add(text)
        return [text]

    def _reading(self, entry: Entry) -> float:
        if entry.kind == 'button':
            return float(self._buttons[entry.index])
        value = self._axes[entry.index]
        if (entry.index in self.layout.trigger_axes and entry.index not in self._touched
                and entry.index not in self._ignored_triggers):
            return TRIGGER_REST
        return value

    def _value(self, entry: Entry) -> float:
        if id(entry) in self._ignored:
            return 0.0
        value = entry.scale * self._reading(entry) + entry.offset
        if entry.kind == 'axis' and entry.target in MOTION_TARGETS:
            value = apply_deadzone(value, self.settings.deadzone)
        return value

    def _fraction(self, target: str) -> float:
        return sum(self._value(e) for e in self.layout.entries_for(target, self.control_mode))

    def _pressed(self, target: str) -> bool:
        entries = [e for e in self.layout.entries_for(target, self.control_mode)
                   if id(e) not in self._ignored]
        return bool(entries) and all(self._value(e) >= PRESS_THRESHOLD for e in entries)

    def _centred(self) -> bool:
        return all(self._value(e) == 0.0 for e in self.layout.entries
                   if e.target in MOTION_TARGETS and id(e) not in self._ignored
                   and (not e.mode or e.mode == self.control_mode))

    def _catch_edges(self) -> None:
        # Presses are caught as Joy arrives, so a tap shorter than a tick counts.
        # The first reading only sets the baseline: a button held at start-up
        # does nothing until pressed again.
        s = self.settings
        for target in ('home', 'fingers_open', 'fingers_close', 'next_mode', 'assist_toggle'):
            pressed = self._pressed(target)
            if self._edges_armed and pressed and not self._held.get(target, False):
                if target == 'next_mode':
                    self._pending_next_mode = bool(self.layout.modes)
                elif target == 'home':
                    self._pending_home = True
                elif target == 'assist_toggle':
                    self._pending_toggle = True
                else:
                    self._pending_finger = s.finger_open if target == 'fingers_open' \
                        else s.finger_closed
            self._held[target] = pressed
        self._edges_armed = True

    # -- output -----------------------------------------------------------
    def tick(self, now: float) -> Commands:
        """What to publish at ``now`` (called at ``settings.rate``)."""
        s = self.settings
        out = Commands()
        period = 1.0 / s.rate
        dt = period if self._last_tick is None else min(max(now - self._last_tick, 0.0),
                                                        2 * period)
        self._last_tick = now
        if self._last_arrival is None:
            return out
        if now - self._last_arrival > s.joy_timeout:
            if not self._stale:
                self._stale = True
                self._forget_input()
                out.log.append(('warn', f'no Joy message for {s.joy_timeout:g} s: commanding '
                                        'zero until fresh input'))
            out.arm = self.arm_gate.stale()
            out.base = self.base_gate.stale()
            return out
        if self._stale:
            self._stale = False
            out.log.append(('info', 'Joy input is back'))

        event = self.mode_switch.update(self._pressed('mode_switch'), self._centred(), now)
        if event == 'switched':
            self.arm_limiter.reset()
            self.base_limiter.reset()
            self._forget_presses()
            out.mode = self.mode
            out.log.append(('info', 'base mode: the left stick drives cmd_vel while the deadman '
                                    'is held; the arm is stopped' if self.mode == 'base' else
                            'arm mode: the pad drives the arm; the base is stopped'))
        elif event == 'refused':
            target = 'base' if self.mode == 'arm' else 'arm'
            out.log.append(('warn', f'switch to {target} mode refused: centre the sticks and '
                                    'release the triggers and bumpers first (keep Back+Start held)'))

        if self.mode == 'arm':
            self._step_control_mode(out)
            arm_target = self._arm_target()
            base_target = BASE_ZERO
            self._fingers_and_home(now, out)
        else:
            arm_target = ARM_ZERO
            base_target = self._base_target()
            self._forget_presses()
        out.arm = self.arm_gate.fresh(self.arm_limiter.step(arm_target, dt))
        out.base = self.base_gate.fresh(self.base_limiter.step(base_target, dt))
        return out

    def shutdown(self) -> Commands:
        """Zero for every stream this node has commanded."""
        out = Commands()
        self.arm_limiter.reset()
        self.base_limiter.reset()
        if self.arm_gate.ever_published:
            out.arm = ARM_ZERO
        if self.base_gate.ever_published:
            out.base = BASE_ZERO
        return out

    def _arm_target(self) -> Vector:
        s = self.settings
        fractions = [self._fraction(t) for t in ARM_TARGETS]
        linear = clamp_norm([s.scale * f for f in fractions[:3]], s.max_linear_speed)
        angular = clamp_norm([s.scale * f for f in fractions[3:]], s.max_angular_speed)
        return linear + angular

    def _step_control_mode(self, out: Commands) -> None:
        if not self._pending_next_mode:
            return
        self._pending_next_mode = False
        if not self._centred():
            out.log.append(('warn', f'change from {self.control_mode} mode refused: centre the '
                                    'sticks and release the triggers first, then press again'))
            return
        self.control_mode = self.layout.next_mode(self.control_mode)
        self.arm_limiter.reset()
        self._forget_presses()
        out.control_mode = self.control_mode
        moves = sorted({e.target for e in self.layout.entries if e.mode == self.control_mode})
        out.log.append(('info', f'{self.control_mode} mode: {", ".join(moves)}'))

    def _base_target(self) -> Vector:
        s = self.settings
        if not self._pressed('deadman'):
            return BASE_ZERO
        forward = s.base_speed * self._fraction('base_linear_x')
        turn = s.base_turn * self._fraction('base_angular_z')
        return (max(-s.base_speed, min(s.base_speed, forward)),
                max(-s.base_turn, min(s.base_turn, turn)))

    def _fingers_and_home(self, now: float, out: Commands) -> None:
        s = self.settings
        if self._pending_home:
            out.home = True
            self._pending_home = False
        out.assist_toggle, self._pending_toggle = self._pending_toggle, False
        goal = self._pending_finger
        self._pending_finger = None
        direction = int(self._pressed('fingers_step_close')) - int(self._pressed('fingers_step_open'))
        if direction == 0:
            self._step_direction = 0
        elif direction != self._step_direction:
            self._step_direction = direction
            start = self._finger_reported if self._finger_reported is not None else self._finger_goal
            if start is None:
                self._next_step = math.inf
                out.log.append(('warn', 'finger position unknown (nothing on the driver\'s '
                                        'finger position topic yet, no goal sent): D-pad step '
                                        'ignored; D-pad up/down open or close fully'))
            else:
                goal = self._stepped(start, direction)
                self._next_step = now + s.finger_step_interval
        elif now >= self._next_step and self._finger_goal is not None:
            stepped = self._stepped(self._finger_goal, direction)
            self._next_step += s.finger_step_interval
            if stepped != self._finger_goal:     # at the end of travel: nothing new to ask
                goal = stepped
        if goal is not None:
            self._finger_goal = goal
            out.fingers = goal

    def _stepped(self, start: float, direction: int) -> float:
        s = self.settings
        towards_closed = 1.0 if s.finger_closed >= s.finger_open else -1.0
        low, high = sorted((s.finger_open, s.finger_closed))
        return max(low, min(high, start + direction * towards_closed * s.finger_step))

    def _forget_presses(self) -> None:
        self._pending_next_mode = False
        self._pending_home = False
        self._pending_toggle = False
        self._pending_finger = None
        self._step_direction = 0

    def _forget_input(self) -> None:
        # After a gap the pad may have been unplugged and re-read from scratch:
        # untouched triggers read 0 again, and nothing held is still held.
        self._touched.clear()
        self.arm_limiter.reset()
        self.base_limiter.reset()
        self.mode_switch.reset()
        self._forget_presses()
