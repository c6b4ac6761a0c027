<launch>
  <!-- One trial of the controller study (docs/study.md): the task's scene in the
       simulator, the teleop with the layout under test, the operator, and the
       trial node that times it, appends its row to the trials file and ends
       the launch.
         roslaunch lfd_actions study.launch task:=place_in_bowl controller:=xbox360 participant:=P01 trials:=$PWD/trials.csv
         roslaunch lfd_actions study.launch task:=stack_three controller:=kinova_joystick participant:=S1 trials:=$PWD/t.csv operator:=scripted seed:=3
         roslaunch lfd_actions study.launch task:=place_in_bowl controller:=xbox360 participant:=U07 trials:=$PWD/t.csv operator:=simulated_user user:=7 assist:=blend
       A task taught by demonstration (docs/tasks.md): record a trial, learn its program, let the robot do it
         roslaunch lfd_actions study.launch task:=place_in_bowl controller:=xbox360 participant:=S1 trials:=$PWD/t.csv operator:=scripted record:=$PWD/demos.csv
         (then learn_task writes the program place.yaml from demos.csv, docs/tasks.md)
         roslaunch lfd_actions study.launch task:=place_in_bowl controller:=xbox360 participant:=R1 trials:=$PWD/t.csv operator:=program program:=$PWD/place.yaml spread:=0.06 seed:=7 -->
  <arg name="task" default="" doc="place_in_bowl, stack_three or pour"/>
  <arg name="controller" default="" doc="the layout under test, config/CONTROLLER.config.yaml: xbox360, kinova_joystick, ..."/>
  <arg name="participant" default="" doc="the participant's ID (never a name)"/>
  <arg name="trials" default="" doc="the trials file (CSV) the row is appended to"/>
  <arg name="operator" default="pad" doc="pad (a person at the Xbox pad), scripted (plays the pad), simulated_user (an unpractised player, user:=N), none, or program (the robot performs program)"/>
  <arg name="user" default="0" doc="operator:=simulated_user: which simulated user (its seed)"/>
  <arg name="assist" default="none" doc="the teleop's assistance: none or blend (docs/assist.md)"/>
  <arg name="program" default="" doc="with operator:=program: the task's program (learn_task's YAML file)"/>
  <arg name="seed" default="0" doc="seeds where the scene's objects stand"/>
  <arg name="spread" default="0" doc="each object uniformly within this (m) of its place, 12 cm apart (drawn from seed); 0: the task's own scene"/>
  <arg name="record" default="" doc="record the trial into this dataset file (with its objects), labelled with the task when done"/>
  <arg name="time_limit" default="300" doc="a trial not done this long (s) after the first input fails"/>
  <arg name="driver" default="jaco" doc="jaco (2016 lab driver) or kinova (kinova-ros noetic)"/>
  <arg name="gui" default="false" doc="open the PyBullet window (a person needs to see the scene)"/>
  <arg name="rviz" default="false" doc="open RViz on config/rviz/DRIVER.rviz"/>
  <arg name="real_time_factor" default="1.0" doc="simulated seconds per wall second (0: as fast as possible, scripted or program only)"/>
  <arg name="joy_dev" default="/dev/input/js0" doc="the pad's device (operator:=pad)"/>
  <arg name="end" default="true" doc="end the launch when the trial is over (the rostest keeps it running)"/>
  <arg name="node_name" default="$(eval 'mico_arm_driver' if driver == 'jaco' else 'm1n6s200_driver')"/>

  <!-- The scene of the task, set on the simulator before it starts. -->
  <param name="$(arg node_name)/task" type="str" value="$(arg task)"/>
  <param name="$(arg node_name)/spread" type="double" value="$(arg spread)"/>
  <include file="$(find lfd_actions)/launch/sim.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="publish_clock" value="true"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="seed" value="$(arg seed)"/>
  </include>

  <node if="$(eval operator == 'pad')" pkg="lfd_actions" type="joy_node" name="joy_node">
    <param name="dev" value="$(arg joy_dev)"/>
    <param name="deadzone" value="0.05"/>
    <param name="autorepeat_rate" value="20.0"/>
  </node>

  <node pkg="lfd_actions" type="xbox_teleop" name="xbox_teleop" output="screen" required="true">
    <param name="layout" value="$(arg controller)"/>
    <param name="driver" value="$(arg driver)"/>
    <param name="assist" value="$(arg assist)"/>
  </node>

  <node if="$(eval operator in ('scripted', 'simulated_user'))" pkg="lfd_actions" type="scripted_operator"
        name="scripted_operator" output="screen">
    <param name="task" value="$(arg task)"/>
    <param name="layout" value="$(arg controller)"/>
    <param name="driver" value="$(arg driver)"/>
    <param name="model" value="$(arg operator)"/>
    <param name="user" value="$(arg user)"/>
  </node>

  <node if="$(eval operator == 'program')" pkg="lfd_actions" type="perform_action" name="perform_action"
        output="screen">
    <param name="driver" value="$(arg driver)"/>
    <param name="classify" value="false"/>
  </node>

  <node if="$(eval record != '')" pkg="lfd_actions" type="record_demonstration" name="record_demonstration"
        output="screen">
    <param name="driver" value="$(arg driver)"/>
    <param name="dataset" type="str" value="$(arg record)"/>
    <param name="scene_objects" value="true"/>
    <param name="keyboard" value="false"/>
  </node>

  <node pkg="lfd_actions" type="study_trial" name="study_trial" output="screen" required="$(arg end)">
    <param name="task" value="$(arg task)"/>
    <param name="controller" value="$(arg controller)"/>
    <param name="participant" type="str" value="$(arg participant)"/>
    <param name="trials" type="str" value="$(arg trials)"/>
    <param name="operator" value="$(arg operator)"/>
    <param name="program" type="str" value="$(arg program)"/>
    <param name="record" value="$(eval record != '')"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="time_limit" value="$(arg time_limit)"/>
    <param name="driver" value="$(arg driver)"/>
    <param name="assist" value="$(arg assist)"/>
  </node>
</launch>
