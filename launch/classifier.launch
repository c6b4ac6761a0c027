<launch>
  <!-- The ClassifyAction service: classify demonstrations, learn from confirmations.
       roslaunch lfd_actions classifier.launch dataset:=$HOME/lab.csv -->
  <arg name="dataset" default=""
       doc="dataset file, read at start; confirmed demonstrations are appended to it (created if missing). Empty: the embedded default dataset, read-only"/>
  <arg name="more_datasets" default="[]" doc="YAML list of further dataset files, read at start and never written"/>
  <arg name="k" default="0" doc="neighbours that vote when a request gives k = 0; 0: chosen from the dataset (3, never more than the smallest label's count)"/>
  <arg name="supervised" default="true" doc="ConfirmAction adds demonstrations; false: nothing is ever added"/>
  <arg name="method" default="dtw" doc="dtw, or the temporal-bins baseline (bins)"/>
  <arg name="band" default="1.0" doc="Sakoe-Chiba band, fraction of the longer length; 1: no band"/>
  <arg name="features" default="travel" doc="travel: the hand's motion seen from where it started; joints: the study's joint angles and velocities"/>
  <arg name="absolute" default="false" doc="compare absolute positions instead of motion relative to the start"/>
  <arg name="mirror" default="auto" doc="also compare reflected left for right: auto, on, off (travel features only)"/>
  <arg name="classify_on_arrival" default="false" doc="also classify each arriving demonstration and publish it on ~result"/>
  <arg name="demonstrations" default="demonstrations" doc="topic of finished demonstrations (the recorder's)"/>
  <arg name="required" default="false" doc="shut the launch down if the node exits"/>

  <node pkg="lfd_actions" type="classify_action" name="classify_action" output="screen"
        required="$(arg required)">
    <param name="dataset" type="str" value="$(arg dataset)"/>
    <rosparam param="more_datasets" subst_value="true">$(arg more_datasets)</rosparam>
    <param name="k" type="int" value="$(arg k)"/>
    <param name="supervised" type="bool" value="$(arg supervised)"/>
    <param name="method" type="str" value="$(arg method)"/>
    <param name="band" type="double" value="$(arg band)"/>
    <param name="features" type="str" value="$(arg features)"/>
    <param name="absolute" type="bool" value="$(arg absolute)"/>
    <param name="mirror" type="str" value="$(arg mirror)"/>
    <param name="classify_on_arrival" type="bool" value="$(arg classify_on_arrival)"/>
    <remap from="demonstrations" to="$(arg demonstrations)"/>
  </node>
</launch>
