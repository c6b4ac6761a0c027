"""numba, with its on-disk cache in a place every user can write to.

Compiled kernels are cached (``cache=True``) so a new process does not
compile them again. numba's default cache sits next to the source, which is
read-only when the package is installed system-wide; unless the user chose a
directory (``NUMBA_CACHE_DIR``), use ``~/.cache/lfd_actions/numba``.
"""
from __future__ import annotations

import os

if 'NUMBA_CACHE_DIR' not in os.environ:
    os.environ['NUMBA_CACHE_DIR'] = os.path.join(
        os.environ.get('XDG_CACHE_HOME', os.path.join(os.path.expanduser('~'), '.cache')),
        'lfd_actions', 'numba')

import numba  # noqa: E402  (the cache directory must be set first)

njit = numba.njit
prange = numba.prange
