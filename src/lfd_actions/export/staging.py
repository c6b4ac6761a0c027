"""A directory written in full or not at all: built beside its place, renamed into it at the end.

``staged_directory(target)`` checks that ``target`` is absent or an empty
directory, yields a new directory beside it (``.NAME.partial-PID-XXXX``, on
the same file system), and when the block ends without an error flushes
the files to disk and renames it to ``target``; on any error (Ctrl-C too)
it removes it. A process killed outright leaves its ``.partial`` directory:
the next export into the same place removes those whose process is gone.
"""
from __future__ import annotations

import contextlib
import os
import re
import shutil
import tempfile
from typing import Iterator


class TargetExists(ValueError):
    """The output directory exists and holds files."""


def check_target(target: str) -> None:
    """Raise TargetExists if ``target`` holds anything, ValueError if it is not a directory."""
    if os.path.lexists(target):
        if not os.path.isdir(target) or os.path.islink(target):
            raise ValueError(f'{target} exists and is not a directory')
        if os.listdir(target):
            raise TargetExists(f'{target} exists and is not empty: give a new directory '
                               '(nothing was written)')


def _leftovers(parent: str, name: str) -> Iterator[str]:
    """Partial directories of exports to ``name`` whose process no longer runs."""
    pattern = re.compile(r'^\.' + re.escape(name) + r'\.partial-(\d+)-[A-Za-z0-9_]+$')
    for entry in os.listdir(parent):
        found = pattern.match(entry)
        if not found:
            continue
        try:
            os.kill(int(found.group(1)), 0)
        except ProcessLookupError:
            yield os.path.join(parent, entry)
        except PermissionError:
            continue  # another user's process: alive


def _sync_tree(root: str) -> None:
    for folder, _, files in os.walk(root):
        for name in files:
            descriptor = os.open(os.path.join(folder, name), os.O_RDONLY)
            try:
                os.fsync(descriptor)
            finally:
                os.close(descriptor)
    descriptor = os.open(os.path.dirname(root), os.O_RDONLY)
    try:
        os.fsync(descriptor)
    finally:
        os.close(descriptor)


@contextlib.contextmanager
def staged_directory(target: str) -> Iterator[str]:
    """See the module docstring."""
    target = os.path.abspath(target)
    check_target(target)
    parent, name = os.path.dirname(target), os.path.basename(target)
    os.makedirs(parent, exist_ok=True)
    for leftover in _leftovers(parent, name):
        shutil.rmtree(leftover, ignore_errors=True)
    staging = tempfile.mkdtemp(prefix=f'.{name}.partial-{os.getpid()}-', dir=parent)
    try:
        yield staging
        _sync_tree(staging)
        check_target(target)  # made meanwhile by someone else?
        if os.path.isdir(target):
            os.rmdir(target)   # empty: replaced by the staged one
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(staging, 0o777 & ~mask)  # mkdtemp's is private
        os.rename(staging, target)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
