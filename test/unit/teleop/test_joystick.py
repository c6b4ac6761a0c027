"""The Linux joystick reader, fed synthesised kernel event streams (no real pad)."""
import errno
import os
import threading
import time

import pytest

from lfd_actions.teleop.joystick import (JS_EVENT_AXIS, JS_EVENT_BUTTON, JS_EVENT_INIT, EventDecoder,
                                         JoystickReader, JoystickState, JsEvent, PublishSchedule,
                                         encode_event, open_device, open_problem, scale_axis)

AXIS, BUTTON, INIT = JS_EVENT_AXIS, JS_EVENT_BUTTON, JS_EVENT_INIT
FULL = 32767


def xbox_open_burst(time_ms=1000):
    """What xpad sends when an Xbox 360 pad is opened at rest: 11 buttons, 8 axes.

    Raw kernel values: triggers rest at -32767 (released); sticks and D-pad at 0.
    """
    events = [encode_event(time_ms, 0, BUTTON | INIT, n) for n in range(11)]
    for axis in range(8):
        events.append(encode_event(time_ms, -FULL if axis in (2, 5) else 0, AXIS | INIT, axis))
    return b''.join(events)


def test_events_are_8_bytes_and_survive_being_split_anywhere():
    stream = xbox_open_burst() + encode_event(1010, -FULL, AXIS, 1) + encode_event(1020, 1, BUTTON, 8)
    assert len(stream) == 8 * 21
    whole = EventDecoder().feed(stream)
    decoder = EventDecoder()
    pieces = []
    for start in range(0, len(stream), 3):                  # 3-byte pieces: events split
        pieces += decoder.feed(stream[start:start + 3])
    assert pieces == whole
    assert whole[-2] == JsEvent(1010, -FULL, AXIS, 1)
    assert whole[-1].kind == BUTTON and not whole[-1].initial and whole[0].initial


@pytest.mark.parametrize('raw, deadzone, expected', [
    (-FULL, 0.0, 1.0),            # kernel: left / up is negative; Joy: +1
    (FULL, 0.0, -1.0),
    (-32768, 0.0, 1.0),           # clamped
    (0, 0.05, 0.0),
    (1000, 0.05, 0.0),            # inside the deadzone (1638)
    (-FULL, 0.05, 1.0),
    (-(int(FULL * 0.05) + 1), 0.05, pytest.approx(0.0, abs=1e-4)),   # starts at 0 at the edge
    (-16384, 0.0, pytest.approx(0.5, abs=1e-4)),
])
def test_axis_values_follow_the_joy_convention(raw, deadzone, expected):
    assert scale_axis(raw, deadzone) == expected


def test_initial_axis_values_are_ignored_like_joy_unless_asked():
    events = EventDecoder().feed(xbox_open_burst())
    state = JoystickState(deadzone=0.05)
    for event in events:
        state.apply(event)
    assert state.axes == [0.0] * 8 and state.buttons == [0] * 11
    asked = JoystickState(deadzone=0.05, default_trig_val=True)
    for event in events:
        asked.apply(event)
    assert asked.axes == [0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]   # triggers at rest: +1


def test_pressing_gives_the_lab_layouts_readings():
    state = JoystickState(deadzone=0.0)
    for event in EventDecoder().feed(xbox_open_burst()):
        state.apply(event)
    urgency = [state.apply(e) for e in EventDecoder().feed(
        encode_event(1, -FULL, AXIS, 1)           # left stick pushed up
        + encode_event(2, FULL, AXIS, 2)          # LT fully pressed
        + encode_event(3, -FULL, AXIS, 6)         # D-pad left (wired: an axis)
        + encode_event(4, 1, BUTTON, 5))]         # RB
    assert urgency == ['soon', 'soon', 'soon', 'now']
    assert state.axes[1] == 1.0 and state.axes[2] == -1.0 and state.axes[6] == 1.0
    assert state.buttons[5] == 1


def test_arrays_grow_to_the_highest_number_seen_and_unknown_types_are_flagged():
    state = JoystickState()
    assert state.apply(JsEvent(0, 1, BUTTON, 14)) == 'now'
    assert state.buttons == [0] * 14 + [1]
    assert state.apply(JsEvent(0, 5, 0x04, 0)) == ''


def test_publish_schedule():
    schedule = PublishSchedule(coalesce_interval=0.01, autorepeat_rate=20.0)
    assert not schedule.due(100.0)                           # nothing yet: no repeats
    schedule.on_event('soon', 1.0)
    schedule.on_event('soon', 1.005)                         # coalesced with the first
    assert not schedule.due(1.009) and schedule.due(1.01)
    schedule.published(1.01)
    assert not schedule.due(1.05) and schedule.due(1.06)     # autorepeat at 20 Hz
    schedule.on_event('now', 1.02)                           # a button: at once
    assert schedule.due(1.02)
    never = PublishSchedule(autorepeat_rate=0.0)
    never.published(0.0)
    assert not never.due(1e9)
    with pytest.raises(ValueError, match='autorepeat_rate must be >= 0'):
        PublishSchedule(autorepeat_rate=-1.0)


class PipeDevice:
    """A joystick device made of a pipe: the test writes kernel events into it."""

    def __init__(self, missing_opens=0):
        self.missing_opens = missing_opens
        self.missing = False
        self.opens = 0
        self.writers = []

    def open(self, path):
        self.opens += 1
        if self.opens <= self.missing_opens or self.missing:
            raise FileNotFoundError(errno.ENOENT, 'No such file or directory', path)
        read_end, write_end = os.pipe()
        os.set_blocking(read_end, False)
        self.writers.append(write_end)
        return read_end

    def write(self, data):
        os.write(self.writers[-1], data)

    def unplug(self):
        os.close(self.writers.pop())


