# config/platform.yaml with a negative tilt rate: config_check must refuse it.
deck_size_m: 0.58               # [m]
tilt_max_rad: 0.5236            # [rad]
tilt_rate_max_rad_s: -0.5       # [rad/s] out of range on purpose
actuation_delay_s: 0.2          # [s]
upward_camera_tilt_rad: 0.5236  # [rad]
tag_id: 0                       # [-]
tag_size_m: 0.40                # [m]
