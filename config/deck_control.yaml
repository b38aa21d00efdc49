# Platform tilt control: the visual servo of Eq. 24, then tracking of phi_opt.
servo: true                    # [bool] Eq. 24 turns the tag towards the drone camera before TRACK (false: level)
servo_gain_1_s: 10.0           # [1/s] image-error gain K_p of Eq. 24
servo_damping: 0.05            # [-] damping of the pseudo-inverse J_p^+ (near-singular views)
servo_tilt_max_rad: 0.5236     # [rad] the servo's attitude limit (each joint; the deck's own is platform/tilt_max_rad)
servo_view_max_rad: 1.0472     # [rad] turn the tag only until the drone camera sees it within this of its normal (60 deg; 0: facing)
servo_aid_max_age_s: 0.5       # [s] the drone's last SERVO_AID older than this: the servo holds its attitude
track_margin_s: 0.8            # [s] switch to phi_opt this long before the deck must be there
level_on_link_loss: true       # [bool] level the deck when the radio link goes silent
# After the planned touchdown the deck goes back to level at its rate limit (control/deck.py):
# a drone resting on a tilted deck slides when the skids' friction is below tan(tilt)
level_after_touchdown: true    # [bool] level the deck after the planned touchdown
level_after_touchdown_s: 0.0   # [s] its motion starting this long after it (the command goes the actuation delay earlier)
