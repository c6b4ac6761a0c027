"""A private ROS master for tests that need one outside rostest."""
import os
import socket
import subprocess
import time


def free_port():
    with socket.socket() as probe:
        probe.bind(('localhost', 0))
        return probe.getsockname()[1]


class PrivateMaster:
    """roscore on a free port; ``env`` is the environment that talks to it."""

    def __init__(self):
        self.port = free_port()
        self.env = dict(os.environ, ROS_MASTER_URI=f'http://localhost:{self.port}')
        self.process = subprocess.Popen(['roscore', '-p', str(self.port)], env=self.env,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            if subprocess.run(['rostopic', 'list'], env=self.env, capture_output=True).returncode == 0:
                return
            time.sleep(0.3)
        self.stop()
        raise RuntimeError('roscore did not come up within 30 s')

    def start(self, *command, **kwargs):
        """Start a process that talks to this master, in its own process group."""
        return subprocess.Popen(list(command), env=self.env, start_new_session=True, **kwargs)

    def stop(self):
        if self.process.poll() is None:
            os.killpg(self.process.pid, 15)
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                os.killpg(self.process.pid, 9)
                self.process.wait()
