# The AGV's tilting deck (58 x 58 cm) and the tag on it.
deck_size_m: 0.58               # [m] edge length of the square deck
tilt_max_rad: 0.5236            # [rad] mechanical tilt limit phi_max (30 deg), Eq. 2h
tilt_rate_max_rad_s: 0.6        # [rad/s] deck rate limit omega_plat, Eq. 2i
actuation_delay_s: 0.2          # [s] command-to-motion latency tau_delay, Eq. 2i
upward_camera_tilt_rad: 0.5236  # [rad] upward camera elevation from horizontal (30 deg)
tag_id: 0                       # [-] tag36h11 id on the deck
tag_size_m: 0.40                # [m] black-square edge of the deck tag
