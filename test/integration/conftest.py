"""Integration tests: the real data, the built workspace and its tools.

They run inside ./env.sh (make test), where the catkin workspace is built and
sourced; a test that needs something absent skips and says why.
"""
import os
import shutil
import signal
import subprocess
import sys

import pytest

try:
    import lfd_actions  # noqa: F401  (from the workspace inside ./env.sh)
except ImportError:
    sys.path.insert(0, os.path.abspath(os.path.join(os.path.dirname(__file__), '..', '..', 'src')))

# pytest-xdist's workers run with SIGINT ignored, and an ignored signal stays
# ignored in every process started from them: bash cannot even trap it then,
# so a Ctrl-C sent to capture_all.sh or a launch would do nothing. The
# processes these tests start must meet Ctrl-C as a person's would.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture(scope='session')
def ros_workspace():
    """Skip unless the built workspace is sourced (./env.sh)."""
    found = shutil.which('rospack') and subprocess.run(
        ['rospack', 'find', 'lfd_actions'], capture_output=True).returncode == 0
    if not found:
        pytest.skip('needs the built catkin workspace: run through ./env.sh or make test')