class Run:
    """A JoystickReader in a thread, recording what it publishes and logs."""

    def __init__(self, device, **options):
        self.published = []
        self.logs = []
        self.running = True
        options.setdefault('autorepeat_rate', 0.0)
        self.reader = JoystickReader('/dev/input/js9', lambda a, b: self.published.append((a, b)),
                                     lambda level, text: self.logs.append((level, text)),
                                     retry_interval=0.01, poll_interval=0.005,
                                     opener=device.open, **options)
        self.thread = threading.Thread(target=self.reader.run, args=(lambda: self.running,))
        self.thread.start()

    def wait_for(self, condition, timeout=30.0):  # a hang catcher: the pure core runs niced in make test
        end = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < end, f'timed out; published {self.published}, logs {self.logs}'
            time.sleep(0.002)

    def stop(self):
        self.running = False
        self.thread.join(30.0)
        assert not self.thread.is_alive()


def test_a_missing_device_is_said_once_and_retried_until_it_appears():
    device = PipeDevice(missing_opens=5)
    run = Run(device)
    try:
        run.wait_for(lambda: device.opens > 5 and run.reader.connected)
        device.write(xbox_open_burst() + encode_event(1, -FULL, AXIS, 1) + encode_event(2, 1, BUTTON, 0))
        run.wait_for(lambda: run.published and run.published[-1][1][0] == 1)
    finally:
        run.stop()
    errors = [text for level, text in run.logs if level == 'error']
    assert errors == ['cannot open joystick /dev/input/js9: no such device: is the pad plugged in '
                      '(ls /dev/input/js*)?; retrying every 0.01 s']
    axes, buttons = run.published[-1]
    assert len(axes) == 8 and axes[1] == 1.0 and axes[2] == 0.0 and len(buttons) == 11
    assert any('opened joystick /dev/input/js9' in text for _, text in run.logs)


def test_an_unplugged_device_is_said_once_and_reopened():
    device = PipeDevice()
    run = Run(device)
    try:
        run.wait_for(lambda: run.reader.connected)
        device.write(encode_event(1, 1, BUTTON, 3))
        run.wait_for(lambda: len(run.published) == 1)
        device.missing = True
        device.unplug()
        run.wait_for(lambda: device.opens >= 5)                # retrying, in vain
        device.missing = False
        run.wait_for(lambda: run.reader.connected)
        device.write(encode_event(2, 1, BUTTON, 4))
        run.wait_for(lambda: len(run.published) == 2)
    finally:
        run.stop()
    errors = [text for level, text in run.logs if level == 'error']
    assert errors == ['joystick /dev/input/js9 lost (end of stream); retrying every 0.01 s',
                      'cannot open joystick /dev/input/js9: no such device: is the pad plugged '
                      'in (ls /dev/input/js*)?; retrying every 0.01 s']
    # a reopened device starts from scratch, as joy does
    assert run.published[1][1] == [0, 0, 0, 0, 1]


def test_buttons_publish_at_once_and_axis_bursts_coalesce():
    device = PipeDevice()
    run = Run(device, coalesce_interval=0.05)
    try:
        run.wait_for(lambda: run.reader.connected)
        device.write(encode_event(1, -FULL, AXIS, 0) + encode_event(1, -FULL, AXIS, 1))
        run.wait_for(lambda: run.published)
        time.sleep(0.1)
    finally:
        run.stop()
    assert run.published == [([1.0, 1.0], [])]               # both axes, one message


def test_autorepeat_republishes_the_last_reading_while_nothing_changes():
    device = PipeDevice()
    run = Run(device, autorepeat_rate=200.0)
    try:
        run.wait_for(lambda: run.reader.connected)
        device.write(encode_event(1, 1, BUTTON, 2))
        run.wait_for(lambda: len(run.published) >= 4)
    finally:
        run.stop()
    assert all(message == ([], [0, 0, 1]) for message in run.published)


def test_a_regular_file_of_events_reads_through_the_default_opener(tmp_path):
    # open_device is what the node uses; a file of events stands in for /dev/input/js0
    # (it ends, so it looks unplugged right after).
    path = tmp_path / 'js0'
    path.write_bytes(xbox_open_burst() + encode_event(5, FULL, AXIS, 5) + encode_event(6, 1, BUTTON, 8))
    published, logs, running = [], [], [True]

    def publish(axes, buttons):
        published.append((axes, buttons))
        running[0] = False

    reader = JoystickReader(str(path), publish, lambda level, text: logs.append((level, text)),
                            autorepeat_rate=0.0, retry_interval=0.01, poll_interval=0.005)
    reader.run(lambda: running[0])
    axes, buttons = published[0]
    assert axes[5] == -1.0 and buttons[8] == 1 and len(axes) == 8
    assert 'unknown' in logs[0][1]                          # a file has no joystick name
    fd = open_device(str(path))
    os.close(fd)


def test_open_problems_say_what_to_do():
    assert 'input" group' in open_problem('/dev/input/js0', PermissionError(errno.EACCES, 'x'))
    assert 'no such device' in open_problem('/dev/input/js0', FileNotFoundError(errno.ENOENT, 'x'))
    with pytest.raises(ValueError, match='deadzone'):
        JoystickReader('/dev/input/js0', print, print, deadzone=2.0)
