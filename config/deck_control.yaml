# Platform tilt control: the visual servo of Eq. 24, then tracking of phi_opt.
servo_gain_1_s: 10.0           # [1/s] image-error gain K_p of Eq. 24
servo_damping: 0.05            # [-] damping of the pseudo-inverse J_p^+ (near-singular views)
track_margin_s: 0.8            # [s] switch to phi_opt this long before the deck must be there
level_on_link_loss: true       # [bool] level the deck when the radio link goes silent
