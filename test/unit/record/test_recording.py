"""Paired driver samples become a Demonstration in the dataset's order and convention."""
import json
import math

import numpy as np
import pytest

from lfd_actions.arm import kinematics as kin
from lfd_actions.dataset import JOINT_NAMES, count_lines
from lfd_actions.drivers import JACO, KINOVA
from lfd_actions.record.recording import (DemonstrationRecorder, SampleConverter, append_boundaries,
                                          boundaries_path, joint_order)

KINOVA_NAMES = [f'm1n6s200_joint_{i}' for i in range(1, 7)] + [
    'm1n6s200_joint_finger_1', 'm1n6s200_joint_finger_2', 'm1n6s200_joint_finger_tip_1',
    'm1n6s200_joint_finger_tip_2']
POSE = ((0.2, -0.2, 0.4), (0.0, 0.0, 0.0, 1.0))


def test_joint_order_by_suffix():
    assert joint_order(list(JOINT_NAMES)) == list(range(8))
    assert joint_order(list(reversed(JOINT_NAMES))) == list(range(7, -1, -1))
    assert joint_order(KINOVA_NAMES) == list(range(8))  # the finger tips are left out
    with pytest.raises(ValueError, match='joint_finger_2'):
        joint_order(list(JOINT_NAMES[:7]))


def test_samples_land_in_dataset_order():
    recorder = DemonstrationRecorder()
    recorder.start()
    names = list(reversed(JOINT_NAMES))
    for k in range(3):
        positions = np.arange(8.0)[::-1] + k  # position i belongs to JOINT_NAMES[i] = i + k
        assert recorder.add(10.0 + k * 0.025, names, positions, positions / 10, [], *POSE)
    demo = recorder.finish('lift')
    np.testing.assert_allclose(demo.joint_positions[1], np.arange(8.0) + 1)
    np.testing.assert_allclose(demo.joint_velocities[1], (np.arange(8.0) + 1) / 10)
    np.testing.assert_allclose(demo.samples[:, 3:25:3], 0.0)  # no efforts given: zeros
    np.testing.assert_allclose(demo.tool_positions[0], POSE[0])
    np.testing.assert_allclose(demo.times, [10.0, 10.025, 10.05])
    assert demo.label == 'lift' and not recorder.recording


