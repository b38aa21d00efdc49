# State of the tilting deck as the platform reports it. Angles about the platform's
# FLU axes: pitch about y (positive tilts the front edge down), roll about x.
std_msgs/Header header
float64 pitch          # [rad]
float64 roll           # [rad]
float64 pitch_rate     # [rad/s]
float64 roll_rate      # [rad/s]
float64 pitch_target   # [rad] what the deck is currently driving to
geometry_msgs/Point position     # [m] deck centre, world ENU (without a fix: the AGV's own odometry frame)
geometry_msgs/Vector3 velocity   # [m/s] platform velocity, world ENU
bool position_known              # the AGV has an absolute fix (GNSS): position is in the world frame
float64 position_sigma           # [m] the fix's standard deviation per axis (position_known)
float64 velocity_sigma           # [m/s] the velocity's standard deviation per axis
float64 heading_sigma            # [rad] the heading's standard deviation (the AGV's account; the drone's EKF estimates the error itself)
float64 heading        # [rad] platform yaw, world ENU
uint8 mode             # DeckCommand.MODE_*
bool lane_known                  # the platform knows its landing lane (sim, map)
float64 lane_remaining           # [m] landing lane left ahead of the deck centre
float64 accel_norm               # [m/s^2] |a_p| from the platform IMU (R^p vibration term)
