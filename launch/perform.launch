<launch>
  <!-- The perform_action server: learned primitives performed from wherever the arm is.
         roslaunch lfd_actions perform.launch sim:=true           the simulated arm too
         roslaunch lfd_actions perform.launch dataset:=$HOME/lab.csv driver:=kinova
       then: rosrun lfd_actions perform lift push sweep grasp -->
  <arg name="sim" default="false" doc="also start the simulated arm (sim.launch)"/>
  <arg name="dataset" default="" doc="dataset file of the demonstrations to perform; empty: the embedded default"/>
  <arg name="driver" default="jaco" doc="jaco (2016 lab driver) or kinova (kinova-ros noetic)"/>
  <arg name="arm" default="" doc="the driver node's namespace; empty: /mico_arm_driver or /m1n6s200_driver"/>
  <arg name="mode" default="nearest" doc="which demonstrations: nearest (start nearest the arm's pose) or all"/>
  <arg name="max_linear_speed" default="0.2" doc="tool speed limit, m/s (at most the teleop's 0.6)"/>
  <arg name="max_angular_speed" default="0.6" doc="tool turn rate limit, rad/s (at most the teleop's 0.6)"/>
  <arg name="max_reposition" default="0.4" doc="m the hand may first move to a start from which a primitive fits; 0: never"/>
  <arg name="classifier" default="$(arg sim)" doc="also start classify_action to name what was performed"/>
  <arg name="classifier_dataset" default="" doc="the classifier's dataset (read-only here); empty: the embedded default"/>
  <arg name="gui" default="false" doc="with sim: open the PyBullet window"/>
  <arg name="rviz" default="false" doc="with sim: open RViz"/>
  <arg name="real_time_factor" default="1.0" doc="with sim: simulated seconds per wall second"/>
  <arg name="publish_clock" default="false" doc="with sim: run everything on simulated time"/>

  <include if="$(arg sim)" file="$(find lfd_actions)/launch/sim.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="publish_clock" value="$(arg publish_clock)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>

  <include if="$(arg classifier)" file="$(find lfd_actions)/launch/classifier.launch">
    <arg name="dataset" value="$(arg classifier_dataset)"/>
    <arg name="supervised" value="false"/>
  </include>

  <node name="perform_action" pkg="lfd_actions" type="perform_action" output="screen">
    <param name="driver" value="$(arg driver)"/>
    <param name="arm" value="$(arg arm)"/>
    <param name="dataset" value="$(arg dataset)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="max_linear_speed" value="$(arg max_linear_speed)"/>
    <param name="max_angular_speed" value="$(arg max_angular_speed)"/>
    <param name="max_reposition" value="$(arg max_reposition)"/>
  </node>
</launch>
