# A cooperative landing plan: stage one (Eq. 2) terminal state + stage two (Eq. 5-7)
# minimum-jerk trajectory. World frame ENU, SI units.
uint8 STATUS_OK=0
uint8 STATUS_INFEASIBLE=1
uint8 STATUS_WINDOW_MISSED=2
uint8 STATUS_SOLVER_FAILED=3
uint8 STATUS_HOLD=4

std_msgs/Header header          # stamp = trajectory start time t0, frame_id = world
uint8 status
string reason
uint32 sequence                 # increments on every (re)plan
float64 phi_opt                 # [rad] terminal pitch the deck tilts to
float64 t_f                     # [s] duration from t0 to touchdown
float64 t_f_time_optimal        # [s] time-optimal bound under the same constraints
time touchdown_stamp            # t0 + t_f
geometry_msgs/Point touchdown_point        # [m] predicted deck centre at touchdown
geometry_msgs/Vector3 terminal_velocity    # [m/s]
geometry_msgs/Vector3 terminal_acceleration  # [m/s^2] a_opt rotated into the world
float64 platform_heading        # [rad] yaw of the platform's plane of travel
bool platform_known             # platform_velocity is set (a cooperative plan)
geometry_msgs/Vector3 platform_velocity      # [m/s] the platform's velocity at touchdown, as planned
# Piecewise quintic (K segments): on segment k, with tau = t - t0 - knots[k] in
# [0, knots[k+1] - knots[k]], p_axis(t) = sum_i coeffs_axis[6 k + i] * tau^i, i = 0..5.
float64[] knots        # [s] K + 1 values, knots[0] = 0, knots[K] = t_f
float64[] coeffs_x     # 6 K values
float64[] coeffs_y
float64[] coeffs_z
