"""A disk that fills: a small tmpfs mounted for one test, and a filler file.

``SmallDisk(directory, size)`` mounts a tmpfs of ``size`` bytes on
``directory`` (made if missing) and unmounts it on exit. ``fill(leave)``
writes a filler file until only ``leave`` bytes are free; ``unfill()``
deletes it. Needs root (mount); ``unavailable()`` says why not where it
cannot.
"""
from __future__ import annotations

import os
import subprocess
import tempfile
from typing import Optional

FILLER = '.filler'


def unavailable() -> Optional[str]:
    """Why a tmpfs cannot be mounted here, or None when it can."""
    if os.geteuid() != 0:
        return 'needs root to mount a small tmpfs (mount -t tmpfs -o size=...)'
    with tempfile.TemporaryDirectory() as probe:
        try:
            made = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=64k', 'tmpfs', probe],
                                  capture_output=True, text=True)
        except FileNotFoundError:
            return 'needs the mount command'
        if made.returncode != 0:
            return f'mount -t tmpfs failed: {made.stderr.strip()}'
        subprocess.run(['umount', probe], capture_output=True)
    return None


class SmallDisk:
    def __init__(self, directory: str, size: int):
        self.directory = str(directory)
        os.makedirs(self.directory, exist_ok=True)
        subprocess.run(['mount', '-t', 'tmpfs', '-o', f'size={size}', 'tmpfs', self.directory],
                       check=True, capture_output=True)

    def path(self, name: str) -> str:
        return os.path.join(self.directory, name)

    def free(self) -> int:
        """Bytes free for a file."""
        stats = os.statvfs(self.directory)
        return stats.f_bavail * stats.f_frsize

    def fill(self, leave: int = 0) -> None:
        """Grow the filler until ``leave`` bytes (rounded to whole pages) are free."""
        with open(self.path(FILLER), 'ab', buffering=0) as filler:
            while self.free() > leave:
                try:  # a page at least, or a write inside the last page would free nothing more
                    filler.write(b'\0' * max(min(self.free() - leave, 1 << 20), 4096))
                except OSError:
                    break

    def unfill(self) -> None:
        if os.path.exists(self.path(FILLER)):
            os.unlink(self.path(FILLER))

    def close(self) -> None:
        # lazily: a process of the test that still holds a file there must not keep it mounted
        subprocess.run(['umount', '-l', self.directory], capture_output=True)

    def __enter__(self) -> 'SmallDisk':
        return self

    def __exit__(self, *_exc) -> None:
        self.close()
