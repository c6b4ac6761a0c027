"""The Linux joystick API (``/dev/input/jsN``) read into Joy-style axes and buttons.

The pure core of ``joy_node`` (no rospy), for machines without the ROS
``joy`` package. The kernel sends 8-byte events, ``struct js_event {u32 time
(ms); s16 value; u8 type; u8 number}``, type 1 button, 2 axis, with flag
0x80 on the events that report the initial state when the device opens.

The readings follow the ``joy`` driver's convention, so a layout written for
one works with the other:

* axes in -1..1 with the kernel's sign flipped (the kernel reports left and up
  as negative; Joy reads +1 at left/up, and triggers +1 at rest, -1 pressed);
* a deadzone around centre, rescaled so values start at 0 from its edge;
* initial axis values are not reported (axes read 0 until first moved)
  unless ``default_trig_val`` is set; buttons are 0 or 1;
* buttons publish at once, axis changes after ``coalesce_interval`` (so a
  stick moved on two axes gives one message), and the last reading repeats at
  ``autorepeat_rate`` while nothing changes.
"""
from __future__ import annotations

import errno
import fcntl
import math
import os
import select
import struct
import time
from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

EVENT = struct.Struct('=IhBB')
JS_EVENT_BUTTON = 0x01
JS_EVENT_AXIS = 0x02
JS_EVENT_INIT = 0x80
AXIS_MAX = 32767.0

# ioctl numbers of linux/joystick.h: _IOR('j', 0x11, __u8), _IOR('j', 0x12, __u8),
# _IOC(_IOC_READ, 'j', 0x13, len).
JSIOCGAXES = 0x80016A11
JSIOCGBUTTONS = 0x80016A12
_JSIOCGNAME = 0x80006A13
_NAME_LENGTH = 128


@dataclass(frozen=True)
class JsEvent:
    """One kernel joystick event."""

    time_ms: int
    value: int
    type: int
    number: int

    @property
    def kind(self) -> int:
        return self.type & ~JS_EVENT_INIT

    @property
    def initial(self) -> bool:
        return bool(self.type & JS_EVENT_INIT)


def encode_event(time_ms: int, value: int, event_type: int, number: int) -> bytes:
    """The 8 bytes the kernel would send for this event (for tests and recordings)."""
    return EVENT.pack(time_ms & 0xFFFFFFFF, value, event_type, number)


class EventDecoder:
    """Bytes in, events out; a partial event waits for the rest of its bytes."""

    def __init__(self):
        self._pending = b''

    def feed(self, data: bytes) -> List[JsEvent]:
        data = self._pending + data
        usable = len(data) - len(data) % EVENT.size
        self._pending = data[usable:]
        return [JsEvent(*EVENT.unpack_from(data, offset)) for offset in range(0, usable, EVENT.size)]


def scale_axis(raw: int, deadzone: float) -> float:
    """A kernel axis value (-32767..32767) as Joy reports it, deadzone applied."""
    dead = AXIS_MAX * deadzone
    if raw > dead:
        value = raw - dead
    elif raw < -dead:
        value = raw + dead
    else:
        return 0.0
    # Sign flipped: the kernel reports left/up as negative, Joy as positive.
    return max(-1.0, min(1.0, -value / (AXIS_MAX * (1.0 - deadzone))))


