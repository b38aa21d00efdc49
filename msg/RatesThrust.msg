# Offboard setpoint from the controller to the MAVLink bridge (mavros' AttitudeTarget with
# the attitude ignored): body rates FLU and mass-normalised collective thrust.
std_msgs/Header header
geometry_msgs/Vector3 body_rate      # [rad/s] FLU
float64 thrust                       # [m/s^2] collective thrust / mass
bool motors_cut                      # touchdown: motors to idle
geometry_msgs/Vector3 feedback_bias  # [m/s^2] world; low-passed feedback effort (planner input)