def test_nothing_is_kept_unless_recording_or_out_of_order():
    recorder = DemonstrationRecorder()
    assert not recorder.add(1.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    recorder.start()
    assert recorder.add(1.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    assert not recorder.add(1.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    assert not recorder.add(0.5, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    assert len(recorder) == 1


@pytest.mark.parametrize('positions, velocities, match', [
    (np.zeros(7), np.zeros(8), '7 joint positions'),
    (np.full(8, math.nan), np.zeros(8), 'NaN'),
    (np.zeros(8), np.zeros(3), '3 joint velocities'),
])
def test_bad_samples_are_refused_and_the_rest_kept(positions, velocities, match):
    recorder = DemonstrationRecorder()
    recorder.start()
    recorder.add(1.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    with pytest.raises(ValueError, match=match):
        recorder.add(2.0, JOINT_NAMES, positions, velocities, np.zeros(8), *POSE)
    assert len(recorder) == 1


def test_a_demonstration_needs_two_samples_and_a_good_label():
    recorder = DemonstrationRecorder()
    recorder.start()
    recorder.add(1.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    with pytest.raises(ValueError, match='1 sample'):
        recorder.finish('lift')
    recorder.start()
    for t in (1.0, 2.0):
        recorder.add(t, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    with pytest.raises(ValueError, match='single token'):
        recorder.finish('a,b')


def test_the_guard_against_endless_recordings():
    recorder = DemonstrationRecorder(max_samples=2)
    recorder.start()
    for t in (1.0, 2.0):
        recorder.add(t, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    with pytest.raises(ValueError, match='2 samples already'):
        recorder.add(3.0, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    assert len(recorder.finish('lift')) == 2


def test_kinova_samples_are_stored_in_the_2016_convention():
    recorder = DemonstrationRecorder(convention='kinova')
    recorder.start()
    closed = KINOVA.closed_angle
    positions = list(kin.HOME_RAW) + [closed, 0.0, 0.0, 0.0]
    for t in (1.0, 1.01):
        recorder.add(t, KINOVA_NAMES, positions, np.zeros(10), np.zeros(10), *POSE)
    demo = recorder.finish('grasp')
    np.testing.assert_allclose(demo.joint_positions[0, :6], kin.HOME_JOINTS, atol=1e-12)
    assert demo.joint_positions[0, 6] == pytest.approx(JACO.closed_angle)
    assert KINOVA.fingers_to_2016(1.0) == pytest.approx(1.008 / math.radians(80))
    with pytest.raises(ValueError, match='convention'):
        DemonstrationRecorder(convention='gen3')


def test_boundaries_of_marked_segments():
    recorder = DemonstrationRecorder()
    recorder.start()
    recorder.mark('grasp', 0.99)
    for k in range(10):
        recorder.add(1.0 + k * 0.1, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
    recorder.mark('lift', 1.45)
    demo = recorder.finish('grasp|lift')
    segments = recorder.boundaries(demo)
    assert [(s['label'], s['start'], s['stop']) for s in segments] == [('grasp', 0, 5), ('lift', 5, 10)]
    assert segments[1]['start_time'] == pytest.approx(1.5) and segments[1]['stop_time'] == pytest.approx(1.9)


def test_the_first_segment_starts_at_the_first_sample():
    recorder = DemonstrationRecorder()
    recorder.start()
    for k in range(10):
        recorder.add(1.0 + k * 0.1, JOINT_NAMES, np.zeros(8), np.zeros(8), np.zeros(8), *POSE)
        if k == 2:  # the first mark comes after samples stamped before it (in flight at the start)
            recorder.mark('grasp', 1.25)
    recorder.mark('lift', 1.65)
    segments = recorder.boundaries(recorder.finish('grasp|lift'))
    assert [(s['label'], s['start'], s['stop']) for s in segments] == [('grasp', 0, 7), ('lift', 7, 10)]
    assert segments[0]['start_time'] == pytest.approx(1.0)


def test_boundaries_sidecar_is_json_lines(tmp_path):
    dataset = str(tmp_path / 'chains.csv')
    sidecar = boundaries_path(dataset)
    assert sidecar.endswith('chains.csv.boundaries.jsonl')
    assert count_lines(dataset) == 0
    (tmp_path / 'chains.csv').write_text('a\nb\n')
    assert count_lines(dataset) == 2
    append_boundaries(sidecar, {'line': 1, 'segments': []})
    append_boundaries(sidecar, {'line': 2, 'segments': [{'label': 'lift', 'start': 0, 'stop': 3}]})
    records = [json.loads(line) for line in open(sidecar, encoding='utf-8')]
    assert [r['line'] for r in records] == [1, 2]


def test_the_converter_gives_the_recorders_rows():
    """The live node converts driver messages as the recorder does (one SampleConverter)."""
    recorder = DemonstrationRecorder('kinova')
    recorder.start()
    converter = SampleConverter('kinova')
    rows = []
    for k in range(3):
        positions = np.linspace(0.1, 1.2, 10) + k
        recorder.add(5.0 + k / 100, KINOVA_NAMES, positions, positions / 10, [], *POSE)
        rows.append(converter.row(5.0 + k / 100, KINOVA_NAMES, positions, positions / 10, [], *POSE))
    np.testing.assert_array_equal(recorder.finish('lift').samples, np.array(rows))
    with pytest.raises(ValueError, match='NaN'):
        converter.row(6.0, KINOVA_NAMES, np.full(10, math.nan), [], [], *POSE)
    with pytest.raises(ValueError, match='lack'):
        converter.row(6.0, ['a', 'b'], [0.0, 0.0], [], [], *POSE)
