"""Full disks: the classifier's confirmation and the recorder's save on a small tmpfs.

The dataset lives on a tmpfs of a few megabytes, filled up by a filler file.
A confirmation (classify_action) or a save (record_demonstration) must then
be refused with the reason, leave the file byte for byte as it was, keep
the node serving, and succeed once there is room again. (capture_all.sh on
a full disk: test_capture_full_disk.py.)
"""
import os
import subprocess
import time

import pytest

import small_disk
from outage import HERE, Calls
from two_hosts import OPERATOR, ROBOT, OneHost

REASON = small_disk.unavailable()
DEFAULT = os.path.join(HERE, '..', '..', 'data', 'default_demonstrations.csv')
FULL = 'No space left on device'


def _bytes(path):
    with open(path, 'rb') as handle:
        return handle.read()


def _first_lines(path, count):
    with open(DEFAULT) as source, open(path, 'w') as target:
        for _ in range(count):
            target.write(source.readline())


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
def test_a_confirmation_on_a_full_disk_is_refused_and_the_node_keeps_serving(ros_workspace, tmp_path):
    with small_disk.SmallDisk(tmp_path / 'disk', 4 << 20) as disk, OneHost() as hosts:
        dataset = disk.path('lab.csv')
        _first_lines(dataset, 12)
        request = str(tmp_path / 'request.csv')
        _first_lines(request, 1)
        hosts.start_master()
        hosts.start(ROBOT, 'rosrun', 'lfd_actions', 'classify_action', f'_dataset:={dataset}',
                    stdout=open(tmp_path / 'classify_action.log', 'w'), stderr=subprocess.STDOUT)
        calls = Calls(hosts, OPERATOR)
        first = calls(f'classify_file {request}')
        assert first['success'] and first['dataset_size'] == 12, first
        stored = _bytes(dataset)
        disk.fill()

        refused = calls('confirm lift')
        assert not refused['success'], refused
        assert refused['message'].endswith(f'{FULL}; nothing was added'), refused
        assert refused['dataset_size'] == 12
        assert _bytes(dataset) == stored
        assert sorted(os.listdir(disk.directory)) == ['.filler', 'lab.csv'], 'a temporary file left'

        again = calls(f'classify_file {request}')         # still serving, nothing learnt
        assert again['success'] and again['dataset_size'] == 12, again
        disk.unfill()
        confirmed = calls('confirm lift')
        assert confirmed['success'] and confirmed['dataset_size'] == 13, confirmed
        grown = _bytes(dataset)
        assert grown.startswith(stored) and grown.count(b'\n') == 13
        calls('quit')


@pytest.mark.skipif(REASON is not None, reason=REASON or '')
def test_a_save_on_a_full_disk_is_refused_and_the_demonstration_waits(ros_workspace, tmp_path):
    import rosbag
    with small_disk.SmallDisk(tmp_path / 'disk', 4 << 20) as disk, OneHost() as hosts:
        dataset = disk.path('demos.csv')
        _first_lines(dataset, 3)
        stored = _bytes(dataset)
        hosts.start_master()
        hosts.start(ROBOT, 'roslaunch', 'lfd_actions', 'robot.launch', 'sim:=true', 'guard:=false',
                    f'dataset:={dataset}', 'save_bags:=true',
                    stdout=open(tmp_path / 'robot.log', 'w'), stderr=subprocess.STDOUT)
        calls = Calls(hosts, OPERATOR)
        assert calls('start')['success']
        time.sleep(2.5)   # the arm at rest still gives samples: 40 a second (20 needed)
        assert calls('stop')['success']
        disk.fill()
        refused = calls('save lift')
        assert not refused['success'], refused
        assert refused['message'].startswith(f'not saved: could not write {disk.directory}/'), refused
        assert f'{FULL}; nothing was added, and the demonstration waits' in refused['message']
        assert _bytes(dataset) == stored
        bags = os.path.join(disk.directory, 'demos_bags')
        assert os.listdir(bags) == [], 'half a bag was left'
        assert sorted(os.listdir(disk.directory)) == ['.filler', 'demos.csv', 'demos_bags']

        disk.unfill()
        saved = calls('save lift')
        assert saved['success'] and saved['samples'] == refused['samples'] > 20, saved
        grown = _bytes(dataset)
        assert grown.startswith(stored) and grown.count(b'\n') == 4
        with rosbag.Bag(saved['bag_path']) as bag:
            assert bag.get_message_count() == 2 * saved['samples']
        calls('quit')
