"""Bags with capture_all.sh's topics, written with the rosbag API (the simulator has no camera).

``write_capture(path, ...)`` writes what a capture of the 2016 driver holds:
joint states and the tool pose at 40 Hz (stamped a little before the bag
received them, the pose 1 ms after the joints), finger positions and
efforts, the driver's velocity commands and one finger goal, and an RGB
camera at 15 Hz; ``read_capture`` reads the raw values back for checks.
"""
import numpy as np

JOINTS = [f'mico_joint_{i}' for i in range(1, 7)] + ['mico_joint_finger_1', 'mico_joint_finger_2']
CAMERA = 'xtion_camera/rgb/image_raw'
START = 1_700_000_000.0


def image(k, height=48, width=64):
    """A frame that differs from every other: a gradient moving with k, and noise."""
    rng = np.random.default_rng(k)
    pixels = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
    pixels[:, :, 0] = (np.arange(width)[None, :] * 4 + 7 * k) % 256
    return pixels


def write_capture(path, seconds=4.0, camera=True, commands=True, arm=True, encoding='rgb8'):
    import genpy
    import rosbag
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from jaco_msgs.msg import FingerPosition, SetFingersPositionActionGoal
    from sensor_msgs.msg import Image, JointState
    rng = np.random.default_rng(7)
    with rosbag.Bag(path, 'w') as bag:
        for i in range(int(seconds * 40)):
            t = START + i / 40 + rng.uniform(0, 0.004)
            if arm:
                state = JointState(name=JOINTS, position=list(1.0 + 0.01 * i + 0.1 * np.arange(8)),
                                   velocity=[0.01] * 8, effort=[0.0] * 8)
                state.header.stamp = genpy.Time.from_sec(t - 0.002)
                bag.write('/joint_states', state, genpy.Time.from_sec(t))
                pose = PoseStamped()
                pose.header.stamp, pose.header.frame_id = genpy.Time.from_sec(t - 0.001), 'mico_link_base'
                pose.pose.position.x, pose.pose.position.y, pose.pose.position.z = 0.3 + 0.001 * i, -0.2, 0.4
                angle = 0.01 * i
                pose.pose.orientation.z, pose.pose.orientation.w = np.sin(angle / 2), np.cos(angle / 2)
                bag.write('/mico_arm_driver/out/tool_position', pose, genpy.Time.from_sec(t + 0.0005))
                bag.write('/mico_arm_driver/out/finger_position', FingerPosition(100.0, 100.0, 0.0),
                          genpy.Time.from_sec(t + 0.0007))
            if commands and 20 <= i < 100:
                twist = TwistStamped()
                twist.header.stamp = genpy.Time.from_sec(t)
                twist.twist.linear.x, twist.twist.angular.z = 0.04, 0.4 * (i % 3)
                bag.write('/mico_arm_driver/in/cartesian_velocity', twist, genpy.Time.from_sec(t + 0.0002))
            if commands and i == 60:
                goal = SetFingersPositionActionGoal()
                goal.goal.fingers.finger1, goal.goal.fingers.finger2 = 7200.0, 7000.0
                bag.write('/mico_arm_driver/fingers/finger_positions/goal', goal, genpy.Time.from_sec(t))
        if camera:
            for k in range(int(seconds * 15)):
                pixels = image(k)
                message = Image(height=48, width=64, encoding=encoding, step=64 * 3,
                                data=(pixels if encoding == 'rgb8' else pixels[..., ::-1]).tobytes())
                message.header.stamp = genpy.Time.from_sec(START + 0.05 + k / 15)
                bag.write('/' + CAMERA, message, genpy.Time.from_sec(START + 0.06 + k / 15))


def read_capture(path):
    """Raw values by topic: bag times, and the arm's, commands' and camera's numbers."""
    import rosbag
    found = {}
    with rosbag.Bag(path) as bag:
        for topic, message, when in bag.read_messages():
            entry = found.setdefault(topic.lstrip('/'), {'times': [], 'values': []})
            entry['times'].append(when.to_sec())
            if topic.endswith('joint_states'):
                entry['values'].append(list(message.position))
            elif topic.endswith('tool_position'):
                p, q = message.pose.position, message.pose.orientation
                entry['values'].append([p.x, p.y, p.z, q.x, q.y, q.z, q.w])
            elif topic.endswith('cartesian_velocity'):
                a, b = message.twist.linear, message.twist.angular
                entry['values'].append([a.x, a.y, a.z, b.x, b.y, b.z])
            elif topic.endswith('goal'):
                entry['values'].append([message.goal.fingers.finger1, message.goal.fingers.finger2])
            elif topic.endswith('image_raw'):
                pixels = np.frombuffer(message.data, dtype=np.uint8).reshape(message.height, message.width, 3)
                entry['values'].append(pixels if message.encoding == 'rgb8' else pixels[..., ::-1])
    return {k: {'times': np.array(v['times']), 'values': v['values']} for k, v in found.items()}
