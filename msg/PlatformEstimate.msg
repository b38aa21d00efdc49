# The drone's estimate of the platform (bidirectional EKF, Eq. 11-12), world ENU, with what
# the radio last reported of the deck.
std_msgs/Header header           # stamp: time the estimate is valid at
bool valid                       # initialised and finite
geometry_msgs/Point position     # [m] deck centre
geometry_msgs/Vector3 velocity   # [m/s] platform velocity
geometry_msgs/Vector3 acceleration  # [m/s^2] platform acceleration (the EKF's a_p)
float64 heading                  # [rad] platform yaw (radio)
float64 sigma_relative           # [m] largest std of the relative position p_p - p_b
float64 sigma_velocity           # [m/s] largest std of the platform velocity
float64 odometry_offset          # [m] the odometry off the EKF's drone position (not in position)
time report_stamp                # platform state frame the deck fields come from
float64 deck_pitch               # [rad]
float64 deck_pitch_rate          # [rad/s]
float64 deck_pitch_target        # [rad] what the deck is driving to
bool lane_known
float64 lane_remaining           # [m] landing lane left ahead of the deck centre
uint32 updates                   # measurements fused so far
uint32 rejected                  # measurements rejected (gating, non-finite)
