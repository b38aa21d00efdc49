<?xml version="1.0"?>
<package format="3">
  <name>coop_landing</name>
  <version>0.1.0</version>
  <description>
    Bi-directional cooperative landing of a quadrotor on a moving ground vehicle whose
    deck tilts to the quadrotor's touchdown attitude: two-stage planner (Eq. 2 terminal
    state + minimum-jerk primitives), geometric tracking controller to PX4 over MAVLink,
    visual-servo deck tilt, bidirectional EKF, and a PyBullet world for simulation.
  </description>
  <maintainer email="maintainers@coop-landing.invalid">coop_landing maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>diagnostic_msgs</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-serial</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>   <!-- /clock from sim_world -->
  <exec_depend>diagnostic_updater</exec_depend>   <!-- /diagnostics from every node -->
  <exec_depend>rviz</exec_depend>            <!-- rviz/landing.rviz -->
  <!-- python3-apriltag is Debian's package, not a rosdep key (ROS's apriltag is the C
       library without these bindings): setup/apt-debian12.txt installs it. casadi, numba,
       pybullet, pymavlink, opencv-python-headless, matplotlib: PyPI, pinned in
       requirements.txt (`make setup` installs both). -->

  <test_depend>rostest</test_depend>
  <test_depend>roslaunch</test_depend>       <!-- roslaunch_add_file_check -->
  <test_depend>python3-pytest</test_depend>
</package>
