"""pad: plays the pad from a terminal, for a session without one (docs/teleop.md).

``rosrun lfd_actions pad linear_z:3`` holds what makes the teleop lift (LT on
the wired Xbox layout) for 3 s; ``pad fingers_open:2 fingers_close:0.5``
opens the hand and closes it 2 s later. Each step names the teleop's
targets, so the same words work with every layout (``--layout``). It
publishes ``joy`` (sensor_msgs/Joy) at ``--rate`` as the joy driver's
autorepeat does, then the pad at rest, and ends.

It plays only once every node the master lists as subscribed to ``joy`` is
connected to it, however long that takes on a busy machine (up to
``--wait``); ``rostopic pub`` waits at most 5 s and then publishes into
nothing. Exit status 0 when played, 1 when nobody listened, 2 for a bad step.
"""
from __future__ import annotations

import argparse
import sys
import time
from typing import List, Optional

import rosgraph
import rospy
from sensor_msgs.msg import Joy

from lfd_actions.nodes.study_messages import config_dir
from lfd_actions.study.pad import PadPlayer, pad_readings, parse_step
from lfd_actions.teleop.joy_layout import layout_path, load_layout

SAY_WAITING_AFTER = 5.0  # s
REST_AFTER = 0.25        # s of the pad at rest at the end: the teleop sees the release


def _arguments(argv: List[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='pad', description='Play the pad: publish Joy that makes xbox_teleop do each STEP in turn.',
        epilog='STEP is TARGET[=FRACTION][,TARGET...]:SECONDS or rest:SECONDS. Motion targets '
               '(linear_x, linear_y, linear_z, angular_x, angular_y, angular_z) run at FRACTION of '
               'full speed, -1 to 1 (default 1); fingers_open, fingers_close, fingers_step_open, '
               'fingers_step_close, home, next_mode and assist_toggle are pressed. Examples: '
               'linear_z:3 (up for 3 s), linear_z=-1:3 (down), linear_x=0.5,linear_z=0.5:2, '
               'fingers_open:2 fingers_close:0.5.')
    parser.add_argument('steps', nargs='+', metavar='STEP')
    parser.add_argument('--layout', default='xbox360',
                        help='the teleop\'s layout, config/NAME.config.yaml (default xbox360)')
    parser.add_argument('--deadzone', type=float, default=0.2, help='the teleop\'s ~deadzone (default 0.2)')
    parser.add_argument('--rate', type=float, default=20.0, help='Joy messages per second (default 20)')
    parser.add_argument('--wait', type=float, default=60.0,
                        help='seconds to wait for the teleop to listen (default 60)')
    parser.add_argument('--topic', default='joy', help='the Joy topic (default joy)')
    args = parser.parse_args(argv)
    if not 1.0 <= args.rate <= 100.0:
        parser.error(f'--rate {args.rate:g}: from 1 to 100 Hz')
    if not 0.0 <= args.deadzone < 1.0:
        parser.error(f'--deadzone {args.deadzone:g}: from 0 to under 1')
    try:
        layout = load_layout(layout_path(config_dir(), args.layout))
        player = PadPlayer(layout, args.deadzone)
        steps = [parse_step(word) for word in args.steps]
        # a layout with control modes is played in the mode the teleop starts in
        args.readings = pad_readings(player, steps, args.rate, layout.modes[0] if layout.modes else '')
        args.rest = player.rest()
    except ValueError as error:
        parser.error(str(error))
    return args


def _everyone_listens(master: rosgraph.Master, publisher: rospy.Publisher) -> bool:
    _, subscribers, _ = master.getSystemState()
    nodes = [node for topic, names in subscribers if topic == publisher.resolved_name
             for node in names if node != rospy.get_name()]
    return bool(nodes) and publisher.get_num_connections() >= len(nodes)


def main(argv: Optional[List[str]] = None) -> int:
    args = _arguments(rospy.myargv(sys.argv if argv is None else argv)[1:])
    rospy.init_node('pad', anonymous=True, disable_signals=True)
    publisher = rospy.Publisher(args.topic, Joy, queue_size=10)
    master = rosgraph.Master(rospy.get_name())
    started, said = time.monotonic(), False
    while not _everyone_listens(master, publisher):
        waited = time.monotonic() - started
        if waited > args.wait:
            print(f'pad: nobody listened on {publisher.resolved_name} within {args.wait:g} s: start '
                  'the teleop (roslaunch lfd_actions teleop.launch start_joy:=false)', file=sys.stderr)
            return 1
        if waited > SAY_WAITING_AFTER and not said:
            print(f'pad: waiting for the teleop to listen on {publisher.resolved_name}', flush=True)
            said = True
        time.sleep(0.05)
    rate = rospy.Rate(args.rate)
    for axes, buttons in args.readings + [args.rest] * max(1, int(round(REST_AFTER * args.rate))):
        message = Joy(axes=list(axes), buttons=list(buttons))
        message.header.stamp = rospy.Time.now()
        publisher.publish(message)
        rate.sleep()
    rospy.signal_shutdown('played')
    return 0
