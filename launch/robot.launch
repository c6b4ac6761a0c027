<launch>
  <!-- The robot's computer in the lab: the arm's driver (or the simulator), the recorder, the
       command guard that the operator's laptop sends through, and optionally capture_all.sh.
       The ROS master runs here. Set ROS_IP (or ROS_HOSTNAME) first: docs/lab-setup.md.
         roslaunch lfd_actions robot.launch operator:=laptop.lab arm_launch:=$(rospack find jaco_driver)/launch/mico_arm.launch
         roslaunch lfd_actions robot.launch sim:=true operator:=10.0.0.2
       The laptop then runs operator.launch robot:=THIS_COMPUTER. -->
  <arg name="sim" default="false" doc="start the simulated arm (sim.launch) instead of the real driver"/>
  <arg name="driver" default="jaco" doc="arm driver generation: jaco (2016 lab driver) or kinova (kinova-ros)"/>
  <arg name="arm_launch" default=""
       doc="without sim: the real driver's launch file, included here; empty: the driver is started on its own"/>
  <arg name="operator" default=""
       doc="the operator's laptop, address or name: lab_check says whether it resolves here and its nodes answer; empty: no check"/>
  <arg name="publish_clock" default="false" doc="with sim: simulated time (/clock), for soak runs"/>
  <arg name="real_time_factor" default="1.0" doc="with sim and publish_clock: simulated seconds per wall second (0: as fast as possible)"/>
  <arg name="dataset" default="" doc="the recorder's dataset file; empty: $ROS_HOME/lfd_actions/demonstrations.csv"/>
  <arg name="min_samples" default="20" doc="a recording with fewer samples is refused"/>
  <arg name="save_bags" default="false" doc="also save each demonstration as its own bag"/>
  <arg name="keyboard" default="false" doc="the recorder prompts in this terminal (the robot's computer rarely has someone at it)"/>
  <arg name="guard" default="true" doc="start command_guard (the operator's teleop sends through it: operator.launch remote:=true)"/>
  <arg name="max_age" default="0.2" doc="command_guard: s, older commands and requests are refused"/>
  <arg name="check_stamps" default="true" doc="command_guard: judge by stamps (needs the two clocks synchronised: chrony)"/>
  <arg name="capture" default="false" doc="also record every arm (and, without sim, camera) topic with capture_all.sh"/>
  <arg name="capture_dir" default="$(env HOME)/.ros/lfd_actions/captures" doc="where capture_all.sh writes its bags"/>
  <arg name="min_space" default="1G" doc="capture_all.sh stops (cleanly) when less than this is free on its disk"/>

  <include if="$(arg sim)" file="$(find lfd_actions)/launch/sim.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="publish_clock" value="$(arg publish_clock)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
  </include>
  <include if="$(eval not sim and arm_launch != '')" file="$(arg arm_launch)"/>

  <include file="$(find lfd_actions)/launch/record.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="dataset" value="$(arg dataset)"/>
    <arg name="min_samples" value="$(arg min_samples)"/>
    <arg name="save_bags" value="$(arg save_bags)"/>
    <arg name="keyboard" value="$(arg keyboard)"/>
    <arg name="joy" value="false"/>
  </include>

  <include if="$(arg guard)" file="$(find lfd_actions)/launch/command_guard.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="max_age" value="$(arg max_age)"/>
    <arg name="check_stamps" value="$(arg check_stamps)"/>
  </include>

  <!-- The simulator has no camera: record the arm's topics only. -->
  <group if="$(arg capture)">
    <node if="$(arg sim)" pkg="lfd_actions" type="capture_all.sh" name="capture_all" output="screen"
          args="--driver $(arg driver) --no-camera --min-space $(arg min_space) -o $(arg capture_dir)"/>
    <node unless="$(arg sim)" pkg="lfd_actions" type="capture_all.sh" name="capture_all" output="screen"
          args="--driver $(arg driver) --min-space $(arg min_space) -o $(arg capture_dir)"/>
  </group>

  <!-- Live recognition runs on the operator's laptop (operator.launch live:=true), beside the
       classifier whose dataset it reads. -->

  <node if="$(eval operator != '')" pkg="lfd_actions" type="lab_check" name="lab_check_robot" output="screen">
    <param name="peer" value="$(arg operator)"/>
  </node>
</launch>
