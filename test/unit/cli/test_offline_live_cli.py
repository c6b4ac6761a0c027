"""classify_action -g --online: recordings replayed through the live recogniser and scored."""
import json

import pytest

from chain_files import write_chain_files
from lfd_actions.cli import offline
from lfd_actions.cli.common import EXIT_FAILURE


@pytest.fixture(scope='module')
def files(tmp_path_factory):
    return write_chain_files(tmp_path_factory.mktemp('online'), per_label=4)


def run(capsys, *argv):
    status = offline.main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def test_json_has_the_live_figures_and_the_final_partitions(files, capsys):
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['groups'], '-g', '--online', '--json')
    assert status == 0
    result = json.loads(out)
    for key in ('frame_accuracy', 'median_delay', 'early_fraction', 'flips_per_primitive',
                'update_ms_p95', 'accuracy', 'boundary_f1', 'recordings', 'online'):
        assert key in result, key
    assert result['primitives'] == 5
    assert 0.5 < result['frame_accuracy'] <= 1.0
    assert 0.0 <= result['median_delay'] < 1.5
    assert result['update_ms_p95'] > 0
    # The final partitions are -g's own.
    status, plain, _ = run(capsys, '-d', files['train'], '-t', files['groups'], '-g', '--json')
    assert [r['segments'] for r in result['recordings']] == \
        [r['segments'] for r in json.loads(plain)['recordings']]
    changes = result['online'][0]['changes']
    assert changes[0][1] == 'idle' and any(label == 'lift' for _, label, _ in changes)


def test_the_report_prints_the_label_changes_and_plots(files, capsys):
    plots = files['folder'] / 'plots'
    status, out, _ = run(capsys, '-d', files['train'], '-t', files['groups'], '-g', '--online',
                         '--plot', str(plots))
    assert status == 0
    assert 'groups.csv:1: live 0.0 s idle' in out
    assert 'Final partitions (as -g):' in out and 'frame accuracy' in out
    assert sorted(p.name for p in plots.glob('*.png')) == ['groups_line1.png', 'groups_line2.png']


@pytest.mark.parametrize('extra, message', [
    ([], '--online goes with -g'),
    (['-g', '--method', 'bins'], 'DTW classifier without a band'),
    (['-g', '--band', '0.2'], 'DTW classifier without a band'),
    (['-g', '--rate', '0'], '--rate must be > 0'),
])
def test_what_the_live_recogniser_cannot_do_is_refused(files, capsys, extra, message):
    status, _, err = run(capsys, '-d', files['train'], '-t', files['groups'], '--online', *extra)
    assert status == EXIT_FAILURE and message in err
