"""Supervised classification in a terminal (-s): answers fed on stdin."""
import io
import json

import pytest

from lfd_actions.classify.classifier import KNeighborsDTW
from lfd_actions.classify.synthetic import make_dataset
from lfd_actions.cli import offline
from lfd_actions.cli.common import EXIT_FAILURE
from lfd_actions.cli.supervision import Supervisor, check_true_label
from lfd_actions.dataset import Demonstration, read_dataset, write_dataset


@pytest.fixture()
def files(tmp_path):
    demos = make_dataset(per_label=2, seed=11)
    train, test = str(tmp_path / 'train.csv'), str(tmp_path / 'test.csv')
    write_dataset(train, demos[:4])
    write_dataset(test, demos[4:])
    return {'train': train, 'test': test, 'demos': demos}


def supervise(files, answers):
    classifier = KNeighborsDTW(k=1).fit(read_dataset(files['train']).demonstrations)
    prompts = io.StringIO()
    supervisor = Supervisor(classifier, files['train'], io.StringIO(answers), prompts)
    return supervisor.run(read_dataset(files['test']).demonstrations), prompts.getvalue(), classifier


def test_confirmed_and_corrected_demonstrations_are_appended(files):
    tests = read_dataset(files['test']).demonstrations
    before = open(files['train']).read()
    run, prompts, classifier = supervise(files, 'y\nn\nwave\ns\nq\n')
    assert (run.confirmed, run.corrected, run.skipped, run.unanswered) == (1, 1, 1, 1)
    after = read_dataset(files['train'])
    assert open(files['train']).read().startswith(before)
    assert [d.label for d in after][-2:] == [run.evaluation.outcomes[0].result.label, 'wave']
    # appended byte for byte with the new label
    assert open(files['train']).read().splitlines()[-1] == tests[1].text.rsplit(',', 1)[0] + ',wave'
    assert len(classifier) == 6
    assert [o.truth for o in run.evaluation.outcomes][1] == 'wave'
    assert 'is it' in prompts and '[2/4]' in prompts


def test_a_correction_is_a_neighbour_for_the_next_guess(files):
    # the same demonstration twice: corrected the first time, guessed right the second
    tests = read_dataset(files['test']).demonstrations
    classifier = KNeighborsDTW(k=1).fit(read_dataset(files['train']).demonstrations)
    prompts = io.StringIO()
    run = Supervisor(classifier, files['train'], io.StringIO('n\nwave\ny\n'), prompts).run(
        [tests[0], tests[0]])
    assert [o.result.label for o in run.evaluation.outcomes][1] == 'wave'
    assert run.corrected == 1 and run.confirmed == 1


def test_bad_labels_and_answers_are_asked_again(files):
    run, prompts, _ = supervise(files, 'maybe\nn\na,b\ngrasp|lift\n\ntwo words\nwave\n')
    assert 'answer y, n, s or q' in prompts
    assert 'not a single token' in prompts and 'group recording' in prompts
    assert 'a label is needed' in prompts and 'whitespace' in prompts
    assert run.corrected == 1 and read_dataset(files['train']).demonstrations[-1].label == 'wave'


def test_end_of_input_stops_without_adding(files):
    before = open(files['train']).read()
    run, _, _ = supervise(files, '')
    assert run.unanswered == 4 and not run.appended
    assert open(files['train']).read() == before
    run, _, _ = supervise(files, 'n\n')  # ends while asking for the label
    assert run.unanswered == 4 and open(files['train']).read() == before


@pytest.mark.parametrize('label', ['', 'a,b', 'a\nb', 'a|b', ' a'])
def test_check_true_label_refuses(label):
    with pytest.raises(ValueError):
        check_true_label(label)


def test_offline_cli_supervised_reads_stdin(files, capsys, monkeypatch):
    monkeypatch.setattr('sys.stdin', io.StringIO('y\ny\nn\nwave\ny\n'))
    status = offline.main(['-d', files['train'], '-t', files['test'], '-s', '-k', '1', '--json'])
    out, err = capsys.readouterr()
    assert status == 0
    report = json.loads(out)
    assert report['total'] == 4
    assert 'wave' in report['confusion']
    assert 'appended 4 demonstrations to ' + files['train'] in err
    assert len(read_dataset(files['train'])) == 8


def test_offline_cli_supervised_accepts_unlabelled_tests(files, capsys, monkeypatch, tmp_path):
    unlabelled = str(tmp_path / 'live.csv')
    write_dataset(unlabelled, [Demonstration(d.samples, '') for d in files['demos'][4:6]])
    monkeypatch.setattr('sys.stdin', io.StringIO('y\ns\n'))
    status = offline.main(['-d', files['train'], '-t', unlabelled, '-s'])
    out, err = capsys.readouterr()
    assert status == 0 and 'Percent correct: 100.00% (1 of 1' in out
    assert '1 confirmed, 0 corrected, 1 skipped' in err


def test_offline_cli_supervised_reports_a_failed_append(files, capsys, monkeypatch, tmp_path):
    monkeypatch.setattr('sys.stdin', io.StringIO('y\n'))

    def broken(path, demo):
        raise OSError(13, 'Permission denied')

    monkeypatch.setattr('lfd_actions.cli.supervision.append_demonstration', broken)
    status = offline.main(['-d', files['train'], '-t', files['test'], '-s'])
    _, err = capsys.readouterr()
    assert status == EXIT_FAILURE
    last = err.splitlines()[-1]
    assert last.startswith('classify_action: cannot append to') and 'Permission denied' in last
    assert 'Traceback' not in err
