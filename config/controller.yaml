# Geometric tracking controller (Eq. 8-10): thrust + body rates to the flight controller.
rate_hz: 100.0                    # [Hz] control loop rate (at least this much odometry before a landing)
odometry_rate_hz: 120.0           # [Hz] ODOMETRY rate asked of the FC (SET_MESSAGE_INTERVAL; PX4 sends 30 Hz unless asked)
kp_pos_1_s2: [10.0, 10.0, 12.0]   # [1/s^2] position gain K_p per world axis (x, y, z)
kv_vel_1_s: [6.0, 6.0, 7.0]        # [1/s] velocity gain K_v per world axis
k_att_1_s: [12.0, 12.0, 4.0]      # [1/s] attitude gain K_R per body axis (roll, pitch, yaw)
k_h: 0.01                         # [1/m] thrust correction for horizontal speed k_h, Eq. 9
rotor_drag_1_s: [0.13, 0.13, 0.03]  # [1/s] body-frame linear rotor drag / mass, compensated (Faessler)
a_feedback_max_m_s2: 6.0          # [m/s^2] cap on the feedback part of a_des
thrust_min_m_s2: 1.0              # [m/s^2] smallest commanded collective thrust (also the motor cut's)
disarm_at_touchdown: true         # [bool] disarm (forced, PX4 param2 21196) once the motors are cut at touchdown
thrust_max_m_s2: 22.0             # [m/s^2] largest commanded collective thrust
body_rate_max_rad_s: 6.0          # [rad/s] body-rate command limit
jerk_lead_s: 0.05                 # [s] rate feed-forward taken this far ahead on the plan (rate loop + link lag)
feedback_bias_time_constant_s: 0.5  # [s] low-pass of the feedback effort added to the deck's target
k_integral_1_s: 1.0               # [1/s] integral gain on the feedback acceleration (mass, wind)
integral_max_m_s2: 3.0            # [m/s^2] clamp of that integral
