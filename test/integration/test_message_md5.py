"""The driver messages we build must be the real driver's, MD5 for MD5.

The sums are those `rosmsg md5` / `rossrv md5` print for the lab's jaco_msgs
and Kinova's kinova_msgs (docs: ../shared/docs/mico_interfaces.md).
"""
import importlib

import pytest

EXPECTED = {
    'FingerPosition': 'f56891e5dcd1900989f764a9b845c8e5',
    'SetFingersPositionAction': '81d84b11233a19b356267455d91f68ba',
    'SetFingersPositionActionGoal': '03a27b43057751da237ef6f97e30dbf9',
    'SetFingersPositionGoal': 'bdbf88b45be6ef8cd65f0b4fc487d49d',
    'SetFingersPositionResult': 'bdbf88b45be6ef8cd65f0b4fc487d49d',
    'SetFingersPositionFeedback': 'bdbf88b45be6ef8cd65f0b4fc487d49d',
}
KINOVA_ONLY = {
    'PoseVelocity': '37cb696ff239fbcc6aa4a04f7318d9da',
    # out/joint_torques and out/joint_angles (noetic: seven float32 joints; the
    # sum is that of kinova_msgs/JointVelocity, which has the same fields).
    'JointAngles': 'bf16c4e5154848a0767d1aaab0a4796b',
}
HOME_ARM = '46e470f2c1a7177398c57a43eafe8d67'
TWIST_STAMPED = '98d34b0043a2093cf9d9345ab6eef12e'


def cases():
    for package in ('jaco_msgs', 'kinova_msgs'):
        for name, md5 in EXPECTED.items():
            yield package, name, md5
    for name, md5 in KINOVA_ONLY.items():
        yield 'kinova_msgs', name, md5


@pytest.mark.parametrize('package, name, md5', list(cases()))
def test_message_md5(ros_workspace, package, name, md5):
    module = importlib.import_module(f'{package}.msg')
    assert getattr(module, name)._md5sum == md5


@pytest.mark.parametrize('package', ['jaco_msgs', 'kinova_msgs'])
def test_home_arm_service_md5(ros_workspace, package):
    module = importlib.import_module(f'{package}.srv')
    assert module.HomeArm._md5sum == HOME_ARM


def test_twist_stamped_md5(ros_workspace):
    from geometry_msgs.msg import TwistStamped
    assert TwistStamped._md5sum == TWIST_STAMPED
