<?xml version="1.0"?>
<package format="2">
  <name>jaco_msgs</name>
  <version>0.1.0</version>
  <description>Stand-in for the 2016 lab driver's jaco_msgs: only the types lfd_actions uses, with fields identical to the real ones so that MD5 sums (and the wire format) match. Build it only where the real jaco_msgs is not installed.</description>
  <maintainer email="lfd-actions@example.org">lfd_actions maintainers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>actionlib_msgs</depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
