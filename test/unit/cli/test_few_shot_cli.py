"""classify_action --few-shot N: the report, its JSON, -v, --plot and clear errors."""
import json
import os

import pytest

from lfd_actions.classify.synthetic import make_dataset
from lfd_actions.cli import offline
from lfd_actions.cli.common import EXIT_FAILURE
from lfd_actions.dataset import write_dataset


@pytest.fixture(scope='module')
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp('few_shot')
    demos = make_dataset(per_label=4, seed=31)
    pool, test = str(folder / 'pool.csv'), str(folder / 'test.csv')
    write_dataset(pool, demos[:12])
    write_dataset(test, demos[12:])
    return {'pool': pool, 'test': test, 'folder': folder}


def run(capsys, *argv):
    status = offline.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_report_gives_mean_worst_best_and_the_summed_confusion(files, capsys):
    status, out, _ = run(capsys, '-d', files['pool'], '--few-shot', '1', '--draws', '4')
    assert status == 0
    assert 'Summed over the draws' in out and 'Confusion matrix' in out
    assert 'Mean accuracy:' in out and 'worst draw' in out and 'best' in out
    assert 'k=1 (automatic)' in out
    assert out.count('Accuracy per draw') == 1


def test_json_adds_the_few_shot_figures_and_repeats_with_the_seed(files, capsys):
    argv = ['-d', files['pool'], '-t', files['test'], '--few-shot', '2', '--draws', '3',
            '--seed', '7', '--json']
    status, out, _ = run(capsys, *argv)
    assert status == 0
    result = json.loads(out)
    for field in ('mean_accuracy', 'worst_accuracy', 'best_accuracy', 'draws', 'confusion',
                  'per_draw', 'k', 'method'):
        assert field in result
    assert result['draws'] == 3 and result['few_shot'] == 2 and result['k'] == 2
    assert result['total'] == 3 * 4
    assert run(capsys, *argv)[1] == out
    assert json.loads(run(capsys, *argv[:-2], '8', '--json')[1])['per_draw'] != result['per_draw']


def test_verbose_names_the_neighbours_of_each_miss(files, capsys):
    status, out, _ = run(capsys, '-d', files['pool'], '--few-shot', '1', '--draws', '6', '-v',
                         '--features', 'joints', '--absolute', '-k', '1')
    assert status != 0  # --absolute with --features is refused
    status, out, _ = run(capsys, '-d', files['pool'], '--few-shot', '1', '--draws', '6', '-v',
                         '--absolute')
    assert status == 0
    misses = [line for line in out.splitlines() if line.startswith('draw ')]
    summary = json.loads(run(capsys, '-d', files['pool'], '--few-shot', '1', '--draws', '6',
                             '--absolute', '--json')[1])
    assert len(misses) == summary['total'] - summary['correct']
    for line in misses:
        assert 'predicted' in line and 'nearest' in line


def test_plot_writes_the_mean_confusion_matrix(files, capsys):
    target = str(files['folder'] / 'mean.png')
    status, _, _ = run(capsys, '-d', files['pool'], '--few-shot', '1', '--draws', '2',
                       '--plot', target)
    assert status == 0 and os.path.getsize(target) > 1000


@pytest.mark.parametrize('extra, message', [
    (['--few-shot', '3'], 'nothing left to test'),
    (['--few-shot', '4'], 'has 3'),
    (['--few-shot', '0'], 'at least 1'),
    (['--few-shot', '1', '--draws', '0'], 'at least 1'),
    (['--few-shot', '1', '--cross-validate'], 'do not apply'),
    (['--few-shot', '1', '--mirror', 'on', '--features', 'joints'], 'travel'),
])
def test_bad_few_shot_requests_say_why(files, capsys, extra, message):
    status, out, err = run(capsys, '-d', files['pool'], *extra)
    assert status == EXIT_FAILURE and out == ''
    assert message in err
