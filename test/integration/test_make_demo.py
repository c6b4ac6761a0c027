"""The main job end to end: tools/run_demo.sh, as make demo runs it (one of each primitive)."""
import os
import re
import subprocess

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..'))


def test_demo_classifies_each_primitive_and_learns_a_correction(ros_workspace):
    result = subprocess.run([os.path.join(ROOT, 'tools', 'run_demo.sh')], capture_output=True,
                            text=True, timeout=600, env=dict(os.environ, DEMO_COUNT='1'))
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    out = result.stdout
    for primitive in ('lift', 'push', 'sweep', 'grasp'):
        assert f'  {primitive:<10}' in out
    assert 'of 4 classified as performed' in out
    with open(os.path.join(ROOT, 'data', 'default_demonstrations.csv'), 'rb') as handle:
        stored = sum(1 for _ in handle)
    assert f'{stored} -> {stored + 1} lines' in out
    assert 'Classified again with k = 1: nudge' in out
    assert 'Live recognition while the demonstrator performs a chain' in out
    assert 'Final partition: ' in out and 'Performed (on the times above' in out
    # the last step: each primitive performed back from where the arm was, and named as asked
    for primitive in ('lift', 'push', 'sweep', 'grasp'):
        line = next((line for line in out.splitlines() if line.startswith(f'{primitive:<10} performed')), '')
        assert f'(recognized {primitive})' in line, out[-3000:]
    assert 'everything stopped' in out
    # Nothing of this demo is left (other tests may run launches of their own meanwhile).
    port = re.search(r'ROS master on port (\d+)', out).group(1)
    leftovers = subprocess.run(['pgrep', '-f', f'roslaunch -p {port} '], capture_output=True, text=True)
    assert leftovers.stdout.strip() == ''
    # nor any node or master it started (each is given a log under the demo's directory;
    # once a simulated arm stuck in its shutdown outlived the launch)
    work = os.path.dirname(re.search(r"the launch's log: (\S+)", out).group(1))
    nodes = subprocess.run(['pgrep', '-af', f'__log:={work}/log/'], capture_output=True, text=True)
    assert nodes.stdout.strip() == '', nodes.stdout
