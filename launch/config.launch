<launch>
  <!-- Load every subsystem's YAML into `config/<subsystem>` relative to the enclosing
       namespace; every node of that namespace reads it from there. -->
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="directory of the subsystem YAML files (config/)"/>
  <group ns="config">
    <rosparam command="load" file="$(arg config_dir)/quadrotor.yaml" ns="quadrotor"/>
    <rosparam command="load" file="$(arg config_dir)/platform.yaml" ns="platform"/>
    <rosparam command="load" file="$(arg config_dir)/planner.yaml" ns="planner"/>
    <rosparam command="load" file="$(arg config_dir)/controller.yaml" ns="controller"/>
    <rosparam command="load" file="$(arg config_dir)/camera.yaml" ns="camera"/>
    <rosparam command="load" file="$(arg config_dir)/estimator.yaml" ns="estimator"/>
    <rosparam command="load" file="$(arg config_dir)/radio.yaml" ns="radio"/>
    <rosparam command="load" file="$(arg config_dir)/perception.yaml" ns="perception"/>
    <rosparam command="load" file="$(arg config_dir)/deck_control.yaml" ns="deck_control"/>
    <rosparam command="load" file="$(arg config_dir)/baselines.yaml" ns="baselines"/>
    <rosparam command="load" file="$(arg config_dir)/supervisor.yaml" ns="supervisor"/>
    <rosparam command="load" file="$(arg config_dir)/touchdown.yaml" ns="touchdown"/>
  </group>
</launch>
