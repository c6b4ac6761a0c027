"""A virtual X screen (Xvfb) for the tests that open windows, and what its screenshots hold."""
import os
import shutil
import subprocess
import time

import numpy as np
import pytest

WIDTH, HEIGHT = 1280, 800
TOOLS = ('Xvfb', 'import')  # xvfb, imagemagick (apt-packages.txt)


def need_tools(*more):
    missing = [tool for tool in TOOLS + more if shutil.which(tool) is None]
    if missing:
        pytest.skip(f'needs {", ".join(missing)} (xvfb, imagemagick and rviz are in apt-packages.txt; '
                    f'make setup installs them)')


class Screen:
    """Xvfb on a display of its own; ``env`` runs programs on it, ``shot`` takes a screenshot."""

    def __init__(self):
        read, write = os.pipe()
        self.process = subprocess.Popen(['Xvfb', '-displayfd', str(write), '-screen', '0',
                                         f'{WIDTH}x{HEIGHT}x24', '-nolisten', 'tcp'],
                                        pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True)
        os.close(write)
        with os.fdopen(read) as handle:
            number = handle.readline().strip()
        if not number:
            self.close()
            raise RuntimeError('Xvfb did not start')
        self.display = f':{number}'

    def env(self, base):
        return dict(base, DISPLAY=self.display)

    def shot(self, path) -> np.ndarray:
        """The whole screen as an RGB array (also saved at ``path``: look at it when a test fails)."""
        from PIL import Image
        subprocess.run(['import', '-display', self.display, '-window', 'root', str(path)], check=True,
                       timeout=60, capture_output=True)
        return np.asarray(Image.open(path).convert('RGB')).astype(int)

    def close(self):
        if self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(10)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()


def near(pixels: np.ndarray, colour, within: int) -> np.ndarray:
    """Which pixels are within ``within`` of ``colour`` in every channel."""
    return np.abs(pixels - np.asarray(colour)).max(axis=2) <= within


def extent(mask: np.ndarray) -> int:
    """Rows from the first to the last holding at least three of ``mask``'s pixels (0 if none)."""
    rows = np.nonzero(mask.sum(axis=1) >= 3)[0]
    return int(rows[-1] - rows[0] + 1) if len(rows) else 0


def wait_for(check, timeout, every=2.0):
    """Call ``check`` until it returns '' (all is well) or ``timeout`` s pass; returns the last answer."""
    deadline = time.monotonic() + timeout
    while True:
        problem = check()
        if not problem or time.monotonic() > deadline:
            return problem
        time.sleep(every)