class JoystickState:
    """The current axes and buttons, updated event by event."""

    def __init__(self, deadzone: float = 0.05, default_trig_val: bool = False,
                 n_axes: int = 0, n_buttons: int = 0):
        if not 0 <= deadzone <= 0.9:
            raise ValueError(f'deadzone must be in [0, 0.9], got {deadzone!r}')
        self.deadzone = deadzone
        self.default_trig_val = default_trig_val
        self.axes: List[float] = [0.0] * n_axes
        self.buttons: List[int] = [0] * n_buttons

    def apply(self, event: JsEvent) -> str:
        """'now' (a button: publish at once), 'soon' (an axis: coalesce) or '' (unknown)."""
        if event.kind == JS_EVENT_BUTTON:
            _grow(self.buttons, event.number, 0)
            self.buttons[event.number] = 1 if event.value else 0
            # Initial states arrive in a burst at open: collect them first.
            return 'soon' if event.initial else 'now'
        if event.kind == JS_EVENT_AXIS:
            _grow(self.axes, event.number, 0.0)
            # The kernel's initial axis values are those of when the device was
            # last closed, not now: like joy, trust an axis only once it moves.
            if not event.initial or self.default_trig_val:
                self.axes[event.number] = scale_axis(event.value, self.deadzone)
            return 'soon'
        return ''


def _grow(values: list, index: int, fill) -> None:
    if index >= len(values):
        values.extend([fill] * (index + 1 - len(values)))


class PublishSchedule:
    """When to publish: at once for buttons, after ``coalesce_interval`` for axes,
    and every ``1 / autorepeat_rate`` s while nothing changes (0: never repeat)."""

    def __init__(self, coalesce_interval: float = 0.001, autorepeat_rate: float = 20.0):
        if coalesce_interval < 0 or autorepeat_rate < 0:
            raise ValueError('coalesce_interval and autorepeat_rate must be >= 0, got '
                             f'{coalesce_interval!r} and {autorepeat_rate!r}')
        self.coalesce_interval = coalesce_interval
        self.repeat_interval = 1.0 / autorepeat_rate if autorepeat_rate > 0 else math.inf
        self._due = math.inf
        self._last_published: Optional[float] = None

    def on_event(self, urgency: str, now: float) -> None:
        if urgency == 'now':
            self._due = now
        elif urgency == 'soon':
            self._due = min(self._due, now + self.coalesce_interval)

    def next_due(self) -> float:
        repeat = math.inf if self._last_published is None else \
            self._last_published + self.repeat_interval
        return min(self._due, repeat)

    def due(self, now: float) -> bool:
        return now >= self.next_due()

    def published(self, now: float) -> None:
        self._due = math.inf
        self._last_published = now


def open_device(path: str) -> int:
    """A non-blocking file descriptor on the joystick device; OSError if it cannot be opened."""
    # Opened twice, as the joy driver does: the first open's initial events can
    # describe the pad as it was when last closed.
    os.close(os.open(path, os.O_RDONLY | os.O_NONBLOCK))
    return os.open(path, os.O_RDONLY | os.O_NONBLOCK)


def device_info(fd: int) -> Tuple[str, int, int]:
    """(name, axes, buttons) from the driver; ('unknown', 0, 0) if it will not say."""
    try:
        name = fcntl.ioctl(fd, _JSIOCGNAME | (_NAME_LENGTH << 16), bytes(_NAME_LENGTH))
        axes = fcntl.ioctl(fd, JSIOCGAXES, bytes(1))[0]
        buttons = fcntl.ioctl(fd, JSIOCGBUTTONS, bytes(1))[0]
    except OSError:
        return 'unknown', 0, 0
    return name.split(b'\0', 1)[0].decode('utf-8', 'replace') or 'unknown', axes, buttons


def open_problem(path: str, error: OSError) -> str:
    """Why ``path`` cannot be opened, and what to do, in one line."""
    if error.errno == errno.ENOENT:
        hint = 'no such device: is the pad plugged in (ls /dev/input/js*)?'
    elif error.errno in (errno.EACCES, errno.EPERM):
        hint = 'permission denied: add your user to the "input" group, or check udev rules'
    else:
        hint = error.strerror or str(error)
    return f'cannot open joystick {path}: {hint}'


