<launch>
  <!-- The platform's nodes in /platform (the AGV's own ROS master in the field): upward
       tag detector, z^p observer, tilt servo, radio link. Included by sim.launch and
       platform.launch. -->
  <!-- numpy's OpenBLAS: one thread. Its worker threads spin while they wait, and for
       the 3x3 and 9x9 matrices here they only cost: the ekf node took 78 % of a core
       with them, 10 % without (docs/RESULTS.md). -->
  <env name="OPENBLAS_NUM_THREADS" value="1"/>
  <env name="OMP_NUM_THREADS" value="1"/>
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="directory of the subsystem YAML files (config/)"/>
  <arg name="faults" default=""
       doc="space-separated NAME=VALUE faults of docs/FAULTS.md (simulation; empty: none)"/>
  <arg name="seed" default="0"
       doc="random seed of the simulated noise and faults"/>
  <arg name="radio_transport" default="serial"
       doc="serial (the LoRa modem of config/radio.yaml) or emulated (UDP, simulation)"/>
  <arg name="radio_port" default="14600"
       doc="UDP port of the emulated radio's platform end (the drone end is one above)"/>

  <group ns="platform">
    <include file="$(find coop_landing)/launch/config.launch">
      <arg name="config_dir" value="$(arg config_dir)"/>
    </include>
    <node pkg="coop_landing" type="tag_detector" name="tag_detector" output="screen">
      <param name="target" value="drone"/>
    </node>
    <node pkg="coop_landing" type="platform_observer" name="platform_observer" output="screen"/>
    <node pkg="coop_landing" type="tilt_servo" name="tilt_servo" output="screen">
      <param name="faults" value="$(arg faults)" type="str"/>
    </node>
    <node pkg="coop_landing" type="radio_link" name="radio_link" output="screen">
      <param name="side" value="platform"/>
      <param name="transport" value="$(arg radio_transport)"/>
      <param name="local_port" value="$(arg radio_port)"/>
      <param name="peer_port" value="$(eval int(arg('radio_port')) + 1)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="faults" value="$(arg faults)" type="str"/>
    </node>
  </group>
</launch>
