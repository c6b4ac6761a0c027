<launch>
  <!-- The simulated MICO with its driver's interface, robot_state_publisher
       for TF and, if asked, RViz and the PyBullet window.
         roslaunch lfd_actions sim.launch                  headless, 2016 driver
         roslaunch lfd_actions sim.launch gui:=true rviz:=true driver:=kinova -->
  <arg name="driver" default="jaco" doc="jaco (2016 lab driver) or kinova (kinova-ros noetic)"/>
  <arg name="gui" default="false" doc="open the PyBullet window"/>
  <arg name="rviz" default="false" doc="open RViz on config/rviz/DRIVER.rviz (the arm, its tool pose and the scene)"/>
  <arg name="publish_clock" default="false" doc="publish /clock and run everything on simulated time"/>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second (0: as fast as possible)"/>
  <arg name="seed" default="0"/>
  <arg name="robot_state_publisher" default="true" doc="publish TF for every link"/>
  <arg name="node_name" default="$(eval 'mico_arm_driver' if driver == 'jaco' else 'm1n6s200_driver')"/>
  <arg name="urdf" default="$(eval 'mico.urdf' if driver == 'jaco' else 'm1n6s200.urdf')"/>

  <param name="use_sim_time" value="$(arg publish_clock)"/>
  <param name="robot_description" textfile="$(find lfd_actions)/urdf/$(arg urdf)"/>

  <node name="$(arg node_name)" pkg="lfd_actions" type="mico_sim" output="screen" required="true">
    <param name="driver" value="$(arg driver)"/>
    <param name="gui" value="$(arg gui)"/>
    <param name="publish_clock" value="$(arg publish_clock)"/>
    <param name="real_time_factor" value="$(arg real_time_factor)"/>
    <param name="seed" value="$(arg seed)"/>
    <!-- As the drivers' own launch files do: the 2016 lab's remaps the joint states to
         /joint_states; Kinova's kinova_robot.launch leaves them on out/joint_state. -->
    <remap if="$(eval driver == 'jaco')" from="$(arg node_name)/out/joint_state" to="joint_states"/>
  </node>

  <node if="$(arg robot_state_publisher)" name="robot_state_publisher" pkg="robot_state_publisher"
        type="robot_state_publisher">
    <remap if="$(eval driver == 'kinova')" from="joint_states" to="$(arg node_name)/out/joint_state"/>
  </node>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(find lfd_actions)/config/rviz/$(arg driver).rviz"/>
</launch>
