"""The recorder node's logic: start, stop, save, refusals, counts, prompt and pad button."""
import os
import threading

import numpy as np
import pytest

from lfd_actions.dataset import JOINT_NAMES, read_dataset
from lfd_actions.record.recording import DemonstrationRecorder
from lfd_actions.record.recording_session import (ButtonToggle, RecordingSession, Statistics,
                                                  bag_file_name, default_bag_directory, joint_names_problem,
                                                  keyboard_command, keyboard_prompt)

POSE = ((0.2, -0.2, 0.4), (0.0, 0.0, 0.0, 1.0))
KINOVA_NAMES = [f'm1n6s200_joint_{i}' for i in range(1, 7)] + [
    'm1n6s200_joint_finger_1', 'm1n6s200_joint_finger_2', 'm1n6s200_joint_finger_tip_1',
    'm1n6s200_joint_finger_tip_2']


def feed(session, count, start=0.0, payload=None):
    for k in range(count):
        positions = np.full(8, 0.01 * (start + k))
        session.on_joint_state()
        session.on_tool_pose()
        session.add(10.0 + (start + k) * 0.025, JOINT_NAMES, positions, np.zeros(8), np.zeros(8),
                    (0.2, -0.2, 0.4 + 0.001 * k), POSE[1], payload=(payload, k))


@pytest.fixture
def session(tmp_path):
    return RecordingSession(DemonstrationRecorder(), str(tmp_path / 'lab.csv'), min_samples=5)


def test_start_stop_save_appends_one_labelled_line(session, tmp_path):
    assert session.start().success and session.recording
    feed(session, 12)
    stopped = session.stop()
    assert stopped.success and stopped.samples == 12 and not session.recording and session.pending
    assert stopped.finished is not None and stopped.finished.label == ''  # published unlabelled
    assert stopped.duration == pytest.approx(11 * 0.025)
    feed(session, 3, start=20)  # after stop: not recorded
    saved = session.save('lift')
    assert saved.success, saved.message
    assert saved.path == str(tmp_path / 'lab.csv') and saved.samples == 12
    assert saved.finished is None  # it was published when it stopped
    dataset = read_dataset(saved.path, strict=True)
    assert [d.label for d in dataset] == ['lift'] and len(dataset.demonstrations[0]) == 12
    np.testing.assert_allclose(dataset.demonstrations[0].samples, stopped.finished.samples)
    # saved once only
    again = session.save('lift')
    assert not again.success and 'saved already' in again.message
    assert len(read_dataset(saved.path)) == 1


def test_save_while_recording_stops_first_and_hands_back_the_labelled_one(session):
    session.start()
    feed(session, 6)
    saved = session.save('push')
    assert saved.success and not session.recording
    assert saved.finished is not None and saved.finished.label == 'push'


def test_too_few_samples_are_refused_with_the_reason(session):
    session.start()
    feed(session, 4)
    stopped = session.stop()
    assert not stopped.success and 'fewer than the 5' in stopped.message and stopped.finished is None
    saved = session.save('lift')
    assert not saved.success and '4 samples, fewer than the 5' in saved.message
    assert not os.path.exists(session.dataset_path)
    session.start()
    feed(session, 2)
    saved = session.save('lift')  # stops, then refuses
    assert not saved.success and 'fewer than the 5' in saved.message and not session.recording


@pytest.mark.parametrize('label, reason', [
    ('', 'needs a label'), ('a,b', 'single token'), ('two words', 'whitespace'),
    ('line\nbreak', 'single token'),
])
def test_a_bad_label_is_refused_and_the_demonstration_waits(session, label, reason):
    session.start()
    feed(session, 8)
    session.stop()
    refused = session.save(label)
    assert not refused.success and reason in refused.message and 'waits' in refused.message
    assert session.pending and not os.path.exists(session.dataset_path)
    assert session.save('grasp').success
    assert [d.label for d in read_dataset(session.dataset_path)] == ['grasp']


def test_a_failing_write_keeps_the_demonstration(session, tmp_path):
    session.start()
    feed(session, 8)
    session.stop()
    def broken(demo, payloads):
        raise OSError('disk full')
    refused = session.save('lift', extra=broken)
    assert not refused.success and 'disk full' in refused.message and session.pending
    assert not os.path.exists(session.dataset_path)
    (tmp_path / 'a_file').write_text('')  # not a directory: the dataset cannot go inside
    blocked = RecordingSession(DemonstrationRecorder(), str(tmp_path / 'a_file' / 'x.csv'), 5)
    blocked.start()
    feed(blocked, 8)
    refused = blocked.save('lift')
    assert not refused.success and 'not saved' in refused.message and blocked.pending


