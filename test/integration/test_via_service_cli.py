"""classify_action --via-service and the node's command line, through rosrun.

A running service is the rostests' business (test/ros/classify_service*.test);
here: the errors a user meets without one, one line each.
"""
import os
import subprocess

DEFAULT_DATASET = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', 'data',
                                               'default_demonstrations.csv'))


def rosrun(*arguments, master='http://localhost:9'):
    environment = dict(os.environ, ROS_MASTER_URI=master)
    return subprocess.run(['rosrun', 'lfd_actions', 'classify_action', *arguments],
                          capture_output=True, text=True, timeout=120, env=environment)


def one_line(result, text):
    assert result.returncode == 1
    assert result.stderr.count('\n') == 1 and result.stderr.startswith('classify_action: ')
    assert text in result.stderr and 'Traceback' not in result.stderr


def test_no_service_is_one_line(ros_workspace):
    result = rosrun('--via-service', '-t', DEFAULT_DATASET, '--timeout', '0.5')
    one_line(result, 'service /classify_action did not appear within 0.5 s')
    assert 'ROS_MASTER_URI=http://localhost:9' in result.stderr


def test_offline_only_options_are_refused(ros_workspace):
    one_line(rosrun('--via-service', '-d', DEFAULT_DATASET, '-t', DEFAULT_DATASET),
             'leave out -d')
    one_line(rosrun('--via-service', '-t', DEFAULT_DATASET, '--method', 'bins'),
             'the node\'s parameters')
    one_line(rosrun('--via-service', '--cross-validate'), 'offline only')
    one_line(rosrun('--via-service'), 'no test file given')


def test_node_refuses_evaluator_options(ros_workspace):
    one_line(rosrun('-d', DEFAULT_DATASET), 'the node takes parameters such as _dataset:=PATH')


def test_help_names_via_service(ros_workspace):
    result = rosrun('--via-service', '-h')
    assert result.returncode == 0 and '--service' in result.stdout and '--timeout' in result.stdout
    assert '--via-service' in rosrun('-h').stdout
