"""numba, with its on-disk cache in a place every user can write to.

Compiled kernels are cached (``cache=True``) so a new process does not
compile them again. numba's default cache sits next to the source, which is
read-only when the package is installed system-wide; unless the user chose a
directory (``NUMBA_CACHE_DIR``), use ``~/.cache/lfd_actions/numba/<digest>``.

The digest is of the sources of the package's compiled modules: numba checks
a cached function against its own file only, so after an upgrade a kernel in
classify/search.py would otherwise keep calling an old copy of one in
classify/dtw.py that it was compiled with.
"""
from __future__ import annotations

import hashlib
import os

# The modules holding kernels compiled into another module's kernels (one calls
# the other), paths from here; open_dtw's kernels call only their own.
# test/unit/test_layout.py checks that the list is complete and that each exists.
COMPILED_MODULES = ('classify/dtw.py', 'classify/bounds.py', 'classify/search.py', '_numba.py')


def sources_digest() -> str:
    """A short digest of the compiled modules' sources."""
    digest = hashlib.sha1()
    here = os.path.dirname(os.path.abspath(__file__))
    for name in COMPILED_MODULES:
        try:
            with open(os.path.join(here, *name.split('/')), 'rb') as source:
                digest.update(source.read())
        except OSError:
            digest.update(name.encode())
    return digest.hexdigest()[:12]


if 'NUMBA_CACHE_DIR' not in os.environ:
    os.environ['NUMBA_CACHE_DIR'] = os.path.join(
        os.environ.get('XDG_CACHE_HOME', os.path.join(os.path.expanduser('~'), '.cache')),
        'lfd_actions', 'numba', sources_digest())

import numba  # noqa: E402  (the cache directory must be set first)

njit = numba.njit
prange = numba.prange
