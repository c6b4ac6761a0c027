<launch>
  <!-- The Xbox pad drives the MICO arm: a joystick driver publishes joy,
       xbox_teleop turns it into the arm driver's commands (docs/teleop.md). -->
  <arg name="joy_config" default="xbox360"
       doc="controller layout config/JOY_CONFIG.config.yaml: xbox360 (wired) or xbox360_wireless"/>
  <arg name="config_filepath" default="$(find lfd_actions)/config/$(arg joy_config).config.yaml"
       doc="the layout file itself (overrides joy_config)"/>
  <arg name="driver" default="jaco" doc="arm driver generation: jaco (2016 lab driver) or kinova (kinova-ros)"/>
  <arg name="prefix" default="" doc="the driver's namespace; empty: mico_arm_driver (jaco), m1n6s200_driver (kinova)"/>
  <arg name="rate" default="0" doc="command rate in Hz; 0: the driver's (40 jaco, 100 kinova)"/>
  <arg name="scale" default="0.6" doc="speed of a fully deflected stick, m/s or rad/s"/>
  <arg name="start_joy" default="true" doc="start a joystick driver (false: joy comes from elsewhere)"/>
  <arg name="joy_package" default="lfd_actions"
       doc="whose joy_node reads the pad: lfd_actions (ours, always there) or joy (the ROS joy package, where installed)"/>
  <arg name="joy_dev" default="/dev/input/js0" doc="the joystick device"/>
  <arg name="remote" default="false"
       doc="the operator's computer is not the robot's: send through command_guard there (command_guard.launch)"/>
  <arg name="guard" default="command_guard" doc="the command_guard node's name (with remote:=true)"/>
  <arg name="assist" default="none" doc="assistance: none, or blend (towards the scene's most likely goal; docs/assist.md)"/>

  <node if="$(arg start_joy)" pkg="$(arg joy_package)" type="joy_node" name="joy_node">
    <param name="dev" value="$(arg joy_dev)"/>
    <param name="deadzone" value="0.05"/>
    <!-- The teleop stops the arm after 0.25 s without a Joy message: repeat while held. -->
    <param name="autorepeat_rate" value="20.0"/>
  </node>

  <node pkg="lfd_actions" type="xbox_teleop" name="xbox_teleop" output="screen">
    <rosparam command="load" file="$(arg config_filepath)"/>
    <param name="driver" value="$(arg driver)"/>
    <param name="prefix" value="$(arg prefix)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="scale" value="$(arg scale)"/>
    <param if="$(arg remote)" name="guard" value="$(arg guard)"/>
    <param name="assist" value="$(arg assist)"/>
  </node>
</launch>