def test_a_failing_append_deletes_the_bag_already_written(session, tmp_path, monkeypatch):
    from lfd_actions.record import recording_session
    session.start()
    feed(session, 8)
    session.stop()
    bag = tmp_path / 'lift.bag'

    def extra(demo, payloads):
        bag.write_text('a bag')
        return str(bag)

    def full(path, demo):
        raise OSError(28, 'No space left on device')
    monkeypatch.setattr(recording_session, 'append_demonstration', full)
    refused = session.save('lift', extra=extra)
    assert not refused.success and session.pending and not bag.exists()
    assert refused.message == (f'not saved: could not write {session.dataset_path}: No space left '
                               'on device; nothing was added, and the demonstration waits for '
                               'another save')
    monkeypatch.undo()
    assert session.save('lift', extra=extra).success and bag.exists()


def test_extra_gets_the_labelled_demonstration_and_every_kept_payload(session):
    session.start()
    feed(session, 7, payload='m')
    # a repeated stamp is dropped with its payload
    session.add(10.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE, payload='late')
    seen = {}
    def extra(demo, payloads):
        seen['label'], seen['payloads'] = demo.label, payloads
        return '/some/where.bag'
    saved = session.save('sweep', extra=extra)
    assert saved.success and saved.extra_path == '/some/where.bag' and 'where.bag' in saved.message
    assert seen == {'label': 'sweep', 'payloads': [('m', k) for k in range(7)]}


def test_start_refuses_twice_and_says_what_it_discards(session):
    assert session.start().success
    again = session.start()
    assert not again.success and 'already recording' in again.message
    feed(session, 6)
    session.stop()
    restarted = session.start()
    assert restarted.success and 'unsaved demonstration of 6 samples was discarded' in restarted.message
    assert len(session.recorder) == 0 and session.stats.samples == 0


def test_stop_and_discard_when_there_is_nothing(session):
    assert not session.stop().success
    assert not session.discard().success
    nothing = session.save('lift')
    assert not nothing.success and 'nothing recorded yet' in nothing.message
    session.start()
    feed(session, 6)
    session.stop()
    assert 'waits for a label' in session.stop().message
    assert session.discard().success and not session.pending
    assert 'discarded' in session.save('lift').message


def test_toggle_starts_and_stops(session):
    assert session.toggle().success and session.recording
    feed(session, 6)
    assert session.toggle().success and session.pending


def test_dropped_and_unpaired_messages_are_counted_and_reported(session):
    session.start()
    feed(session, 6)
    for _ in range(3):
        session.on_joint_state()  # joint states whose tool pose never came
    session.on_tool_pose()
    session.add(10.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)  # not newer
    with pytest.raises(ValueError):
        session.add(11.0, JOINT_NAMES[:7], np.zeros(7), np.zeros(7), np.zeros(7), *POSE)
    stats = session.stats
    assert (stats.joint_states, stats.tool_poses, stats.pairs, stats.samples, stats.stale) == \
        (9, 7, 8, 6, 1)
    assert stats.unpaired_joint_states == 1 and stats.unpaired_tool_poses == 0
    message = session.stop().message
    assert 'unpaired: 1 joint states, 0 tool poses' in message
    assert '1 pairs not newer' in message and '1 refused (joint states lack joint_finger_2' in message


def test_a_clean_recording_says_none_dropped():
    stats = Statistics(joint_states=5, tool_poses=5, pairs=5, samples=5)
    assert stats.summary().endswith('none dropped') and stats.dropped == 0


def test_nothing_is_counted_unless_recording(session):
    feed(session, 5)
    assert session.stats == Statistics()


def test_min_samples_must_allow_a_demonstration(tmp_path):
    with pytest.raises(ValueError, match='min_samples'):
        RecordingSession(DemonstrationRecorder(), str(tmp_path / 'x.csv'), min_samples=1)


