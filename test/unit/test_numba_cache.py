"""The kernels' disk cache serves any checkout of the same sources (``_numba.PackageCacheLocator``)."""
import os
import shutil
import subprocess
import sys

PACKAGE = os.path.join(os.path.dirname(__file__), '..', '..', 'src', 'lfd_actions')

# One small kernel, compiled or loaded; its dispatcher counts which.
PROBE = ('import sys; sys.path.insert(0, sys.argv[1]); from lfd_actions.classify import dtw; '
         'dtw.band_limits(5, 7, 2); s = dtw.band_limits.stats; '
         'print(sum(s.cache_hits.values()), sum(s.cache_misses.values()))')


def probe(root, cache):
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    done = subprocess.run([sys.executable, '-c', PROBE, str(root)], env=environment,
                          capture_output=True, text=True, check=True)
    hits, misses = (int(word) for word in done.stdout.split()[-2:])
    return hits, misses


def copy_of_the_package(root):
    shutil.copytree(PACKAGE, os.path.join(root, 'lfd_actions'),
                    ignore=shutil.ignore_patterns('__pycache__'))
    return root


def test_a_fresh_checkout_elsewhere_loads_what_another_compiled(tmp_path):
    cache = tmp_path / 'cache'
    first = copy_of_the_package(tmp_path / 'first')
    second = copy_of_the_package(tmp_path / 'second')
    for folder, _, files in os.walk(second):  # a clone made later: other modification times
        for name in files:
            os.utime(os.path.join(folder, name), (1e9, 1e9))
    assert probe(first, cache) == (0, 1)  # compiled
    assert probe(second, cache) == (1, 0)  # loaded, though elsewhere and newer
    # Filed by its place in the package, not by the checkout's path.
    assert any(name.startswith('dtw.band_limits') for name in os.listdir(cache / 'package' / 'classify'))


def test_a_changed_source_is_compiled_again(tmp_path):
    cache = tmp_path / 'cache'
    first = copy_of_the_package(tmp_path / 'first')
    assert probe(first, cache) == (0, 1)
    path = os.path.join(first, 'lfd_actions', 'classify', 'dtw.py')
    with open(path, 'a') as handle:
        handle.write('\n# changed\n')
    assert probe(first, cache) == (0, 1)
