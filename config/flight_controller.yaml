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
