# The touchdown standard (DESIGN.md), one for every tool that says "success": simulate,
# table, faults, montecarlo, sweep, the rostests and evaluate (src/coop_landing/standard.py).
# At the first contact of the gear with the deck (the state just before it):
max_normal_speed_m_s: 0.5        # [m/s] relative speed along the deck normal
max_tangential_speed_m_s: 0.5    # [m/s] relative speed in the deck plane
max_pitch_mismatch_rad: 0.03490658503988659   # [rad] |drone pitch - deck pitch| (2 deg)
min_footprint_margin_m: 0.0      # [m] the whole gear outline this far inside the deck's edges
# Then, for dwell_s, on the deck with none of:
dwell_s: 1.0                     # [s] on the deck this long after the first contact = landed
max_slide_m: 0.05                # [m] the gear moved this far over the deck (relative to it): slid
bounce_height_m: 0.02            # [m] the gear this far above the deck after touching it: bounced
max_tilt_rad: 0.3490658503988659 # [rad] the body axis this far from the deck normal: tipped (20 deg)
