# Relative position of the deck centre with respect to the drone, p_p - p_b, in the world
# frame (ENU), with its covariance (R^b or R^p of Eq. 11-12).
uint8 SOURCE_DRONE_CAMERA=0      # z^b: drone sees the deck tag
uint8 SOURCE_PLATFORM_CAMERA=1   # z^p: platform's upward camera sees the drone

std_msgs/Header header           # stamp = image capture time, not arrival time
uint8 source
geometry_msgs/Vector3 p_rel      # [m]
float64[9] covariance            # [m^2] row-major 3x3
