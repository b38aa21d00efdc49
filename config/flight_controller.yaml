# The simulated PX4-like flight controller behind its MAVLink endpoint.
rate_kp_1_s: [40.0, 40.0, 8.0]        # [1/s] body-rate P gain (angular accel per rate error)
rate_ki_1_s2: [20.0, 20.0, 5.0]       # [1/s^2] body-rate I gain
rate_kd: [0.05, 0.05, 0.0]            # [-] body-rate D gain (on the measured rate)
rate_integral_max_rad_s2: 5.0         # [rad/s^2] integrator clamp
offboard_timeout_s: 0.2               # [s] setpoints older than this: offboard lost (PX4 COM_OF_LOSS_T)
hold_before_land_s: 3.0               # [s] hold position this long after offboard loss, then land
land_speed_m_s: 0.7                   # [m/s] descent speed in LAND (PX4 MPC_LAND_SPEED)
hold_kp_1_s2: [2.0, 2.0, 4.0]         # [1/s^2] position gains in HOLD/LAND (x, y, z)
hold_kv_1_s: [2.5, 2.5, 3.5]          # [1/s] velocity gains in HOLD/LAND
hold_attitude_gain_1_s: 6.0           # [1/s] attitude gain in HOLD/LAND
telemetry_rate_hz: 30.0               # [Hz] ODOMETRY until a companion asks otherwise (PX4's Onboard link)
attitude_rate_hz: 10.0                # [Hz] ATTITUDE, ATTITUDE_QUATERNION, LOCAL_POSITION_NED (ground station)
heartbeat_rate_hz: 1.0                # [Hz] HEARTBEAT
system_id: 1                          # [-] MAVLink system id of the vehicle
component_id: 1                       # [-] MAVLink component id (autopilot)
# What the FC's estimator (PX4 EKF2) reports instead of the truth (sim/odometry_error.py):
# per axis, the reported position = truth + a random-walk bias + a slow (Gauss-Markov)
# error + a little white noise; the velocity = truth + a slow error + white noise; in gps
# an estimator reset (a bias jump, ODOMETRY.reset_counter + 1) about every
# reset_interval_s. truth: the state as it is. The default stays truth for now: on rtk the
# graph's 0.8 m/s landing touches at 0.56 m/s along the deck normal, outside the touchdown
# standard (docs/RESULTS.md, session 14): [honest-world] asks for rtk once that holds.
odometry: truth                       # [rtk|gps|truth] the estimator's quality
odometry_rtk:                         # RTK GNSS + IMU: centimetres, a slow drift, no resets
  position_noise_m: 0.003             # [m] white noise per axis
  velocity_noise_m_s: 0.005           # [m/s] white noise per axis
  position_error_m: 0.02              # [m] slow position error per axis (standard deviation)
  velocity_error_m_s: 0.02            # [m/s] slow velocity error per axis (standard deviation)
  error_time_constant_s: 2.0          # [s] correlation time of the slow errors
  drift_m_sqrt_s: 0.003               # [m/s^0.5] random walk of the position bias per axis
  reset_interval_s: 0.0               # [s] about this often an estimator reset (0: never)
  reset_jump_m: 0.0                   # [m] a reset moves the bias by up to this per horizontal axis
odometry_gps:                         # plain GNSS + IMU: decimetres that wander, and resets
  position_noise_m: 0.01              # [m] white noise per axis
  velocity_noise_m_s: 0.02            # [m/s] white noise per axis
  position_error_m: 0.3               # [m] slow position error per axis (standard deviation)
  velocity_error_m_s: 0.1             # [m/s] slow velocity error per axis (standard deviation)
  error_time_constant_s: 10.0         # [s] correlation time of the slow errors
  drift_m_sqrt_s: 0.05                # [m/s^0.5] random walk of the position bias per axis
  reset_interval_s: 20.0              # [s] about this often an estimator reset (0: never)
  reset_jump_m: 0.5                   # [m] a reset moves the bias by up to this per horizontal axis
