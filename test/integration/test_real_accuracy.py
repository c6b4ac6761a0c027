"""Accuracy on the real MICO demonstrations (skipped where they are absent).

The targets are the issue's: the 2016 tool reached 82% and 74%.
"""
import json
import os


from lfd_actions.cli import offline

LABELLED = ['test_set_1.csv', 'test_set_2.csv', 'test_set_3.csv', 'demo_set.csv', 'extra_set.csv']


def accuracy(capsys, *argv):
    assert offline.main(list(argv) + ['--json']) == 0
    return json.loads(capsys.readouterr().out)


def files(real_data, *names):
    arguments = []
    for name in names:
        arguments += ['-d', os.path.join(real_data, name)]
    return arguments


def test_small_training_set_classifies_test_set_3(real_data, capsys):
    result = accuracy(capsys, *files(real_data, 'test_set_1.csv', 'demo_set.csv'),
                      '-t', os.path.join(real_data, 'test_set_3.csv'))
    assert result['total'] == 50
    assert result['accuracy'] >= 0.96


def test_every_other_file_classifies_test_set_3(real_data, capsys):
    training = [name for name in LABELLED if name != 'test_set_3.csv']
    result = accuracy(capsys, *files(real_data, *training),
                      '-t', os.path.join(real_data, 'test_set_3.csv'))
    assert result['accuracy'] >= 0.98


def test_leave_one_out_over_all_labelled(real_data, capsys):
    result = accuracy(capsys, *files(real_data, *LABELLED), '--cross-validate')
    assert result['total'] == 103
    assert result['accuracy'] >= 0.97
