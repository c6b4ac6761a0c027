"""lfd_actions.export.staging: a directory appears whole or not at all."""
import os
import subprocess
import sys

import pytest

from lfd_actions.export.staging import TargetExists, staged_directory


def test_the_directory_appears_only_when_complete(tmp_path):
    target = tmp_path / 'nested' / 'dataset'
    with staged_directory(str(target)) as staging:
        assert not target.exists()
        assert os.path.dirname(staging) == str(target.parent)  # beside it: the rename stays on one disk
        (tmp_path / 'nested' / os.path.basename(staging) / 'a.txt').write_text('x')
    assert (target / 'a.txt').read_text() == 'x'
    assert os.listdir(str(target.parent)) == ['dataset']
    mask = os.umask(0)
    os.umask(mask)
    assert (target.stat().st_mode & 0o777) == 0o777 & ~mask


def test_an_error_leaves_nothing(tmp_path):
    target = tmp_path / 'dataset'
    with pytest.raises(KeyboardInterrupt):
        with staged_directory(str(target)) as staging:
            open(os.path.join(staging, 'half.parquet'), 'w').write('half')
            raise KeyboardInterrupt
    assert os.listdir(str(tmp_path)) == []


def test_a_full_directory_is_refused_untouched(tmp_path):
    target = tmp_path / 'dataset'
    target.mkdir()
    (target / 'mine').write_text('keep')
    with pytest.raises(TargetExists, match='not empty'):
        with staged_directory(str(target)):
            pass
    assert os.listdir(str(target)) == ['mine'] and os.listdir(str(tmp_path)) == ['dataset']
    (tmp_path / 'file').write_text('')
    with pytest.raises(ValueError, match='not a directory'):
        with staged_directory(str(tmp_path / 'file')):
            pass


def test_a_killed_exports_leftover_goes_with_the_next_export(tmp_path):
    code = ('import os, sys; sys.path[:0] = sys.argv[2:]\n'
            'from lfd_actions.export.staging import staged_directory\n'
            'with staged_directory(sys.argv[1]) as s:\n'
            '    open(os.path.join(s, "x"), "w").write("x"); os.kill(os.getpid(), 9)\n')
    target = str(tmp_path / 'dataset')
    killed = subprocess.run([sys.executable, '-c', code, target] + sys.path, capture_output=True)
    assert killed.returncode == -9
    leftover = [p for p in os.listdir(str(tmp_path)) if '.partial-' in p]
    assert len(leftover) == 1 and not os.path.exists(target)
    alive = tmp_path / f'.dataset.partial-{os.getpid()}-abcdefgh'  # another export, still running
    alive.mkdir()
    with staged_directory(target):
        pass
    assert sorted(os.listdir(str(tmp_path))) == sorted(['dataset', alive.name])
