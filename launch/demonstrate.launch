<launch>
  <!-- Scripted demonstrations on the simulator, on simulated time, faster than real time.
         roslaunch lfd_actions demonstrate.launch output:=$PWD/demos.csv count:=5
         roslaunch lfd_actions demonstrate.launch output:=$PWD/chains.csv primitives:=grasp,lift,sweep,push chain:=true
       It ends when the demonstrator is done. -->
  <arg name="output" default="" doc="dataset file to append to (absolute path)"/>
  <arg name="overwrite" default="false" doc="start the file afresh"/>
  <arg name="primitives" default="lift,push,sweep,grasp"/>
  <arg name="count" default="10" doc="demonstrations of each primitive (or chains)"/>
  <arg name="chain" default="false"/>
  <arg name="pauses" default="true"/>
  <arg name="seed" default="0"/>
  <arg name="driver" default="jaco"/>
  <arg name="real_time_factor" default="8.0" doc="simulated seconds per wall second"/>
  <arg name="gui" default="false"/>

  <include file="$(find lfd_actions)/launch/sim.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="publish_clock" value="true"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="robot_state_publisher" value="false"/>
  </include>

  <node name="demonstrator" pkg="lfd_actions" type="demonstrate" output="screen" required="true">
    <param name="driver" value="$(arg driver)"/>
    <param name="output" value="$(arg output)"/>
    <param name="overwrite" value="$(arg overwrite)"/>
    <param name="primitives" value="$(arg primitives)"/>
    <param name="count" value="$(arg count)"/>
    <param name="chain" value="$(arg chain)"/>
    <param name="pauses" value="$(arg pauses)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>
</launch>
