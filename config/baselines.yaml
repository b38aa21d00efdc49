# Baseline guidance laws of Table II (all drone-only sensing, passive level deck).
# The drone camera of the baselines' papers looks (nearly) straight down, not forward as the
# proposed method's (camera.yaml): 40 deg forward of straight down, for every baseline.
drone_camera_tilt_rad: 0.70        # [rad] camera tilted forward from straight down (40 deg)
# Unilateral acquisition, shared by falanga, hover_descend and ibvs:
acquired_velocity_sigma_m_s: 0.2   # [m/s] plan/servo once the platform velocity is known this well
lost_position_sigma_m: 0.5         # [m] target lost beyond this relative-position sigma (worst axis)
# hover_descend (Wang-style): hover on the camera's line of sight, align, then descend.
approach_speed_m_s: 1.5            # [m/s] closing speed to the hover point, relative to the platform
hover_height_m: 2.0                # [m] hover height above the deck
align_position_m: 0.10             # [m] horizontal alignment threshold
align_velocity_m_s: 0.10           # [m/s] relative velocity threshold
align_hold_s: 2.0                  # [s] both thresholds held this long before descending
realign_position_m: 0.25           # [m] descent stops and alignment restarts beyond this error
descent_speed_m_s: 0.3             # [m/s] descent speed along the line of sight
final_height_m: 0.5                # [m] from here the last step onto the deck flies on the estimate
final_speed_m_s: 0.4               # [m/s] speed of that last step
# ibvs (Wynn-style): camera velocity from tag image errors, platform-velocity feed-forward.
ibvs_gain_1_s: 1.0                 # [1/s] image-error gain lambda
ibvs_speed_max_m_s: 2.0            # [m/s] camera velocity command limit (relative)
ibvs_lost_timeout_s: 1.0           # [s] no detection this long: target lost
