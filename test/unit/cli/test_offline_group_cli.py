"""classify_action -g: group recordings segmented, printed, scored, plotted."""
import json
import re

import pytest

from chain_files import write_chain_files
from lfd_actions.cli import offline
from lfd_actions.cli.common import EXIT_FAILURE
from lfd_actions.dataset import Demonstration, write_dataset


@pytest.fixture(scope='module')
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp('group')
    written = write_chain_files(folder, per_label=6)
    chains = written['chains']
    unlabelled = str(folder / 'unlabelled.csv')
    still = chains[0].demo.samples.copy()
    still[:, 1:] = still[0, 1:]
    write_dataset(unlabelled, [Demonstration(c.demo.samples, '') for c in chains]
                  + [Demonstration(still, '')])
    bad_boundaries = str(folder / 'bad.boundaries')
    with open(bad_boundaries, 'w') as handle:
        handle.write('12:zz\n')
    return {**written, 'unlabelled': unlabelled, 'bad_boundaries': bad_boundaries}


def run(capsys, *argv):
    status = offline.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_prints_the_label_sequence_with_sample_ranges(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['unlabelled'], '-g')
    assert status == 0
    lines = out.splitlines()
    assert re.match(r'.*unlabelled\.csv:1: (lift|push|sweep|grasp)(\|(lift|push|sweep|grasp))*$',
                    lines[0])
    assert re.match(r'^    (\[\d+:\d+\) \w+ \d+%\s*)+$', lines[1])
    assert 'no movement' in out  # the still recording: zero segments, and it says so
    assert 'Exact sequences' not in out  # nothing to score


def test_json_scores_sequences_and_boundaries(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['groups'], '-g', '--json')
    assert status == 0
    result = json.loads(out)
    for key in ('accuracy', 'total', 'edit_distance', 'boundary_f1', 'boundary_precision',
                'boundary_recall', 'recordings'):
        assert key in result
    assert result['total'] == 2
    assert 0.0 <= result['accuracy'] <= 1.0 and 0.0 <= result['boundary_f1'] <= 1.0
    exact = [r['exact'] for r in result['recordings']]
    assert result['accuracy'] == sum(exact) / 2
    assert result['edit_distance'] == sum(r['edit_distance'] for r in result['recordings']) / 2
    first = result['recordings'][0]
    assert first['truth'] == ['lift', 'grasp']
    assert len(first['true_boundaries']) == 1
    for segment in first['segments']:
        assert set(segment) == {'start', 'end', 'start_time', 'end_time', 'label', 'confidence',
                                'distance'}


@pytest.mark.parametrize('part_cost', ['raw', 'per_sample'])
def test_part_cost_is_passed_to_the_search(files, capsys, part_cost):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['groups'], '-g', '--json',
                         '--part-cost', part_cost)
    assert status == 0
    result = json.loads(out)
    assert result['part_cost'] == part_cost and result['total'] == 2


def test_without_known_boundaries_there_is_no_boundary_score(files, capsys, tmp_path):
    copy = tmp_path / 'copy.csv'
    copy.write_text(open(files['groups']).read())
    status, out, _ = run(capsys, '-d', files['train'], '-t', str(copy), '-g', '--json')
    assert status == 0
    result = json.loads(out)
    assert result['boundary_f1'] is None and result['total'] == 2


def test_plot_writes_one_png_per_recording(files, capsys, tmp_path):
    folder = tmp_path / 'plots'
    status, _, _ = run(capsys, '-d', files['train'], '-t', files['unlabelled'], '-g',
                       '--plot', str(folder))
    assert status == 0
    pngs = sorted(p.name for p in folder.iterdir())
    assert pngs == ['unlabelled_line1.png', 'unlabelled_line2.png', 'unlabelled_line3.png']
    assert all((folder / p).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' for p in pngs)


@pytest.mark.parametrize('argv, message', [
    (['-d', '{train}', '-t', '{groups}', '-g', '--boundaries', '{bad_boundaries}'],
     "bad.boundaries:1: boundary '12:zz'"),
    (['-d', '{train}', '-t', '{groups}', '-g', '--boundaries', 'MISSING'], 'MISSING: no such file'),
    (['-d', '{train}', '-t', '{groups}', '-t', '{groups}', '-g', '--boundaries', '{groups}'],
     'single -t file'),
    (['-d', '{train}', '-t', '{groups}', '-g', '--max-segments', '0'], 'max_segments must be'),
    (['-d', '{train}', '-t', 'MISSING', '-g'], 'test file MISSING: no such file'),
    (['-d', '{train}', '-t', '{groups}', '-g', '-s'], 'either -g or -s'),
    (['-d', '{train}', '-t', '{groups}', '-g', '--plot', '{train}'], 'cannot make the plot directory'),
])
def test_bad_input_is_one_line_on_stderr(files, capsys, argv, message):
    argv = [a.format(**files) for a in argv]
    status, out, err = run(capsys, *argv)
    assert status == EXIT_FAILURE
    assert out == ''
    assert err.count('\n') == 1 and err.startswith('classify_action: ')
    assert message in err


def test_jobs_segment_several_recordings_at_a_time_with_the_same_results(files, capsys):
    outputs = []
    for jobs in ('1', '2'):
        status, out, _ = run(capsys, '-d', files['train'], '-t', files['groups'], '-t',
                             files['unlabelled'], '-g', '--json', '--jobs', jobs)
        assert status == 0
        outputs.append(json.loads(out))
    assert outputs[0] == outputs[1]
    assert len(outputs[0]['recordings']) == 5
