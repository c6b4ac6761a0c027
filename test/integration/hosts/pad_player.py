#!/usr/bin/env python3
"""The operator's pad, played from a test: sensor_msgs/Joy on ``joy`` at 20 Hz.

Reads commands on stdin, one per line, and answers ``ok`` on stdout:
``axis INDEX VALUE`` sets an axis, ``button INDEX 0|1`` a button,
``neutral`` centres everything (triggers at rest), ``quit`` ends. Prints
``ready`` once the teleop has subscribed. The wired Xbox layout
(config/xbox360.config.yaml): 8 axes, 11 buttons, triggers 2 and 5 rest at +1.
"""
import sys
import threading

import rospy
from sensor_msgs.msg import Joy

AXES, BUTTONS, TRIGGERS = 8, 11, (2, 5)
RATE = 20.0  # Hz: joy_node's autorepeat in teleop.launch


def neutral():
    axes = [0.0] * AXES
    for trigger in TRIGGERS:
        axes[trigger] = 1.0
    return axes, [0] * BUTTONS


def main():
    rospy.init_node('pad_player', disable_signals=True)
    publisher = rospy.Publisher('joy', Joy, queue_size=1)
    lock = threading.Lock()
    state = {'pad': neutral()}

    def publish(_event):
        with lock:
            axes, buttons = state['pad']
            message = Joy(axes=list(axes), buttons=list(buttons))
        message.header.stamp = rospy.Time.now()
        publisher.publish(message)

    rospy.Timer(rospy.Duration(1.0 / RATE), publish)
    while publisher.get_num_connections() == 0 and not rospy.is_shutdown():
        rospy.sleep(0.05)
    print('ready', flush=True)
    for line in sys.stdin:
        words = line.split()
        if not words:
            continue
        with lock:
            axes, buttons = state['pad']
            axes, buttons = list(axes), list(buttons)
            if words[0] == 'axis':
                axes[int(words[1])] = float(words[2])
            elif words[0] == 'button':
                buttons[int(words[1])] = int(float(words[2]))
            elif words[0] == 'neutral':
                axes, buttons = neutral()
            state['pad'] = axes, buttons
        print('ok', flush=True)
        if words[0] == 'quit':
            break
    rospy.signal_shutdown('done')


if __name__ == '__main__':
    main()
