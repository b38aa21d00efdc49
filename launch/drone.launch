<launch>
  <!-- The drone's nodes in /drone (its own ROS master in the field): MAVLink bridge, tag
       detector, EKF, planner, controller, supervisor, radio link. Included by sim.launch
       and field.launch. -->
  <!-- numpy's OpenBLAS: one thread. Its worker threads spin while they wait, and for
       the 3x3 and 9x9 matrices here they only cost: the ekf node took 78 % of a core
       with them, 10 % without (docs/RESULTS.md). -->
  <env name="OPENBLAS_NUM_THREADS" value="1"/>
  <env name="OMP_NUM_THREADS" value="1"/>
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="directory of the subsystem YAML files (config/)"/>
  <arg name="fcu_url"
       doc="pymavlink connection string to the FC (udpout:HOST:PORT, /dev/ttyX,BAUD)"/>
  <arg name="simulation" default="false"
       doc="true: against sim_world (sim time, the simulated FC)"/>
  <!-- the bridge arms and enters OFFBOARD itself (simulation); in the field the pilot does -->
  <arg name="auto_offboard" default="$(arg simulation)"
       doc="true: the bridge arms and switches to OFFBOARD itself (simulation); false: the pilot's switch does"/>
  <!-- ask the FC for ODOMETRY at controller/odometry_rate_hz (false: PX4's 30 Hz default) -->
  <arg name="request_odometry_rate" default="true"
       doc="true: ask the FC for ODOMETRY at controller/odometry_rate_hz; false: its default rate (PX4: 30 Hz)"/>
  <arg name="faults" default=""
       doc="space-separated NAME=VALUE faults of docs/FAULTS.md (simulation; empty: none)"/>
  <arg name="seed" default="0"
       doc="random seed of the simulated noise and faults"/>
  <arg name="radio_transport" default="serial"
       doc="serial (the LoRa modem of config/radio.yaml) or emulated (UDP, simulation)"/>
  <arg name="radio_port" default="14600"
       doc="UDP port of the emulated radio's platform end (the drone end is one above)"/>
  <arg name="thrust_to_weight" default="2.33"
       doc="linear thrust model of the body-rate setpoints: hover at 1 / thrust_to_weight (README, In the field)"/>
  <arg name="image_topic" default="camera/image_raw"
       doc="the drone camera's image topic"/>
  <arg name="camera_info_topic" default="camera/camera_info"
       doc="the drone camera's CameraInfo topic"/>
  <arg name="camera_frame" default="drone/camera_optical"
       doc="the frame id of the drone camera's images (the ekf's tag prediction is stamped in it)"/>
  <!-- The control path (bridge, controller) runs at real-time priority ahead of the rest
       (scripts/control_priority; normal priority, with a warning, where that is not
       allowed). On 2 cores at nice -5 its setpoints reached the FC up to 0.2 s late. -->
  <arg name="control_prefix" default="$(find coop_landing)/scripts/control_priority"
       doc="launch prefix of mavlink_bridge and controller (real-time priority, scripts/control_priority)"/>

  <!-- No drone node is `required`: one that dies must not take the controller and the
       bridge down with it (the supervisor aborts on a silent planner or stale inputs). -->
  <group ns="drone">
    <include file="$(find coop_landing)/launch/config.launch">
      <arg name="config_dir" value="$(arg config_dir)"/>
    </include>
    <node pkg="coop_landing" type="mavlink_bridge" name="mavlink_bridge" output="screen"
          launch-prefix="$(arg control_prefix)">
      <param name="fcu_url" value="$(arg fcu_url)"/>
      <param name="thrust_to_weight" value="$(arg thrust_to_weight)" type="double"/>
      <param name="auto_offboard" value="$(arg auto_offboard)"/>
      <param name="request_odometry_rate" value="$(arg request_odometry_rate)"/>
      <param name="vehicle_clock_is_ros_time" value="$(arg simulation)"/>
      <param name="faults" value="$(arg faults)" type="str"/>
    </node>
    <node pkg="coop_landing" type="tag_detector" name="tag_detector" output="screen">
      <param name="target" value="deck"/>
      <param name="faults" value="$(arg faults)" type="str"/>
      <remap from="camera/image_raw" to="$(arg image_topic)"/>
      <remap from="camera/camera_info" to="$(arg camera_info_topic)"/>
    </node>
    <node pkg="coop_landing" type="ekf" name="ekf" output="screen">
      <param name="camera_frame" value="$(arg camera_frame)"/>
    </node>
    <node pkg="coop_landing" type="planner" name="planner" output="screen"/>
    <node pkg="coop_landing" type="controller" name="controller" output="screen"
          launch-prefix="$(arg control_prefix)"/>
    <node pkg="coop_landing" type="supervisor" name="supervisor" output="screen"/>
    <node pkg="coop_landing" type="radio_link" name="radio_link" output="screen">
      <param name="side" value="drone"/>
      <param name="transport" value="$(arg radio_transport)"/>
      <param name="local_port" value="$(eval int(arg('radio_port')) + 1)"/>
      <param name="peer_port" value="$(arg radio_port)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="faults" value="$(arg faults)" type="str"/>
    </node>
  </group>
</launch>
