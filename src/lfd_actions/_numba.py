"""numba, with its on-disk cache in a place every user can write to.

Compiled kernels are cached (``cache=True``) so a new process does not
compile them again. numba's default cache sits next to the source, which is
read-only when the package is installed system-wide; unless the user chose a
directory (``NUMBA_CACHE_DIR``), use ``~/.cache/lfd_actions/numba/<digest>``.

``PackageCacheLocator`` keeps the cache of a checkout's kernels where any
checkout of the same sources finds it (below). The digest is of the sources
of the package's compiled modules: numba checks a cached function against
its own file only, so after an upgrade a kernel in classify/search.py would
otherwise keep calling an old copy of one in classify/dtw.py that it was
compiled with.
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
from numba.core import caching as _caching  # noqa: E402

njit = numba.njit
prange = numba.prange

_PACKAGE_DIR = os.path.dirname(os.path.abspath(__file__))
# numba's own (internal) names: 0.58 has them with a leading underscore, later
# releases without; where neither is found numba's default placement stays.
_BASE_LOCATOR = getattr(_caching, 'UserProvidedCacheLocator', getattr(_caching, '_UserProvidedCacheLocator', None))
_CACHE_IMPL = getattr(_caching, 'CacheImpl', getattr(_caching, '_CacheImpl', None))


if _BASE_LOCATOR is not None and isinstance(getattr(_CACHE_IMPL, '_locator_classes', None), list):
    class PackageCacheLocator(_BASE_LOCATOR):
        """Where the package's kernels are cached: by their place in the package and
        their sources' contents, so that another checkout of the same sources (a
        fresh clone, a CI run) loads them. numba files a cache under the source's
        absolute path, and numba 0.58 (Python 3.8's) judges it by the source's
        modification time: every fresh clone compiled everything again (some 2
        minutes of CPU on 3.8)."""

        def __init__(self, py_func, py_file):
            super().__init__(py_func, py_file)
            relative = os.path.relpath(os.path.dirname(os.path.abspath(py_file)), _PACKAGE_DIR)
            self._cache_path = os.path.join(numba.config.CACHE_DIR, 'package', relative)

        def get_source_stamp(self):
            with open(self._py_file, 'rb') as source:
                return hashlib.sha1(source.read()).hexdigest()

        @classmethod
        def from_function(cls, py_func, py_file):
            if not os.path.abspath(py_file).startswith(_PACKAGE_DIR + os.sep):
                return None
            return super().from_function(py_func, py_file)

    if PackageCacheLocator not in _CACHE_IMPL._locator_classes:
        _CACHE_IMPL._locator_classes.insert(0, PackageCacheLocator)
