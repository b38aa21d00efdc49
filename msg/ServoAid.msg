# The drone camera's pose and motion relative to the deck, for the deck's visual servo
# (Eq. 24; platform/servo_aid.py). Frame: the AGV's yaw frame (x along the heading the AGV
# reports, z up), origin at the deck centre. header.stamp: when it arrived (platform side)
# or was made (drone side); measured: the instant it describes (the drone's clock).
std_msgs/Header header
time measured
geometry_msgs/Point camera_position         # [m] the camera from the deck centre
geometry_msgs/Vector3 relative_velocity     # [m/s] the camera's velocity minus the deck's
geometry_msgs/Quaternion camera_orientation # the camera's optical axes in the yaw frame
geometry_msgs/Vector3 camera_angular_velocity  # [rad/s] in the camera's own frame
