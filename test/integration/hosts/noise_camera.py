#!/usr/bin/env python3
"""A camera that fills a disk fast: ``noise_camera.py BYTES RATE`` publishes
sensor_msgs/Image of random pixels (which lz4 cannot shrink), BYTES each,
RATE times a second, on ``xtion_camera/rgb/image_raw``."""
import os
import sys

import rospy
from sensor_msgs.msg import Image


def main():
    size, rate = int(sys.argv[1]), float(sys.argv[2])
    rospy.init_node('noise_camera')
    publisher = rospy.Publisher('xtion_camera/rgb/image_raw', Image, queue_size=5)
    width = size // 3
    pace = rospy.Rate(rate)
    while not rospy.is_shutdown():
        image = Image(height=1, width=width, encoding='rgb8', step=3 * width,
                      data=os.urandom(3 * width))
        image.header.stamp = rospy.Time.now()
        publisher.publish(image)
        try:
            pace.sleep()
        except rospy.ROSInterruptException:
            break


if __name__ == '__main__':
    main()
