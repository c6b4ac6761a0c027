"""capture_all.sh when its disk fills: a small tmpfs and a camera of random pixels.

The script looks at the free space itself (rosbag does only every 20 s, and
then only stops writing): under ``--min-space`` it stops rosbag cleanly,
says the disk is full and exits with status 3, and the bag reads back. When
rosbag's own write fails first (``--min-space 0``), its unclosed bag is
reindexed in place (``rosbag reindex`` would need room for a copy). Files
already on the disk are left as they were.
"""
import glob
import os
import signal
import subprocess
import sys

import pytest

import small_disk
from rosmaster import PrivateMaster

REASON = small_disk.unavailable()
HERE = os.path.dirname(os.path.abspath(__file__))
MB = 1 << 20


@pytest.fixture(scope='module')
def camera(ros_workspace):
    master = PrivateMaster()
    # 100 kB at 20 Hz: 2 MB/s, so that the script's look every 0.5 s keeps ahead of a margin
    # of a few MB even on a busy machine
    process = master.start(sys.executable, os.path.join(HERE, 'hosts', 'noise_camera.py'),
                           '100000', '20', stdout=subprocess.DEVNULL)
    yield master
    os.killpg(process.pid, signal.SIGKILL)
    process.wait()
    master.stop()


def _capture(master, directory, *arguments):
    return subprocess.run(['rosrun', 'lfd_actions', 'capture_all.sh', '-o', directory, *arguments],
                          env=master.env, capture_output=True, text=True, timeout=600)  # a hang, not a busy machine


def _earlier(disk):
    path = disk.path('capture_earlier.bag')
    with open(path, 'wb') as handle:
        handle.write(os.urandom(MB // 2))
    with open(path, 'rb') as handle:
        return path, handle.read()


def _read_back(bag_path):
    import rosbag
    with rosbag.Bag(bag_path) as bag:
        return bag.get_type_and_topic_info().topics['xtion_camera/rgb/image_raw'].message_count


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
@pytest.mark.parametrize('size, min_space, closed', [(8, '4M', 'closed cleanly'),
                                                     (6, '0', 'reindexed in place into')])
def test_a_full_disk_stops_the_capture_and_the_bag_reads_back(camera, tmp_path, size, min_space,
                                                              closed):
    with small_disk.SmallDisk(tmp_path / 'disk', size * MB) as disk:
        earlier, content = _earlier(disk)
        result = _capture(camera, disk.directory, '--min-space', min_space)
        output = result.stdout + result.stderr
        assert result.returncode == 3, output
        assert 'capture_all.sh: the disk is full' in result.stderr
        assert closed in result.stdout, output
        bags = [b for b in glob.glob(disk.path('capture_*.bag')) if b != earlier]
        assert len(bags) == 1 and not glob.glob(disk.path('*.active')), os.listdir(disk.directory)
        assert _read_back(bags[0]) > 5, output
        with open(earlier, 'rb') as handle:
            assert handle.read() == content


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
def test_too_little_room_to_start_is_said(camera, tmp_path):
    with small_disk.SmallDisk(tmp_path / 'disk', 1 * MB) as disk:
        result = _capture(camera, disk.directory, '--min-space', '2M')
        assert result.returncode == 3
        assert 'the disk is full' in result.stderr and 'not recording' in result.stderr
        assert os.listdir(disk.directory) == []