class JoystickReader:
    """Reads a joystick device and calls ``publish(axes, buttons)``; survives unplugging.

    ``log(level, text)`` receives 'info', 'warn' and 'error' lines. The device
    is reopened every ``retry_interval`` s while it is missing: one error line
    when it is lost, one when it cannot be opened (with a hint), none while
    retrying. ``opener`` and ``clock`` exist so that tests can feed a
    pipe instead of a device.
    """

    def __init__(self, path: str, publish: Callable[[List[float], List[int]], None],
                 log: Callable[[str, str], None], deadzone: float = 0.05,
                 autorepeat_rate: float = 20.0, coalesce_interval: float = 0.001,
                 default_trig_val: bool = False, retry_interval: float = 1.0,
                 opener: Callable[[str], int] = open_device,
                 clock: Callable[[], float] = time.monotonic, poll_interval: float = 0.1):
        JoystickState(deadzone)                      # checks deadzone
        PublishSchedule(coalesce_interval, autorepeat_rate)
        if not retry_interval > 0:
            raise ValueError(f'retry_interval must be > 0, got {retry_interval!r}')
        self.path = path
        self.publish = publish
        self.log = log
        self.deadzone = deadzone
        self.autorepeat_rate = autorepeat_rate
        self.coalesce_interval = coalesce_interval
        self.default_trig_val = default_trig_val
        self.retry_interval = retry_interval
        self.opener = opener
        self.clock = clock
        self.poll_interval = poll_interval
        self.connected = False

    def run(self, keep_going: Callable[[], bool]) -> None:
        """Read, publish, reopen after loss, until ``keep_going()`` is false."""
        reported = False
        while keep_going():
            try:
                fd = self.opener(self.path)
            except OSError as error:
                if not reported:
                    self.log('error', f'{open_problem(self.path, error)}; retrying every '
                                      f'{self.retry_interval:g} s')
                    reported = True
                self._wait(self.retry_interval, keep_going)
                continue
            reported = False
            try:
                self._read(fd, keep_going)
            finally:
                os.close(fd)
                self.connected = False
            self._wait(self.retry_interval, keep_going)

    def _wait(self, seconds: float, keep_going: Callable[[], bool]) -> None:
        end = self.clock() + seconds
        while keep_going() and self.clock() < end:
            time.sleep(min(self.poll_interval, max(0.0, end - self.clock())))

    def _read(self, fd: int, keep_going: Callable[[], bool]) -> None:
        name, n_axes, n_buttons = device_info(fd)
        self.connected = True
        self.log('info', f'opened joystick {self.path} ({name}, {n_axes or "?"} axes, '
                         f'{n_buttons or "?"} buttons); deadzone {self.deadzone:g}, '
                         f'autorepeat {self.autorepeat_rate:g} Hz')
        state = JoystickState(self.deadzone, self.default_trig_val, n_axes, n_buttons)
        schedule = PublishSchedule(self.coalesce_interval, self.autorepeat_rate)
        decoder = EventDecoder()
        while keep_going():
            wait = min(self.poll_interval, max(0.0, schedule.next_due() - self.clock()))
            try:
                readable, _, _ = select.select([fd], [], [], wait)
                data = os.read(fd, EVENT.size * 64) if readable else None
            except BlockingIOError:
                data = None
            except OSError as error:          # ENODEV when the pad is unplugged
                self.log('error', f'joystick {self.path} lost ({error.strerror}); retrying every '
                                  f'{self.retry_interval:g} s')
                return
            if data == b'':
                self.log('error', f'joystick {self.path} lost (end of stream); retrying every '
                                  f'{self.retry_interval:g} s')
                return
            if data:
                now = self.clock()
                for event in decoder.feed(data):
                    urgency = state.apply(event)
                    if not urgency:
                        self.log('warn', f'unknown joystick event type 0x{event.type:02x} '
                                         f'(number {event.number}, value {event.value}): ignored')
                    schedule.on_event(urgency, now)
            now = self.clock()
            if schedule.due(now):
                self.publish(list(state.axes), list(state.buttons))
                schedule.published(now)
