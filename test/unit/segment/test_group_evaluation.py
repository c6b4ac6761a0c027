"""Scoring segmentations: label edit distance, boundary matching, sidecar files."""
import itertools

import numpy as np
import pytest

from lfd_actions.dataset import DatasetError
from lfd_actions.segment.group_evaluation import (BoundaryScore, edit_distance, find_sidecar,
                                                  format_boundaries, match_boundaries, parse_boundaries,
                                                  read_boundaries, write_boundaries)


@pytest.mark.parametrize('predicted, truth, distance', [
    ([], [], 0),
    (['lift'], ['lift'], 0),
    (['lift', 'push'], ['lift', 'push', 'grasp'], 1),        # one missed
    (['lift', 'sweep', 'grasp'], ['lift', 'push', 'grasp'], 1),  # one wrong
    (['push', 'lift'], ['lift', 'push'], 2),
    ([], ['a', 'b', 'c'], 3),
    (['a', 'b', 'c', 'd'], ['b', 'c'], 2),
])
def test_edit_distance(predicted, truth, distance):
    assert edit_distance(predicted, truth) == distance
    assert edit_distance(truth, predicted) == distance


def test_boundaries_match_within_the_tolerance_once_each():
    truth = [(10.0, 10.0), (20.0, 21.0)]
    assert match_boundaries([(10.4, 10.4), (21.4, 21.4)], truth, 0.5) == 2
    assert match_boundaries([(10.6, 10.6)], truth, 0.5) == 0
    assert match_boundaries([(9.8, 9.8), (10.2, 10.2)], truth, 0.5) == 1   # one truth, one match
    assert match_boundaries([(19.0, 19.6)], truth, 0.5) == 1                # a rest reaching it
    assert match_boundaries([], truth) == 0


def brute_force(predicted, truth, tolerance):
    for count in range(min(len(predicted), len(truth)), 0, -1):
        for chosen in itertools.permutations(range(len(predicted)), count):
            for subset in itertools.combinations(range(len(truth)), count):
                if all(predicted[p][0] <= truth[t][1] + tolerance and predicted[p][1] >= truth[t][0] - tolerance
                       for p, t in zip(chosen, subset)):
                    return count
    return 0


def test_greedy_matching_is_as_large_as_any():
    rng = np.random.default_rng(0)
    for _ in range(200):
        def intervals(count):
            starts = np.sort(rng.uniform(0, 10, count))
            return [(s, s + w) for s, w in zip(starts, rng.choice([0.0, 0.3], count))]
        predicted, truth = intervals(rng.integers(0, 5)), intervals(rng.integers(0, 5))
        assert match_boundaries(predicted, truth, 0.5) == brute_force(predicted, truth, 0.5)


def test_precision_recall_and_f1():
    score = BoundaryScore()
    score.add([(1.0, 1.0), (5.0, 5.0), (9.0, 9.0)], [(1.2, 1.2), (8.8, 8.8)])
    assert (score.matched, score.predicted, score.true) == (2, 3, 2)
    assert score.precision == pytest.approx(2 / 3) and score.recall == 1.0
    assert score.f1 == pytest.approx(0.8)
    nothing = BoundaryScore()
    nothing.add([], [])
    assert nothing.f1 == 1.0
    missed = BoundaryScore()
    missed.add([], [(1.0, 1.0)])
    assert missed.precision == 0.0 and missed.recall == 0.0 and missed.f1 == 0.0


def test_sidecar_round_trip(tmp_path):
    path = str(tmp_path / 'chains.csv.boundaries')
    lines = [[(1479.25, 1479.25), (1480.5, 1482.0)], [], [(3.0, 3.5)]]
    write_boundaries(path, lines)
    assert read_boundaries(path) == {1: lines[0], 2: [], 3: lines[2]}
    assert format_boundaries([(1.0, 1.0), (2.0, 3.0)]) == '1.0,2.0:3.0'


@pytest.mark.parametrize('text, message', [
    ('1.0,abc', "boundary 'abc'"),
    ('3:2', 'ends before it starts'),
    ('1:2:3', "boundary '1:2:3'"),
    ('nan', "boundary 'nan'"),
])
def test_malformed_sidecar_lines_name_file_and_line(text, message):
    with pytest.raises(DatasetError, match=message) as caught:
        parse_boundaries(text, 'b.txt', 7)
    assert str(caught.value).startswith('b.txt:7: ')


def test_the_simulators_json_lines_sidecar_is_read(tmp_path):
    path = tmp_path / 'chains.csv.boundaries.jsonl'
    path.write_text(
        '{"line": 2, "label": "lift|push", "segments": [{"label": "lift", "start": 0, "stop": 50, '
        '"start_time": 10.0, "stop_time": 11.25}, {"label": "push", "start": 50, "stop": 90, '
        '"start_time": 11.275, "stop_time": 12.25}], "seed": 3}\n')
    assert read_boundaries(str(path)) == {2: [(11.25, 11.275)]}
    path.write_text('{"line": 1}\n')
    with pytest.raises(DatasetError, match='chains.csv.boundaries.jsonl:1: not a boundaries record'):
        read_boundaries(str(path))


def test_the_sidecar_is_found_beside_the_test_file(tmp_path):
    test = str(tmp_path / 'groups.csv')
    assert find_sidecar(test) is None
    (tmp_path / 'groups.csv.boundaries.jsonl').write_text('')
    assert find_sidecar(test).endswith('groups.csv.boundaries.jsonl')
    (tmp_path / 'groups.csv.boundaries').write_text('')
    assert find_sidecar(test).endswith('groups.csv.boundaries')


def test_misses_are_put_down_to_their_kind():
    from lfd_actions.segment.group_evaluation import miss_kind
    truth = [(4.0, 4.3), (8.0, 8.3)]
    assert miss_kind(['lift', 'lift', 'sweep'], truth, ['lift', 'lift', 'sweep'], truth) == ''
    assert miss_kind(['lift', 'sweep'], [(8.0, 8.3)], ['lift', 'lift', 'sweep'], truth) == 'merged repeat'
    assert miss_kind(['lift'], [], ['lift', 'lift', 'lift'], truth) == 'merged repeat'
    assert miss_kind(['lift', 'sweep'], [(4.0, 4.3)], ['lift', 'push', 'sweep'], truth) == 'boundary'
    assert miss_kind(['grasp', 'lift', 'grasp', 'sweep'], [(1.0, 1.0), (2.0, 2.0), (8.0, 8.3)],
                     ['grasp', 'sweep'], [(8.0, 8.3)]) == 'split part'
    assert miss_kind(['sweep', 'push', 'sweep'], truth, ['sweep', 'sweep', 'sweep'], truth) == 'wrong label'
    assert miss_kind(['sweep', 'push', 'sweep'], [(4.0, 4.3), (6.0, 6.0)],
                     ['sweep', 'sweep', 'sweep'], truth) == 'boundary'
