"""The objects a demonstration watched: the tracker, and the sidecar beside the dataset file."""
import json
import os

import numpy as np
import pytest

from helpers import random_demonstration
from lfd_actions.dataset import append_demonstration, format_demonstration, parse_line, read_dataset, write_dataset
from lfd_actions.tracked_objects import ObjectTrack, ObjectTracker, sidecar_path

UP = (0.0, 0.0, 0.0, 1.0)


@pytest.fixture
def rng():
    return np.random.default_rng(3)


def tracks(x=0.4):
    tracker = ObjectTracker()
    tracker.start()
    tracker.update(0.0, 'block_1', (x, -0.1, 0.025), UP)
    tracker.update(0.0, 'bowl', (0.4, 0.2, 0.0), UP)
    tracker.update(2.0, 'block_1', (x, -0.1, 0.2), UP)
    return tracker.tracks()


def with_objects(rng, label='place_in_bowl', x=0.4):
    demo = random_demonstration(rng, label=label)
    demo.objects = tracks(x)
    return demo


def test_the_tracker_keeps_the_first_pose_and_each_change():
    tracker = ObjectTracker(['block_1', 'bowl'])
    tracker.start()
    assert tracker.update(0.0, 'block_1', (0.4, 0.0, 0.025), UP)
    assert not tracker.update(0.05, 'block_1', (0.4005, 0.0, 0.025), UP)  # 0.5 mm: at rest
    assert tracker.update(0.10, 'block_1', (0.405, 0.0, 0.025), UP)
    turned = (0.0, 0.0, np.sin(0.05), np.cos(0.05))  # 0.1 rad about z
    assert tracker.update(0.15, 'block_1', (0.405, 0.0, 0.025), turned)
    assert not tracker.update(0.2, 'cup', (0.3, 0.0, 0.0), UP)  # not watched
    assert tracker.missing() == ['bowl']
    track = tracker.tracks()['block_1']
    assert list(track.times) == [0.0, 0.10, 0.15]
    assert track.at(-1.0)[0][0] == 0.4 and track.at(0.12)[0][0] == 0.405
    np.testing.assert_allclose(track.at(5.0)[1], turned)


def test_the_tracker_refuses_what_is_not_a_pose_and_keeps_nothing_when_not_recording():
    tracker = ObjectTracker()
    assert not tracker.update(0.0, 'block_1', (0.4, 0.0, 0.0), UP)
    tracker.start()
    with pytest.raises(ValueError, match='not a pose'):
        tracker.update(0.0, 'block_1', (0.4, float('nan'), 0.0), UP)
    with pytest.raises(ValueError, match='not a pose'):
        tracker.update(0.0, 'block_1', (0.4, 0.0, 0.0), (0.0, 0.0, 0.0, 2.0))
    assert tracker.tracks() == {}


@pytest.mark.parametrize('times, poses, why', [
    ([], np.zeros((0, 7)), 'at least one'),
    ([0.0, 1.0], [[0, 0, 0, 0, 0, 0, 1]], 'one pose per time'),
    ([1.0, 0.0], [[0, 0, 0, 0, 0, 0, 1]] * 2, 'go back'),
    ([0.0], [[0, 0, 0, 0, 0, 0, 3]], 'unit quaternion'),
])
def test_a_track_that_is_not_one_is_refused(times, poses, why):
    with pytest.raises(ValueError, match=why):
        ObjectTrack('block_1', times, poses)


def test_objects_go_beside_the_dataset_and_come_back_with_their_demonstrations(tmp_path, rng):
    path = str(tmp_path / 'demos.csv')
    plain, placed = random_demonstration(rng, label='lift'), with_objects(rng)
    append_demonstration(path, plain)
    append_demonstration(path, placed)
    read = read_dataset(path)
    assert not read.problems and not read.warnings
    assert read.demonstrations[0].objects == {}
    objects = read.demonstrations[1].objects
    assert sorted(objects) == ['block_1', 'bowl']
    np.testing.assert_allclose(objects['block_1'].poses, placed.objects['block_1'].poses)
    np.testing.assert_allclose(objects['block_1'].at(3.0)[0], (0.4, -0.1, 0.2))
    # the dataset file itself is the 2016 format, line for line: readers that know nothing
    # of objects (parse_line is all the old code paths use) read it unchanged
    with open(path, encoding='utf-8') as handle:
        lines = handle.read().splitlines()
    assert lines == [format_demonstration(plain), format_demonstration(placed)]
    assert parse_line(lines[1]).label == 'place_in_bowl'
    assert json.loads(open(sidecar_path(path)).read())['line'] == 2