def test_threads_adding_while_others_stop_and_save(session):
    """Samples from a subscriber thread while another thread saves and starts again."""
    stop = threading.Event()
    def subscriber():
        k = 0
        while not stop.is_set():
            session.on_joint_state()
            session.on_tool_pose()
            try:
                session.add(100.0 + k * 0.001, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
            except ValueError:
                pass
            k += 1
    thread = threading.Thread(target=subscriber)
    thread.start()
    saved = 0
    try:
        for _ in range(20):
            session.start()
            while len(session.recorder) < 6:
                pass
            answer = session.save('lift')
            assert answer.success, answer.message
            saved += 1
    finally:
        stop.set()
        thread.join()
    dataset = read_dataset(session.dataset_path, strict=True)
    assert len(dataset) == saved == 20
    for demo in dataset:
        assert np.all(np.diff(demo.times) > 0)


@pytest.mark.parametrize('names, convention, problem', [
    (list(JOINT_NAMES), 'jaco', ''),
    (KINOVA_NAMES, 'kinova', ''),
    (list(JOINT_NAMES[:7]), 'jaco', 'lack joint_finger_2'),
    ([], 'jaco', 'got no names'),
    (KINOVA_NAMES, 'jaco', 'driver: kinova'),
    (list(JOINT_NAMES), 'kinova', 'driver: jaco'),
])
def test_joint_names_are_checked_against_the_driver(names, convention, problem):
    found = joint_names_problem(names, convention)
    assert (problem in found) if problem else found == ''


@pytest.mark.parametrize('line, recording, pending, expected', [
    ('\n', False, False, ('start', '')),
    ('go\n', False, False, ('', 'press Enter alone to start recording')),
    ('q\n', True, False, ('stop', '')),
    (' Q \n', True, False, ('stop', '')),
    ('\n', True, False, ('', 'still recording: type q and Enter to stop')),
    ('lift\n', False, True, ('save', 'lift')),
    ('  push \n', False, True, ('save', 'push')),
    ('\n', False, True, ('discard', '')),
])
def test_keyboard_lines_mean_what_the_original_tool_meant(line, recording, pending, expected):
    assert keyboard_command(line, recording, pending) == expected


def test_keyboard_prompts_follow_the_state():
    assert 'Enter to start' in keyboard_prompt(False, False)
    assert 'q and Enter to stop' in keyboard_prompt(True, False)
    assert 'label' in keyboard_prompt(False, True)


def test_a_button_press_toggles_once_held_or_bouncing():
    button = ButtonToggle(index=0, debounce=0.3)
    up, down = [0, 0, 0, 0], [1, 0, 0, 0]
    assert button.update(down, 0.0)  # a press
    assert not button.update(down, 0.05)  # held
    assert not button.update(up, 0.1)
    assert not button.update(down, 0.15)  # a bounce within 0.3 s
    assert not button.update(up, 0.2)
    assert button.update(down, 0.7)  # the next real press
    assert not button.update([1, 1, 0, 0], 1.5) and not button.update(down, 1.6)  # still held


def test_other_buttons_and_a_disabled_button_do_nothing():
    assert not ButtonToggle(index=-1).update([1, 1, 1], 0.0)
    button = ButtonToggle(index=3)
    assert not button.update([1, 1, 1, 0], 0.0)
    assert button.update([0, 0, 0, 1], 1.0)


def test_a_button_the_pad_lacks_is_named():
    button = ButtonToggle(index=12)
    assert not button.update([1] * 11, 0.0)
    assert 'joystick has only 11 buttons, but button 12' in button.problem
    with pytest.raises(ValueError, match='debounce'):
        ButtonToggle(0, debounce=-1.0)


def test_bag_names_are_new_and_readable(tmp_path):
    first = bag_file_name(str(tmp_path), 'grasp|lift', when=0.0)
    assert os.path.basename(first).startswith('grasp+lift_') and first.endswith('.bag')
    open(first, 'w').close()
    second = bag_file_name(str(tmp_path), 'grasp|lift', when=0.0)
    assert second != first and second.endswith('_2.bag')
    assert default_bag_directory('/data/lab.csv') == '/data/lab_bags'


def test_messages_after_the_last_pair_at_the_stop_are_not_called_dropped(session):
    session.start()
    for k in range(6):
        stamp = 10.0 + 0.025 * k
        session.on_joint_state(stamp)
        session.on_tool_pose(stamp)
        session.add(stamp, JOINT_NAMES, np.full(8, 0.01 * k), np.zeros(8), np.zeros(8), *POSE)
    session.on_joint_state(9.0)  # older than the last pair, never paired: lost
    session.on_joint_state(10.2)  # its tool pose was still on the way at the stop
    message = session.stop().message
    assert session.stats.trailing_joint_states == 1 and session.stats.trailing_tool_poses == 0
    assert session.stats.unpaired_joint_states == 1
    assert 'unpaired: 1 joint states, 0 tool poses' in message
    assert '1 joint states and 0 tool poses came after the last pair' in message
    session.start()  # a new recording starts its count afresh
    feed(session, 6)
    assert 'none dropped' in session.stop().message and session.stats.trailing_joint_states == 0


def test_the_watched_objects_are_saved_with_the_demonstration_and_the_unseen_named(tmp_path):
    from lfd_actions.tracked_objects import ObjectTracker
    session = RecordingSession(DemonstrationRecorder(), str(tmp_path / 'lab.csv'), min_samples=5,
                               tracker=ObjectTracker(['block_1', 'bowl']))
    assert not session.on_object(9.0, 'block_1', (0.4, 0.0, 0.025), POSE[1])  # not recording yet
    session.start()
    assert session.on_object(10.0, 'block_1', (0.4, 0.0, 0.025), POSE[1])
    feed(session, 8)
    assert session.on_object(10.1, 'block_1', (0.4, 0.0, 0.1), POSE[1])
    stopped = session.stop()
    assert 'objects: block_1 (never seen: bowl)' in stopped.message
    assert not session.on_object(10.3, 'block_1', (0.5, 0.0, 0.1), POSE[1])  # stopped
    assert session.save('place_in_bowl').success
    saved = read_dataset(str(tmp_path / 'lab.csv')).demonstrations[0]
    assert list(saved.objects) == ['block_1'] and list(saved.objects['block_1'].times) == [10.0, 10.1]
    # the next recording starts with none
    session.start()
    feed(session, 6, start=100)
    assert 'objects: none seen (never seen: block_1, bowl)' in session.stop().message
