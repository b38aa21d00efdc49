<launch>
  <!-- The drone side in the field (the Jetson, its own ROS master): PX4 over MAVLink, the
       RealSense driver's images, the LoRa radio on a serial port.
       roslaunch coop_landing field.launch fcu_url:=/dev/ttyACM0,921600
       PX4 must have COM_OF_LOSS_T = 0.2 s (docs/FAULTS.md, mavlink_stall). -->
  <arg name="fcu_url" default="/dev/ttyACM0,921600"
       doc="any pymavlink connection string"/>
  <arg name="image_topic" default="/camera/infra1/image_rect_raw"
       doc="the drone camera's image topic"/>
  <arg name="camera_info_topic" default="/camera/infra1/camera_info"
       doc="the drone camera's CameraInfo topic"/>
  <arg name="camera_frame" default="camera_infra1_optical_frame"
       doc="the frame id of those images (realsense2_camera's infra1 stream)"/>
  <arg name="thrust_to_weight" default="2.33"
       doc="PX4's hover thrust model"/>
  <arg name="config_dir" default="$(find coop_landing)/config"
       doc="radio/serial_port there"/>
  <arg name="record" default="false"
       doc="rosbag of the drone side"/>
  <arg name="bag" default="$(env HOME)/.ros/coop_landing_field"
       doc="bag name prefix with record:=true (rosbag record -o: the start time is appended)"/>

  <include file="$(find coop_landing)/launch/drone.launch">
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="fcu_url" value="$(arg fcu_url)"/>
    <arg name="simulation" value="false"/>
    <arg name="radio_transport" value="serial"/>
    <arg name="thrust_to_weight" value="$(arg thrust_to_weight)"/>
    <arg name="image_topic" value="$(arg image_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
    <arg name="camera_frame" value="$(arg camera_frame)"/>
  </include>

  <!-- The drone side's record of a landing, for replay.launch and offline tuning (no ground
       truth in the field: /rosout keeps the FCU: lines and every transition's reason). -->
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="log"
        args="-o $(arg bag) /tf /tf_static /rosout /drone/landing_command /drone/mavros/odometry
              /drone/mavros/state /drone/tag_detections $(arg camera_info_topic)
              /drone/mavlink_bridge/diagnostics /diagnostics
              /drone/radio/platform_state /drone/radio/relative_observation
              /drone/platform_estimate /drone/landing_plan /drone/supervisor/status
              /drone/mavros/setpoint_raw/rates_thrust"/>
</launch>
