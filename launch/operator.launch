<launch>
  <!-- The operator's laptop in the lab: the pad (joystick driver and xbox_teleop, sending through
       the robot's command_guard), the ClassifyAction service, live recognition and RViz optional.
       The ROS master runs on the robot's computer: set ROS_MASTER_URI to it and ROS_IP (or
       ROS_HOSTNAME) to this laptop's address first (docs/lab-setup.md); otherwise roslaunch
       starts a master of its own here, and nothing reaches the arm.
         export ROS_MASTER_URI=http://10.0.0.1:11311 ROS_IP=10.0.0.2
         roslaunch lfd_actions operator.launch robot:=10.0.0.1 dataset:=$HOME/lab.csv rviz:=true
       The robot's computer runs robot.launch operator:=THIS_LAPTOP. -->
  <arg name="robot" default=""
       doc="the robot's computer, address or name: lab_check says whether ROS_MASTER_URI points at it, it resolves and its nodes answer; empty: no check"/>
  <arg name="driver" default="jaco" doc="arm driver generation: jaco (2016 lab driver) or kinova (kinova-ros)"/>
  <arg name="remote" default="true" doc="send through command_guard on the robot's computer (robot.launch starts it)"/>
  <arg name="joy" default="true" doc="start the joystick driver (false: joy comes from elsewhere)"/>
  <arg name="joy_config" default="xbox360" doc="controller layout: xbox360 (wired) or xbox360_wireless"/>
  <arg name="joy_dev" default="/dev/input/js0" doc="the joystick device"/>
  <arg name="joy_package" default="lfd_actions" doc="whose joy_node reads the pad: lfd_actions or joy"/>
  <arg name="classifier" default="true" doc="start the ClassifyAction service (classifier.launch)"/>
  <arg name="dataset" default="" doc="the classifier's dataset (confirmations are appended); empty: the embedded default one, read-only"/>
  <arg name="classify_on_arrival" default="false" doc="the classifier classifies each finished demonstration at once"/>
  <arg name="rviz" default="false" doc="show the arm in RViz (its TF comes from the robot's computer)"/>
  <arg name="live" default="false" doc="also name the primitive in progress live (recognize_live.launch), on the classifier's dataset: confirmations count at once"/>

  <include file="$(find lfd_actions)/launch/teleop.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="remote" value="$(arg remote)"/>
    <arg name="start_joy" value="$(arg joy)"/>
    <arg name="joy_config" value="$(arg joy_config)"/>
    <arg name="joy_dev" value="$(arg joy_dev)"/>
    <arg name="joy_package" value="$(arg joy_package)"/>
  </include>

  <include if="$(arg classifier)" file="$(find lfd_actions)/launch/classifier.launch">
    <arg name="dataset" value="$(arg dataset)"/>
    <arg name="classify_on_arrival" value="$(arg classify_on_arrival)"/>
  </include>

  <!-- Beside the classifier, since it reads the classifier's dataset file as it grows; it
       compares the driver's stamps with this laptop's clock, so the clocks must agree (chrony). -->
  <include if="$(arg live)" file="$(find lfd_actions)/launch/recognize_live.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="dataset" value="$(arg dataset)"/>
  </include>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find lfd_actions)/config/rviz/$(arg driver).rviz"/>

  <node if="$(eval robot != '')" pkg="lfd_actions" type="lab_check" name="lab_check_operator" output="screen">
    <param name="peer" value="$(arg robot)"/>
    <param name="master_on_peer" value="true"/>
  </node>
</launch>