def test_an_old_file_without_a_sidecar_reads_as_before(tmp_path, rng):
    path = str(tmp_path / 'old.csv')
    write_dataset(path, [random_demonstration(rng), random_demonstration(rng)])
    assert not os.path.exists(sidecar_path(path))
    read = read_dataset(path)
    assert len(read) == 2 and not read.warnings and all(d.objects == {} for d in read)


def test_relabelling_keeps_the_objects_and_an_edited_line_loses_them_with_a_warning(tmp_path, rng):
    path = str(tmp_path / 'demos.csv')
    append_demonstration(path, with_objects(rng))
    append_demonstration(path, with_objects(rng, x=0.3))
    read = read_dataset(path).demonstrations
    read[0].label = 'renamed'
    write_dataset(path, read)
    again = read_dataset(path)
    assert [d.label for d in again] == ['renamed', 'place_in_bowl']
    assert again.demonstrations[1].objects['block_1'].start[0][0] == pytest.approx(0.3)
    assert again.demonstrations[0].objects
    lines = open(path).read().splitlines()
    lines[0] = lines[0].replace(lines[0].split(',')[1], '9.5', 1)  # a number edited by hand
    with open(path, 'w') as handle:
        handle.write('\n'.join(lines) + '\n')
    edited = read_dataset(path)
    assert edited.demonstrations[0].objects == {} and edited.demonstrations[1].objects
    assert any('of another demonstration' in str(w) for w in edited.warnings)


def test_a_record_a_killed_writer_left_matches_nothing_and_the_next_append_is_right(tmp_path, rng):
    path = str(tmp_path / 'demos.csv')
    append_demonstration(path, random_demonstration(rng))
    orphan = with_objects(rng, x=0.1)
    with open(sidecar_path(path), 'w') as handle:  # its record written, the dataset not yet
        from lfd_actions.tracked_objects import record, record_line
        handle.write(record_line(record(2, format_demonstration(orphan).rsplit(',', 1)[0], 'x',
                                        orphan.objects)))
    assert all(d.objects == {} for d in read_dataset(path))
    append_demonstration(path, with_objects(rng, x=0.2))
    read = read_dataset(path)
    assert read.demonstrations[1].objects['block_1'].start[0][0] == pytest.approx(0.2)
    assert not read.warnings


def test_a_bad_sidecar_line_is_a_warning_naming_it_and_the_rest_read(tmp_path, rng):
    path = str(tmp_path / 'demos.csv')
    append_demonstration(path, with_objects(rng))
    with open(sidecar_path(path), 'a') as handle:
        handle.write('{"line": 2, "objects": nonsense\n')
        handle.write('{"line": 0, "digest": "x", "objects": {}}\n')
        handle.write('{"line": 3, "digest": "x", "objects": {"bowl": [[0, 1, 2]]}}\n')
    read = read_dataset(path)
    assert read.demonstrations[0].objects
    warnings = [str(w) for w in read.warnings]
    assert len(warnings) == 3
    assert warnings[0].startswith(f'{sidecar_path(path)}:2: not JSON')
    assert 'line number' in warnings[1] and '[t, x, y, z, qx, qy, qz, qw]' in warnings[2]


def test_writing_a_dataset_without_objects_empties_its_sidecar(tmp_path, rng):
    path = str(tmp_path / 'demos.csv')
    append_demonstration(path, with_objects(rng))
    write_dataset(path, [])
    assert open(sidecar_path(path)).read() == ''
    append_demonstration(path, with_objects(rng, x=0.35))
    assert read_dataset(path).demonstrations[0].objects['block_1'].start[0][0] == pytest.approx(0.35)


def test_a_sliced_demonstration_keeps_the_tracks(rng):
    demo = with_objects(rng)
    assert demo.sliced(5, 10).objects['block_1'].at(5.0)[0][2] == pytest.approx(0.2)
