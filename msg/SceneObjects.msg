# The simulated scene's objects (blocks, bowl, cup, spheres), in the arm's base frame.
Header header                        # frame_id: the arm's base frame (mico_link_base)
string[] names                       # block_1, ..., bowl, cup, sphere_1, ...
geometry_msgs/Pose[] poses           # each object's pose (m, quaternion)
geometry_msgs/Twist[] twists         # each object's velocity (m/s, rad/s)
bool[] held                          # the hand grasps it
