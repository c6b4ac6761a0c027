# One sample of a demonstration: the arm's joint state and its tool pose,
# paired by approximate time.
time stamp
float64[] position      # rad (fingers: rad), one per Demonstration.joint_names
float64[] velocity      # rad/s
float64[] effort        # Nm as the driver reports it (not used for classifying)
geometry_msgs/Pose tool_pose   # metres and unit quaternion, frame Demonstration.header.frame_id
