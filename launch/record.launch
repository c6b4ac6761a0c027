<launch>
  <!-- Record labelled demonstrations: the pad drives the arm, the recorder saves them.
         roslaunch lfd_actions record.launch dataset:=$HOME/lab.csv              the lab's arm, a pad
         roslaunch lfd_actions record.launch sim:=true dataset:=/tmp/demos.csv   on a laptop
         roslaunch lfd_actions record.launch capture:=true classifier:=true button:=0
       Then: rosservice call /record_demonstration/start, .../stop, .../save "{label: lift}"
       (or Enter / q / the label in this terminal, or the button). See docs/recording.md. -->
  <arg name="sim" default="false" doc="also start the simulated arm (sim.launch)"/>
  <arg name="driver" default="jaco" doc="arm driver generation: jaco (2016 lab driver) or kinova (kinova-ros)"/>
  <arg name="dataset" default="" doc="dataset file demonstrations are appended to; empty: $ROS_HOME/lfd_actions/demonstrations.csv"/>
  <arg name="min_samples" default="20" doc="a recording with fewer samples is refused"/>
  <arg name="save_bags" default="false" doc="also save each demonstration as its own bag"/>
  <arg name="bag_directory" default="" doc="where those bags go; empty: DATASET_bags/ beside the dataset"/>
  <arg name="keyboard" default="true" doc="prompt in this terminal: Enter starts, q stops, then the label"/>
  <arg name="button" default="-1" doc="Joy button that starts and stops recording (0 A, 1 B, 2 X, 3 Y); -1: none"/>
  <arg name="joy" default="true" doc="start the joystick driver and xbox_teleop (teleop.launch); a missing pad is reported, not fatal"/>
  <arg name="joy_config" default="xbox360" doc="controller layout: xbox360 (wired) or xbox360_wireless"/>
  <arg name="joy_dev" default="/dev/input/js0" doc="the joystick device"/>
  <arg name="joy_package" default="lfd_actions" doc="whose joy_node reads the pad: lfd_actions or joy"/>
  <arg name="capture" default="false" doc="also record every arm (and, without sim, camera) topic with capture_all.sh"/>
  <arg name="capture_dir" default="$(env HOME)/.ros/lfd_actions/captures" doc="where capture_all.sh writes its bags"/>
  <arg name="classifier" default="false" doc="also start the ClassifyAction service (classifier.launch)"/>
  <arg name="classifier_dataset" default="" doc="its dataset; empty: the embedded default one, read-only"/>
  <arg name="classify_on_arrival" default="false" doc="the classifier classifies each finished demonstration at once"/>
  <arg name="live" default="false" doc="also name the primitive in progress live (recognize_live.launch), on the classifier's dataset"/>

  <include if="$(arg sim)" file="$(find lfd_actions)/launch/sim.launch">
    <arg name="driver" value="$(arg driver)"/>
  </include>

  <include if="$(arg joy)" file="$(find lfd_actions)/launch/teleop.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="joy_config" value="$(arg joy_config)"/>
    <arg name="joy_dev" value="$(arg joy_dev)"/>
    <arg name="joy_package" value="$(arg joy_package)"/>
  </include>

  <node pkg="lfd_actions" type="record_demonstration" name="record_demonstration" output="screen">
    <param name="driver" value="$(arg driver)"/>
    <param name="dataset" type="str" value="$(arg dataset)"/>
    <param name="min_samples" value="$(arg min_samples)"/>
    <param name="save_bags" value="$(arg save_bags)"/>
    <param name="bag_directory" type="str" value="$(arg bag_directory)"/>
    <param name="keyboard" value="$(arg keyboard)"/>
    <param name="button" value="$(arg button)"/>
  </node>

  <!-- The simulator has no camera: record the arm's topics only. -->
  <group if="$(arg capture)">
    <node if="$(arg sim)" pkg="lfd_actions" type="capture_all.sh" name="capture_all" output="screen"
          args="--driver $(arg driver) --no-camera -o $(arg capture_dir)"/>
    <node unless="$(arg sim)" pkg="lfd_actions" type="capture_all.sh" name="capture_all" output="screen"
          args="--driver $(arg driver) -o $(arg capture_dir)"/>
  </group>

  <include if="$(arg classifier)" file="$(find lfd_actions)/launch/classifier.launch">
    <arg name="dataset" value="$(arg classifier_dataset)"/>
    <arg name="classify_on_arrival" value="$(arg classify_on_arrival)"/>
  </include>

  <include if="$(arg live)" file="$(find lfd_actions)/launch/recognize_live.launch">
    <arg name="driver" value="$(arg driver)"/>
    <arg name="dataset" value="$(arg classifier_dataset)"/>
  </include>
</launch>
