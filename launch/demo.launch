<launch>
  <!-- The whole system on the simulator: the arm, the ClassifyAction service
       and the scripted demonstrator performing primitives; with report:=true
       a client classifies each one and teaches one correction (make demo).
         roslaunch lfd_actions demo.launch dataset:=$HOME/demo.csv performed:=$HOME/performed.csv gui:=true
       Give dataset a copy of data/default_demonstrations.csv to see it grow;
       empty uses the embedded dataset read-only (corrections are refused). -->
  <arg name="dataset" default="" doc="the classifier's dataset file (a copy: confirmed demonstrations are appended)"/>
  <arg name="performed" default="$(env HOME)/.ros/lfd_actions/demo_performed.csv"
       doc="dataset file the demonstrator appends what it performed to"/>
  <arg name="count" default="2" doc="demonstrations of each primitive (or chains)"/>
  <arg name="primitives" default="lift,push,sweep,grasp" doc="comma-separated primitives to demonstrate"/>
  <arg name="chain" default="false" doc="perform the primitives one after another as one demonstration"/>
  <arg name="seed" default="7" doc="seeds the demonstrations (the default dataset used 2016)"/>
  <arg name="driver" default="jaco" doc="jaco (2016 lab driver) or kinova"/>
  <arg name="gui" default="false" doc="show the PyBullet window"/>
  <arg name="rviz" default="false" doc="show the arm in RViz"/>
  <arg name="real_time_factor" default="4.0" doc="simulated seconds per wall second"/>
  <arg name="report" default="false" doc="classify each demonstration and print the table (make demo)"/>
  <arg name="status_file" default="" doc="with report: where the report writes ok or why it failed"/>
  <arg name="live" default="false" doc="also name the primitive in progress live (recognize_live) on the classifier's dataset"/>
  <arg name="perform" default="true" doc="also start perform_action (make demo ends with it)"/>
  <arg name="end_with_demonstrator" default="$(eval not report)"
       doc="end the launch when the demonstrator is done (false when a client outside the launch, as make demo's, still needs the classifier)"/>

  <include file="$(find lfd_actions)/launch/sim.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="publish_clock" value="true"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="robot_state_publisher" value="$(arg rviz)"/>
  </include>

  <include file="$(find lfd_actions)/launch/classifier.launch">
    <arg name="dataset" value="$(arg dataset)"/>
    <arg name="required" value="true"/>
  </include>

  <include if="$(arg live)" file="$(find lfd_actions)/launch/recognize_live.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="dataset" value="$(arg dataset)"/>
  </include>

  <node name="demonstrator" pkg="lfd_actions" type="demonstrate" output="log"
        required="$(arg end_with_demonstrator)">
    <param name="driver" value="$(arg driver)"/>
    <param name="output" value="$(arg performed)"/>
    <param name="overwrite" value="true"/>
    <param name="count" value="$(arg count)"/>
    <param name="primitives" value="$(arg primitives)"/>
    <param name="chain" value="$(arg chain)"/>
    <param name="seed" value="$(arg seed)"/>
  </node>

  <!-- What was demonstrated, performed back: rosrun lfd_actions perform lift push sweep grasp -->
  <node if="$(arg perform)" name="perform_action" pkg="lfd_actions" type="perform_action" output="log">
    <param name="driver" value="$(arg driver)"/>
  </node>

  <node if="$(arg report)" name="demo_report" pkg="lfd_actions" type="demo_report" output="screen"
        required="true">
    <param name="performed" value="$(arg performed)"/>
    <param name="dataset" value="$(arg dataset)"/>
    <param name="expected" value="$(eval 4 * int(count))"/>
    <param name="status_file" value="$(arg status_file)"/>
  </node>
</launch>
