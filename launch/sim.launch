<launch>
  <!-- The whole landing graph with the PyBullet world in place of the hardware. The drone
       (/drone) and the platform (/platform) each load their own copy of config/ and share
       nothing but the emulated radio (two radio_link nodes over UDP); /sim is the world.
       roslaunch coop_landing sim.launch platform_speed:=1.3 start:="-5, 0, 5" record:=true -->
  <!-- numpy's OpenBLAS: one thread. Its worker threads spin while they wait, and for
       the 3x3 and 9x9 matrices here they only cost: the ekf node took 78 % of a core
       with them, 10 % without (docs/RESULTS.md). -->
  <env name="OPENBLAS_NUM_THREADS" value="1"/>
  <env name="OMP_NUM_THREADS" value="1"/>
  <arg name="platform_speed" default="1.0"
       doc="[m/s]"/>
  <arg name="start" default="-5.0, 0.0, 5.0"
       doc="[m] drone relative to the deck centre"/>
  <arg name="method" default="proposed"
       doc="only proposed in the graph (baselines: coop-landing simulate)"/>
  <arg name="camera" default="fast"
       doc="camera images: fast (warped tag images) or render (PyBullet's renderer)"/>
  <arg name="gui" default="false"
       doc="true: PyBullet's window"/>
  <arg name="seed" default="0"
       doc="random seed of the simulated noise and faults"/>
  <arg name="lane" default=""
       doc="the landing lane's ISO 8608 class: flat, A, B, C, D or E (empty: config/sim.yaml lane)"/>
  <arg name="platform_profile" default=""
       doc="how the AGV drives from the landing command: constant, accelerate or stop-and-go (empty: config/sim.yaml platform_profile)"/>
  <arg name="faults" default=""
       doc="space-separated NAME=VALUE faults of docs/FAULTS.md, e.g. 'deck_delay=1.5 radio_loss=0.2' (empty: none)"/>
  <!-- lockstep: the world steps on only once the control path has answered (tests: the same
       run on any machine; real_time_factor is then a ceiling). false: paced against the
       wall clock (the demo, a rehearsal of the field's timing). -->
  <arg name="lockstep" default="true"
       doc="true: the world steps only once the control path has answered (README, Lockstep); false: paced against the wall clock"/>
  <arg name="real_time_factor" default="1.0"
       doc="ceiling on sim seconds per wall second"/>
  <arg name="start_yaw" default="0.0"
       doc="[rad] the drone's heading at the start"/>
  <arg name="auto_offboard" default="true"
       doc="false: OFFBOARD by the pilot's switch, /sim/pilot/mode"/>
  <arg name="landing_command" default="true"
       doc="false: no landing command is given"/>
  <arg name="request_odometry_rate" default="true"
       doc="false: the FC's 30 Hz ODOMETRY"/>
  <arg name="stop_after_report" default="false"
       doc="true: the world stops at the touchdown report"/>
  <arg name="time_limit" default="20.0"
       doc="[s] from the landing command"/>
  <arg name="record" default="false"
       doc="true: rosbag record of this side's topics (bag:=FILE)"/>
  <arg name="bag" default="$(env HOME)/.ros/coop_landing.bag"
       doc="rosbag file written with record:=true"/>
  <arg name="record_images" default="false"
       doc="images make the bag ~18 MB/s"/>
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="directory of the subsystem YAML files (config/)"/>
  <arg name="mavlink_port" default="14580"
       doc="UDP port of the simulated FC's MAVLink"/>
  <arg name="radio_port" default="14600"
       doc="platform end; the drone end is +1"/>

  <param name="/use_sim_time" value="true"/>
  <param name="/lockstep" value="$(arg lockstep)" type="bool"/>

  <group ns="sim">
    <include file="$(find coop_landing)/launch/config.launch">
      <arg name="config_dir" value="$(arg config_dir)"/>
    </include>
    <!-- The simulated hardware and the clock run at nice -10 (GNU nice only warns where
         that is not allowed): it keeps real time on 2 busy cores. Not at real-time
         priority: at SCHED_RR, when it ran behind the wall clock, it starved the nodes
         beside it (a 1 s radio gap, tag detections missing; it then caught up flat out,
         now at most 2x real time). -->
    <node pkg="coop_landing" type="sim_world" name="sim_world" output="screen" required="true"
          launch-prefix="nice -n -10">
      <param name="config_dir" value="$(arg config_dir)"/>
      <param name="platform_speed" value="$(arg platform_speed)" type="double"/>
      <param name="start" value="[$(arg start)]" type="yaml"/>
      <param name="camera" value="$(arg camera)"/>
      <param name="gui" value="$(arg gui)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="lane" value="$(arg lane)" type="str"/>
      <param name="platform_profile" value="$(arg platform_profile)" type="str"/>
      <param name="faults" value="$(arg faults)" type="str"/>
      <param name="real_time_factor" value="$(arg real_time_factor)" type="double"/>
      <param name="start_yaw" value="$(arg start_yaw)" type="double"/>
      <param name="landing_command" value="$(arg landing_command)"/>
      <param name="stop_after_report" value="$(arg stop_after_report)"/>
      <param name="time_limit" value="$(arg time_limit)" type="double"/>
      <param name="mavlink_port" value="$(arg mavlink_port)"/>
      <param name="method" value="$(arg method)"/>
    </node>
  </group>

  <include file="$(find coop_landing)/launch/drone.launch">
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="fcu_url" value="udpout:127.0.0.1:$(arg mavlink_port)"/>
    <arg name="simulation" value="true"/>
    <arg name="auto_offboard" value="$(arg auto_offboard)"/>
    <arg name="request_odometry_rate" value="$(arg request_odometry_rate)"/>
    <arg name="faults" value="$(arg faults)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="radio_transport" value="emulated"/>
    <arg name="radio_port" value="$(arg radio_port)"/>
  </include>

  <include file="$(find coop_landing)/launch/platform_nodes.launch">
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="faults" value="$(arg faults)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="radio_transport" value="emulated"/>
    <arg name="radio_port" value="$(arg radio_port)"/>
  </include>

  <!-- What replay.launch and `coop-landing evaluate` need (images only on request). -->
  <arg name="bag_topics" value="/clock /tf /sim/quad/odometry /sim/deck/state /sim/touchdown
       /drone/landing_command /drone/mavros/odometry /drone/mavros/state /drone/tag_detections
       /drone/camera/camera_info /drone/radio/platform_state /drone/radio/relative_observation
       /drone/platform_estimate /drone/landing_plan /drone/supervisor/status
       /drone/mavros/setpoint_raw/rates_thrust /platform/deck/state /platform/deck/command
       /platform/radio/plan_summary /platform/relative_observation"/>
  <arg name="image_topics" value="/drone/camera/image_raw /platform/camera/image_raw
       /platform/camera/camera_info /platform/camera/pose /platform/tag_detections"/>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="log"
        args="$(eval '-O ' + bag + ' ' + bag_topics + (' ' + image_topics if record_images else ''))"/>
</launch>
