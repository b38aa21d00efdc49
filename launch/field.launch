<launch>
  <!-- The drone side in the field (the Jetson, its own ROS master): PX4 over MAVLink, the
       RealSense driver's images, the LoRa radio on a serial port.
       roslaunch coop_landing field.launch fcu_url:=/dev/ttyACM0,921600
       PX4 must have COM_OF_LOSS_T = 0.2 s (docs/FAULTS.md, mavlink_stall). -->
  <arg name="fcu_url" default="/dev/ttyACM0,921600"/>   <!-- any pymavlink connection string -->
  <arg name="image_topic" default="/camera/infra1/image_rect_raw"/>
  <arg name="camera_info_topic" default="/camera/infra1/camera_info"/>
  <arg name="thrust_to_weight" default="2.33"/>          <!-- PX4's hover thrust model -->
  <arg name="config_dir" default="$(find coop_landing)/config"/>   <!-- radio/serial_port there -->

  <include file="$(find coop_landing)/launch/drone.launch">
    <arg name="config_dir" value="$(arg config_dir)"/>
    <arg name="fcu_url" value="$(arg fcu_url)"/>
    <arg name="simulation" value="false"/>
    <arg name="radio_transport" value="serial"/>
    <arg name="thrust_to_weight" value="$(arg thrust_to_weight)"/>
    <arg name="image_topic" value="$(arg image_topic)"/>
    <arg name="camera_info_topic" value="$(arg camera_info_topic)"/>
  </include>
</launch>
