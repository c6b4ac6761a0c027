"""tools/link_package.sh: the workspace's package links follow the checkout without ever going away."""
import os
import subprocess

SCRIPT = os.path.join(os.path.dirname(__file__), '..', '..', 'tools', 'link_package.sh')


def link(root, package_dir):
    subprocess.run(['bash', SCRIPT, str(root), str(package_dir)], check=True, capture_output=True)


def identity(path):
    status = os.lstat(path)
    return status.st_ino, status.st_mtime_ns


def test_links_follow_the_checkout_and_right_ones_are_left_alone(tmp_path):
    root = tmp_path / 'checkout'
    (root / 'launch').mkdir(parents=True)
    (root / 'package.xml').write_text('<package/>')
    (root / 'old.txt').write_text('')
    package_dir = root / '.ws' / 'src' / 'pkg'
    link(root, package_dir)
    assert sorted(os.listdir(package_dir)) == ['launch', 'old.txt', 'package.xml']
    assert os.readlink(package_dir / 'package.xml') == '../../../package.xml'
    assert (package_dir / 'package.xml').read_text() == '<package/>'
    before = identity(package_dir / 'package.xml'), identity(package_dir / 'launch')
    (root / 'old.txt').unlink()
    (root / 'new.txt').write_text('')
    link(root, package_dir)
    assert sorted(os.listdir(package_dir)) == ['launch', 'new.txt', 'package.xml']
    # Not removed and made again: a launch looking the package up meanwhile still finds it.
    assert (identity(package_dir / 'package.xml'), identity(package_dir / 'launch')) == before


def test_a_link_to_somewhere_else_is_put_right(tmp_path):
    root = tmp_path / 'checkout'
    root.mkdir()
    (root / 'package.xml').write_text('')
    package_dir = root / '.ws' / 'src' / 'pkg'
    package_dir.mkdir(parents=True)
    os.symlink('/nowhere', package_dir / 'package.xml')
    link(root, package_dir)
    assert os.readlink(package_dir / 'package.xml') == '../../../package.xml'
