# What became of one step of a task's program (lfd_actions/PerformTask).
string label                  # the primitive whose shape the step took
string frame                  # base, or the object its goal was relative to
bool success
string message                # "performed (... mm from its goal)", or why not
float64 seconds               # its motion and fingers
float64 error                 # m from its goal at its end
geometry_msgs/Pose goal       # where the goal was, in the arm's base frame
