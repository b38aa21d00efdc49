<launch>
  <!-- The platform side in the field (the AGV's computer, its own ROS master): upward
       camera tag detection, z^p, the tilt servo, the LoRa radio. The AGV's drivers provide
       /platform/camera/{image_raw,camera_info,pose} (camera pose from its localisation and
       the mount), /platform/deck/state (DeckState from the joint encoders and odometry) and
       take /platform/deck/command (DeckCommand).
       roslaunch coop_landing platform.launch -->
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="radio/serial_port there"/>
  <arg name="record" default="false"
       doc="rosbag of the platform side"/>
  <arg name="bag" default="$(env HOME)/.ros/coop_landing_platform"
       doc="bag name prefix with record:=true (rosbag record -o: the start time is appended)"/>
  <include file="$(find coop_landing)/launch/platform_nodes.launch">
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="radio_transport" value="serial"/>
  </include>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="log"
        args="-o $(arg bag) /rosout /platform/deck/state /platform/deck/command
              /platform/radio/plan_summary /platform/relative_observation
              /platform/tag_detections /platform/camera/pose /platform/camera/camera_info"/>
</launch>
