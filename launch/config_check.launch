<launch>
  <!-- Validate a configuration folder before flight: the node publishes ~status with the
       loaded values, or exits naming the bad key. -->
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="directory of the subsystem YAML files (config/)"/>
  <include file="$(find coop_landing)/launch/config.launch">
    <arg name="config_dir" value="$(arg config_dir)"/>
  </include>
  <node pkg="coop_landing" type="config_check" name="config_check" output="screen"
        required="true"/>
</launch>
