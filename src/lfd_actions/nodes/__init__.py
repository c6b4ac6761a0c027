"""ROS node adapters: parameters, topics and services around the pure core."""
