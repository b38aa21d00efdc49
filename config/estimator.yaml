# Bidirectional EKF (Eq. 11-12): state [p_b, p_p, v_p, b_v, psi_e, a_p] in the world frame.
sigma_px: 1.5                       # [px] tag-centre pixel noise sigma_pix of Sigma_cam(z)
k_z: 0.0004                         # [-] depth noise: variance k_z z^2 along the optical axis
k_blur_m2: 0.01                     # [m^2] motion-blur term rho(omega) = k_blur tanh(|omega|)
k_vib_m2_per_m_s2: 0.002            # [m^2/(m/s^2)] vibration term k_vib |a_p|
q_drone_velocity_m2_s: 2.5e-05      # [m^2/s] odometry velocity noise: sigma_v^2 dt (5 cm/s at 100 Hz)
q_platform_accel_m2_s3: 0.01        # [m^2/s^3] platform acceleration noise density (white, on top of a_p)
q_platform_jerk_m2_s5: 0.1          # [m^2/s^5] random walk of the platform's horizontal acceleration a_p (0.3 m/s^2 in 1 s; 1.0 did no better on the platform profiles: docs/RESULTS.md, session 20)
platform_accel_sigma_m_s2: 0.3      # [m/s^2] prior of a_p (horizontal): the AGV is taken at a steady speed at the start
q_report_bias_m2_s3: 1.0e-05        # [m^2/s^3] random walk of the bias in the platform's velocity reports (3 mm/s in 1 s)
heading_error_sigma_rad: 0.035      # [rad] prior of the AGV's heading error psi_e (its IMU's alignment: 2 deg)
q_heading_error_rad2_s: 2.5e-07     # [rad^2/s] random walk of psi_e (the IMU's heading drift, 0.0005 rad/s^0.5)
gate_probability: 0.999             # [-] chi-square gate (3 dof): 0.95, 0.99, 0.999 or 0.9999
history_s: 1.0                      # [s] how late a measurement may arrive and still be fused
anchor_to_odometry: false           # [bool] report the platform at the odometry plus the EKF's relative estimate (estimation/front.py; off: docs/RESULTS.md, session 17)
