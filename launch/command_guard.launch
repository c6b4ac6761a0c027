<launch>
  <!-- The robot side of a remote operator: command_guard passes on to the arm driver only
       fresh velocity commands, finger goals and home requests (README: Teleoperation, Faults).
       Start it on the robot's computer; start teleop.launch on the operator's with remote:=true.
         roslaunch lfd_actions command_guard.launch driver:=kinova -->
  <arg name="driver" default="jaco" doc="arm driver generation: jaco (2016 lab driver) or kinova (kinova-ros)"/>
  <arg name="prefix" default="" doc="the driver's namespace; empty: mico_arm_driver (jaco), m1n6s200_driver (kinova)"/>
  <arg name="max_age" default="0.2" doc="s: older (or further in the future) commands and requests are refused"/>
  <arg name="check_stamps" default="true" doc="judge by the sender's stamps (needs the two clocks synchronised)"/>

  <node pkg="lfd_actions" type="command_guard" name="command_guard" output="screen">
    <param name="driver" value="$(arg driver)"/>
    <param name="prefix" value="$(arg prefix)"/>
    <param name="max_age" value="$(arg max_age)"/>
    <param name="check_stamps" value="$(arg check_stamps)"/>
  </node>
</launch>
