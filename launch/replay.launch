<launch>
  <!-- Offline tuning: the drone's estimator and planner re-run on a recorded landing
       (sim.launch record:=true, or a field bag with the same topics), with the parameters
       of config_dir, publishing in their own namespace (/replay by default) beside the
       recorded /drone topics:
       roslaunch coop_landing replay.launch bag:=landing.bag config_dir:=my_config
       At the end (the bag played out) replay_summary prints the plans flown vs replayed and
       the estimate against the truth (or the flown estimate); record:=FILE also records the
       replayed topics beside the played ones. The same without ROS, faster, with the
       sequencer re-run too and parameter sweeps: coop-landing replay BAG. -->
  <!-- numpy's OpenBLAS: one thread. Its worker threads spin while they wait, and for
       the 3x3 and 9x9 matrices here they only cost: the ekf node took 78 % of a core
       with them, 10 % without (docs/RESULTS.md). -->
  <env name="OPENBLAS_NUM_THREADS" value="1"/>
  <env name="OMP_NUM_THREADS" value="1"/>
  <arg name="bag" default=""
       doc="the bag to replay, required (sim.launch or field.launch record:=true); a relative path is from where roslaunch runs"/>
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="directory of the subsystem YAML files (config/)"/>
  <arg name="rate" default="1.0"
       doc="rosbag play rate"/>
  <arg name="ns" default="replay"
       doc="namespace of the replayed nodes"/>
  <arg name="delay" default="8.0"
       doc="[s] before playing: the planner loads and warms its solver"/>
  <arg name="record" default=""
       doc="a bag file: the replayed topics (/NS/*) and the played ones recorded there (the bag's flown plans and estimate are not played: compare with the bag itself)"/>

  <!-- A relative bag path is the caller's (the nodes run in ROS_HOME). -->
  <arg name="bag_path" value="$(eval bag if bag.startswith('/') or not bag else env('PWD') + '/' + bag)"/>
  <arg name="record_path"
       value="$(eval record if record.startswith('/') or not record else env('PWD') + '/' + record)"/>

  <arg name="played" value="/drone/mavros/odometry /drone/tag_detections
       /drone/radio/platform_state /drone/radio/relative_observation /drone/landing_command
       /drone/supervisor/status /drone/mavros/setpoint_raw/rates_thrust /tf
       /sim/quad/odometry /sim/deck/state"/>
  <param name="/use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="play" required="true" output="screen"
        args="--clock --quiet -d $(arg delay) -r $(arg rate) $(arg bag_path) --topics $(arg played)"/>

  <group ns="$(arg ns)">
    <include file="$(find coop_landing)/launch/config.launch">
      <arg name="config_dir" value="$(arg config_dir)"/>
    </include>
    <node pkg="coop_landing" type="ekf" name="ekf" output="screen">
      <remap from="mavros/odometry" to="/drone/mavros/odometry"/>
      <remap from="tag_detections" to="/drone/tag_detections"/>
      <remap from="radio/platform_state" to="/drone/radio/platform_state"/>
      <remap from="radio/relative_observation" to="/drone/radio/relative_observation"/>
      <remap from="landing_command" to="/drone/landing_command"/>
    </node>
    <node pkg="coop_landing" type="replay_summary" name="replay_summary" output="screen">
      <param name="bag" value="$(arg bag_path)"/>
    </node>
    <!-- Plans from the replayed estimate; the recorded supervisor's phases drive it. -->
    <node pkg="coop_landing" type="planner" name="planner" output="screen">
      <remap from="mavros/odometry" to="/drone/mavros/odometry"/>
      <remap from="supervisor/status" to="/drone/supervisor/status"/>
      <remap from="mavros/setpoint_raw/rates_thrust" to="/drone/mavros/setpoint_raw/rates_thrust"/>
    </node>
  </group>
  <node if="$(eval record != '')" pkg="rosbag" type="record" name="record" output="log"
        args="$(eval '-O ' + record_path + ' -e /' + ns + '/.* ' + played)"/>
</launch>
