<launch>
  <!-- Live recognition: the primitive in progress named while it is demonstrated (docs/live.md).
         roslaunch lfd_actions recognize_live.launch dataset:=$HOME/lab.csv
       Give it the classifier's dataset: what classify_action learns counts here at once. -->
  <arg name="driver" default="jaco" doc="arm driver generation: jaco (2016 lab driver) or kinova (kinova-ros)"/>
  <arg name="prefix" default="" doc="the driver's namespace; empty: mico_arm_driver (jaco) or m1n6s200_driver (kinova)"/>
  <arg name="dataset" default="" doc="dataset file compared with (read again when it changes); empty: the embedded default dataset"/>
  <arg name="more_datasets" default="[]" doc="YAML list of further dataset files, read at start"/>
  <arg name="k" default="0" doc="neighbours that vote; 0: chosen from the dataset, as the classifier's"/>
  <arg name="rate" default="10.0" doc="state updates per second"/>
  <arg name="required" default="false" doc="shut the launch down if the node exits"/>

  <node pkg="lfd_actions" type="recognize_live" name="recognize_live" output="screen"
        required="$(arg required)">
    <param name="driver" value="$(arg driver)"/>
    <param name="prefix" type="str" value="$(arg prefix)"/>
    <param name="dataset" type="str" value="$(arg dataset)"/>
    <rosparam param="more_datasets" subst_value="true">$(arg more_datasets)</rosparam>
    <param name="k" type="int" value="$(arg k)"/>
    <param name="rate" type="double" value="$(arg rate)"/>
  </node>
</launch>
