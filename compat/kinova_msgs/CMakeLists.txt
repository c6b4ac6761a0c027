cmake_minimum_required(VERSION 3.0.2)
project(kinova_msgs)

find_package(catkin REQUIRED COMPONENTS actionlib_msgs message_generation std_msgs)

add_message_files(FILES
  FingerPosition.msg
  JointAngles.msg
  PoseVelocity.msg
)
add_service_files(FILES HomeArm.srv)
add_action_files(FILES SetFingersPosition.action)
generate_messages(DEPENDENCIES actionlib_msgs std_msgs)

catkin_package(CATKIN_DEPENDS actionlib_msgs message_runtime std_msgs)
