"""The offline evaluator's command line: output, JSON, and clear errors."""
import json

import pytest

from lfd_actions.classify.synthetic import make_dataset
from lfd_actions.cli import offline
from lfd_actions.cli.common import EXIT_FAILURE, EXIT_USAGE
from lfd_actions.dataset import write_dataset


@pytest.fixture(scope='module')
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp('cli')
    demos = make_dataset(per_label=3, seed=5)
    train, test = str(folder / 'train.csv'), str(folder / 'test.csv')
    write_dataset(train, demos[:8])
    write_dataset(test, demos[8:])
    unlabelled = str(folder / 'unlabelled.csv')
    for demo in demos[8:]:
        demo.label = ''
    write_dataset(unlabelled, demos[8:])
    empty = str(folder / 'empty.csv')
    open(empty, 'w').close()
    return {'train': train, 'test': test, 'unlabelled': unlabelled, 'empty': empty,
            'folder': folder}


def run(capsys, *argv):
    status = offline.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_report_has_confusion_counts_and_percent(files, capsys):
    status, out, err = run(capsys, '-d', files['train'], '-t', files['test'])
    assert status == 0
    assert 'Confusion matrix' in out
    assert 'correct' in out and 'incorrect' in out
    assert 'Percent correct:' in out
    for label in ('lift', 'push', 'sweep', 'grasp'):
        assert label in out


def test_json_has_the_documented_fields(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['test'], '--json', '-k', '1')
    assert status == 0
    result = json.loads(out)
    assert set(result) == {'accuracy', 'correct', 'total', 'confusion', 'k', 'automatic_k', 'method'}
    assert result['total'] == 4 and result['k'] == 1 and result['method'] == 'dtw'
    assert 0.0 <= result['accuracy'] <= 1.0
    assert result['correct'] == sum(result['confusion'][t][t] for t in result['confusion'])
    assert sum(sum(row.values()) for row in result['confusion'].values()) == 4


def test_bins_method_and_band_are_accepted(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['test'], '--json',
                         '--method', 'bins')
    assert status == 0 and json.loads(out)['method'] == 'bins'
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['test'], '--json', '--band', '0.2')
    assert status == 0


def test_cross_validation_scores_every_demonstration(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-d', files['test'], '--cross-validate', '--json')
    assert status == 0 and json.loads(out)['total'] == 12


def test_verbose_lists_neighbours(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['test'], '-v', '-k', '2')
    assert status == 0
    assert out.count('predicted') >= 4


def test_plot_writes_a_png(files, capsys):
    path = files['folder'] / 'confusion.png'
    status, _, _ = run(capsys, '-d', files['train'], '-t', files['test'], '--plot', str(path))
    assert status == 0
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


@pytest.mark.parametrize('argv, message', [
    (['-d', 'MISSING', '-t', 'TEST'], 'dataset MISSING: no such file'),
    (['-d', '{train}', '-t', 'MISSING'], 'test file MISSING: no such file'),
    (['-d', '{empty}', '-t', '{test}'], 'holds no labelled demonstration'),
    (['-d', '{train}', '-t', '{unlabelled}'], 'test file holds no labelled demonstration'),
    (['-d', '{folder}', '-t', '{test}'], 'is a directory'),
    (['-t', '{test}'], 'no dataset given'),
    (['-d', '{train}', '-t', '{test}', '-k', '0'], '-k must be at least 1'),
    (['-d', '{train}', '-t', '{test}', '--band', '-2'], 'band must be'),
    (['-d', '{train}', '-t', '{test}', '--cross-validate'], 'not both'),
    (['-d', '{train}', '--cross-validate', '-s'], '-s (supervised) needs -t TEST'),
    (['-d', '{train}', '-g'], '-g needs -t TEST'),
])
def test_bad_input_is_one_line_on_stderr(files, capsys, argv, message):
    argv = [a.format(**files) for a in argv]
    status, out, err = run(capsys, *argv)
    assert status == EXIT_FAILURE
    assert out == ''
    assert err.count('\n') == 1 and err.startswith('classify_action: ')
    assert message in err
    assert 'Traceback' not in err


def test_malformed_lines_are_warned_about_and_strict_refuses(files, capsys, tmp_path):
    broken = tmp_path / 'broken.csv'
    broken.write_text(open(files['train']).read() + '1,2,3,lift\n')
    status, _, err = run(capsys, '-d', str(broken), '-t', files['test'], '--json')
    assert status == 0
    assert f'{broken}:9:' in err and 'warning: skipped' in err
    status, _, err = run(capsys, '-d', str(broken), '-t', files['test'], '--strict')
    assert status == EXIT_FAILURE and f'{broken}:9:' in err


def test_unknown_option_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as caught:
        offline.main(['--no-such-option'])
    assert caught.value.code == EXIT_USAGE
