"""classify_action as a user runs it: through rosrun, in the built workspace."""
import json
import os
import subprocess

DEFAULT_DATASET = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', 'data',
                                               'default_demonstrations.csv'))


def rosrun(*arguments, timeout=300):
    return subprocess.run(['rosrun', 'lfd_actions', 'classify_action', *arguments],
                          capture_output=True, text=True, timeout=timeout)


def test_help(ros_workspace):
    result = rosrun('-h')
    assert result.returncode == 0 and '--cross-validate' in result.stdout


def test_embedded_dataset_cross_validates(ros_workspace):
    result = rosrun('-d', DEFAULT_DATASET, '--cross-validate', '--json')
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report['total'] >= 32 and report['accuracy'] > 0.8


def test_missing_file_is_one_line_without_traceback(ros_workspace):
    result = rosrun('-d', '/no/such/file.csv', '-t', DEFAULT_DATASET)
    assert result.returncode == 1
    assert result.stderr.strip().count('\n') == 0 and 'no such file' in result.stderr


def test_ros_remapping_arguments_are_ignored_offline(ros_workspace, tmp_path):
    # Two of the demonstrations to classify: the arguments are the point, not the
    # evaluation (all 80 against the dataset took 41 s on a loaded make test).
    queries = tmp_path / 'two.csv'
    with open(DEFAULT_DATASET) as handle:
        queries.write_text(''.join(line for _, line in zip(range(2), handle)))
    result = rosrun('-d', DEFAULT_DATASET, '-t', str(queries), '--json', '__name:=evaluator')
    assert result.returncode == 0, result.stderr
    assert os.path.exists(DEFAULT_DATASET)
