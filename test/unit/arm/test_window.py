"""The PyBullet window's pure parts: what goes through shared memory, the scene handed over, the view."""
import numpy as np
import pytest

from lfd_actions.arm.scene import Scene
from lfd_actions.arm.window import _read, pack, scene_from_json, scene_to_json, unpack, window_view
from lfd_actions.study.tasks import TASK_NAMES, task


def test_poses_go_through_as_they_came():
    joints = [0.1 * i for i in range(8)]
    poses = {'block_1': ((0.4, -0.2, 0.025), (0.0, 0.0, 0.0, 1.0)), 'bowl': ((0.5, 0.1, 0.0), (0.0, 0.0, 0.6, 0.8))}
    values = pack(joints, poses, ['bowl', 'block_1'])
    assert len(values) == 8 + 14
    back_joints, back_poses = unpack(values, ['bowl', 'block_1'])
    assert back_joints == pytest.approx(joints)
    for name, (position, orientation) in poses.items():
        assert back_poses[name] == (position, orientation)


def test_a_frame_being_written_is_not_read():
    shared = np.zeros(1 + 3)
    shared[1:] = [1.0, 2.0, 3.0]
    shared[0] = 2.0  # even: whole
    assert _read(shared).tolist() == [1.0, 2.0, 3.0]
    shared[0] = 3.0  # odd: the simulator is writing it
    assert _read(shared) is None


@pytest.mark.parametrize('name', TASK_NAMES)
def test_the_scene_reaches_the_window_as_it_is(name):
    scene = task(name).scene
    assert scene_from_json(scene_to_json(scene)) == scene
    assert scene_from_json(scene_to_json(Scene())) == Scene()


def test_the_camera_looks_at_the_workspace():
    view = window_view(Scene())
    assert 0.5 <= view.distance <= 1.2 and -60 <= view.pitch <= -15  # near, from above: not 5 m away
    assert 0.2 <= view.target[0] <= 0.4 and view.target[2] == pytest.approx(0.2)
    raised = window_view(Scene(table_height=0.1))
    assert raised.target[2] == pytest.approx(0.3)
