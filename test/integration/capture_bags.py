"""Bags with capture_all.sh's topics, written with the rosbag API (the simulator has no camera).

``write_capture(path, ...)`` writes what a capture of the 2016 driver holds:
joint states and the tool pose at 40 Hz (stamped a little before the bag
received them, the pose 1 ms after the joints), finger positions and
efforts, the driver's velocity commands and one finger goal, and an RGB
camera at 15 Hz; ``read_capture`` reads the raw values back for checks.
"""
import bisect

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


def expected_capture(path, fps=40, hold=0.25, slop=0.01):
    """What export_dataset must make of a jaco capture, worked out from its messages one frame at a time.

    Samples: each joint state with a tool pose stamped within ``slop`` of it
    (the nearest), timed by when the bag received the joint state; frames
    from the later of the first sample and the first image, each holding
    the newest sample (and image) at or before it; the action: the velocity
    command in force (``hold``) and the last finger goal (counts * 0.7 / 5000).
    Returns sample_index, state, action, images (or None) per frame.
    """
    import rosbag
    found = {}
    with rosbag.Bag(path) as bag:
        for topic, message, when in bag.read_messages():
            found.setdefault(topic.strip('/').split('/')[-1], []).append((when.to_sec(), message))
    poses = found['tool_position']
    stamps = np.array([m.header.stamp.to_sec() for _, m in poses])
    samples = []
    for when, joint in found['joint_states']:
        gaps = np.abs(stamps - joint.header.stamp.to_sec())
        if gaps.min() <= slop + 1e-12 and (not samples or when > samples[-1][0]):
            p = poses[int(np.argmin(gaps))][1].pose
            samples.append((when, list(joint.position) + [p.position.x, p.position.y, p.position.z,
                                                          p.orientation.x, p.orientation.y, p.orientation.z,
                                                          p.orientation.w]))
    times = [t for t, _ in samples]
    images = found.get('image_raw', [])
    start = max(times[0], images[0][0]) if images else times[0]
    twists = [(t, m.twist) for t, m in found.get('cartesian_velocity', [])]
    goals = [(t, m.goal.fingers) for t, m in found.get('goal', [])]
    index, state, action, shown = [], [], [], []
    k = 0
    while start + k / fps <= times[-1] + 1e-6 / fps:
        at = start + k / fps
        j = bisect.bisect_right(times, at + 1e-9) - 1
        values = np.array(samples[j][1])
        act = np.zeros(8)
        before = [(t, w) for t, w in twists if t <= at + 1e-9]
        if before and at - before[-1][0] <= hold + 1e-9:
            w = before[-1][1]
            act[:6] = [w.linear.x, w.linear.y, w.linear.z, w.angular.x, w.angular.y, w.angular.z]
        act[6:] = values[6:8]
        given = [f for t, f in goals if t <= at + 1e-9]
        if given:
            act[6:] = [given[-1].finger1 * 0.7 / 5000, given[-1].finger2 * 0.7 / 5000]
        if images:
            m = [msg for t, msg in images if t <= at + 1e-9][-1]
            pixels = np.frombuffer(m.data, dtype=np.uint8).reshape(m.height, m.width, 3)
            shown.append(pixels if m.encoding == 'rgb8' else pixels[..., ::-1])
        index.append(j)
        state.append(values)
        action.append(act)
        k += 1
    return np.array(index), np.array(state), np.array(action), (np.array(shown) if images else None)
