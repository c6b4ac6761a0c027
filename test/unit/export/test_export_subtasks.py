"""export_dataset --segment: each frame's subtask is the segmentation's part (classify_action -g's)."""
import json
import os

import numpy as np
import pytest

pytest.importorskip('pyarrow', reason='pyarrow is in requirements.txt (and requirements-py38.txt)')
import pyarrow.parquet as pq  # noqa: E402

from lfd_actions.classify.classifier import KNeighborsDTW  # noqa: E402
from lfd_actions.dataset import read_dataset, write_dataset  # noqa: E402
from lfd_actions.export.command import main  # noqa: E402
from lfd_actions.export.episodes import NO_SUBTASK  # noqa: E402
from lfd_actions.export.lerobot_schema import check_dataset  # noqa: E402
from lfd_actions.segment.chaining import chain  # noqa: E402
from lfd_actions.segment.segmentation import segment_and_classify  # noqa: E402

DEFAULT = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'data', 'default_demonstrations.csv')


def test_every_frames_subtask_is_its_part_of_the_segmentation(tmp_path, capsys):
    stored = read_dataset(DEFAULT).demonstrations
    by_label = {}
    for d in stored:
        by_label.setdefault(d.label, []).append(d)
    # two group recordings made of primitives the classifier does not store
    primitives = [d for label in ('grasp', 'lift', 'push', 'sweep') for d in by_label[label][:4]]
    held_out = [d for label in ('grasp', 'lift', 'push', 'sweep') for d in by_label[label][4:5]]
    groups = [chain([held_out[0], held_out[1]], pauses=[0.8]).demo,
              chain([held_out[2], held_out[3]], pauses=[0.8]).demo]
    write_dataset(str(tmp_path / 'primitives.csv'), primitives)
    write_dataset(str(tmp_path / 'groups.csv'), groups)
    out = str(tmp_path / 'segmented')
    assert main([str(tmp_path / 'groups.csv'), '-o', out, '--segment', '-d', str(tmp_path / 'primitives.csv')]) == 0
    printed = capsys.readouterr().out
    data = pq.read_table(os.path.join(out, 'data', 'chunk-000', 'file-000.parquet'))
    subtasks = pq.read_table(os.path.join(out, 'meta', 'subtasks.parquet'))
    assert json.loads(subtasks.schema.metadata[b'pandas'])['index_columns'] == ['subtask']
    names = subtasks.column('subtask').to_pylist()
    assert subtasks.column('subtask_index').to_pylist() == list(range(len(names)))
    assert f'{len(names)} subtasks' in printed
    classifier = KNeighborsDTW().fit(read_dataset(str(tmp_path / 'primitives.csv')).demonstrations)
    episode = np.array(data.column('episode_index').to_pylist())
    sample = np.array(data.column('sample_index').to_pylist())
    subtask = np.array(data.column('subtask_index').to_pylist())
    seen = set()
    for index, group in enumerate(read_dataset(str(tmp_path / 'groups.csv')).demonstrations):
        parts = segment_and_classify(classifier, group)
        rows = episode == index
        for s, k in zip(sample[rows], subtask[rows]):
            inside = [p.label for p in parts if p.start <= s < p.end]
            assert names[k] == (inside[0] if inside else NO_SUBTASK)
            seen.add(names[k])
        assert [p.label for p in parts] == group.label.split('|')  # the parts are the primitives chained
    assert {'grasp', 'lift', 'push', 'sweep'} <= seen and NO_SUBTASK in seen  # the pause is at rest
    info = json.load(open(os.path.join(out, 'meta', 'info.json')))
    assert info['features']['subtask_index'] == {'dtype': 'int64', 'shape': [1], 'names': None}
    assert 'primitives.csv' in info['lfd_actions']['subtasks']
    assert check_dataset(out) == []


def test_segment_needs_labelled_primitives(tmp_path, capsys):
    stored = read_dataset(DEFAULT).demonstrations[:3]
    write_dataset(str(tmp_path / 'd.csv'), stored)
    assert main([str(tmp_path / 'd.csv'), '-o', str(tmp_path / 'o'), '--segment']) == 1
    assert 'needs the primitives' in capsys.readouterr().err
    from lfd_actions.dataset import Demonstration
    write_dataset(str(tmp_path / 'u.csv'), [Demonstration(d.samples, '') for d in stored])
    assert main([str(tmp_path / 'd.csv'), '-o', str(tmp_path / 'o'), '--segment', '-d', str(tmp_path / 'u.csv')]) == 1
    assert 'hold no labelled demonstration' in capsys.readouterr().err
    assert main([str(tmp_path / 'd.csv'), '-o', str(tmp_path / 'o'), '-d', str(tmp_path / 'd.csv')]) == 1
    assert '-d goes with --segment' in capsys.readouterr().err
    assert not (tmp_path / 'o').exists()
