"""classify_action --via-service and the node's command line without a service.

A running service is the rostests' business (test/ros/classify_service*.test);
here: the errors a user meets without one, one line each.
"""
import os
import subprocess

import pytest

DEFAULT_DATASET = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', 'data',
                                               'default_demonstrations.csv'))


def one_line(status, err, text):
    assert status == 1
    assert err.count('\n') == 1 and err.startswith('classify_action: ')
    assert text in err and 'Traceback' not in err


def test_no_service_is_one_line_through_rosrun(ros_workspace):
    environment = dict(os.environ, ROS_MASTER_URI='http://localhost:9')
    result = subprocess.run(['rosrun', 'lfd_actions', 'classify_action', '--via-service',
                             '-t', DEFAULT_DATASET, '--timeout', '0.5'],
                            capture_output=True, text=True, timeout=120, env=environment)
    one_line(result.returncode, result.stderr,
             'service /classify_action did not appear within 0.5 s')
    assert 'ROS_MASTER_URI=http://localhost:9' in result.stderr


@pytest.mark.parametrize('argv, text', [
    (['-d', DEFAULT_DATASET, '-t', DEFAULT_DATASET], 'leave out -d'),
    (['-t', DEFAULT_DATASET, '--method', 'bins'], 'the node\'s parameters'),
    (['-t', DEFAULT_DATASET, '--absolute'], 'the node\'s parameters'),
    (['--cross-validate'], 'offline only'),
    (['-t', DEFAULT_DATASET, '-s'], 'offline only'),
    ([], 'no test file given'),
    (['-t', '/no/such/file.csv'], 'no such file'),
])
def test_offline_only_options_and_bad_files_are_refused(ros_workspace, capsys, argv, text):
    from lfd_actions.nodes import classify_action
    status = classify_action.main(['--via-service', *argv])
    out, err = capsys.readouterr()
    assert out == ''
    one_line(status, err, text)


def test_node_refuses_evaluator_options(ros_workspace, capsys):
    from lfd_actions.nodes import classify_action
    status = classify_action.main(['-d', DEFAULT_DATASET])
    one_line(status, capsys.readouterr().err, 'the node takes parameters such as _dataset:=PATH')


def test_help_names_via_service(ros_workspace, capsys):
    from lfd_actions.nodes import classify_action
    for argv, expected in ((['--via-service', '-h'], '--timeout'), (['-h'], '--via-service')):
        with pytest.raises(SystemExit) as exited:
            classify_action.main(argv)
        assert exited.value.code == 0 and expected in capsys.readouterr().out
