# The landing's decision thresholds (guidance/: the sequencer, the supervisor's commit and
# go-around checks, the reference, the motor cut; DESIGN.md's state machine, docs/FAULTS.md).
# Commit and go-around (paper Experiment 3)
commit_s: 0.6                    # [s] no replanning this close to the planned touchdown
commit_sigma_m: 0.04             # [m] relative-position sigma above which no commit
odometry_offset_max_m: 0.1       # [m] odometry this far off the EKF's drone position: no commit (the height above the deck is not known)
deck_mismatch_rad: 0.026179938779914945  # [rad] predicted deck error at touchdown to go around (1.5 deg)
deck_level_rad: 0.008726646259971648  # [rad] a deck target or motion below this is none (0.5 deg)
deck_start_tolerance_s: 0.15     # [s] a taken target must show motion this soon after the delay
deck_moving_rad_s: 0.05          # [rad/s] reported rate above which the deck is moving
platform_departure_m_s: 0.15     # [m/s] the platform's velocity at touchdown, as now predicted, this far (horizontal) from the plan's: go around (guidance/supervisor.py departure)
go_around_min_height_m: 0.12     # [m] gear above the deck below which no go-around
go_around_brake_m_s2: 4.0        # [m/s^2] braking a go-around can count on (decision height)
go_around_lag_s: 0.1             # [s] before a go-around starts (a tick, the FC's lag)
odom_jump_m: 0.3                 # [m] odometry off its own velocity by this: a jump
# The go-around itself: to a point behind and above the deck, moving with it
go_around_s: 1.5                 # [s] at least this long
go_around_back_m: 2.5            # [m] behind the deck (both tags in view again)
go_around_up_m: 2.5              # [m] above it
go_around_speed_m_s: 2.0         # [m/s] closing at most this fast relative to the platform
hold_flown_s: 0.3                # [s] a go-around is flown to this close to its end, then replan
# Replanning and the reference
reanchor_position_m: 0.3         # [m] replan from the odometry beyond this tracking error
reanchor_velocity_m_s: 0.5       # [m/s] or this one
odometry_too_old_s: 0.1          # [s] no replan from odometry older than this
aim_below_m: 0.02                # [m] the plan's touchdown point lies this far into the deck
keep_descending_m: 0.05          # [m] past the planned touchdown: aim this far into the gear
# Touchdown: the motor cut and the land detector (estimate, along the deck normal)
cut_height_m: 0.01               # [m] gear this close to the deck: motors to idle
settled_height_m: 0.05           # [m] within this, in the settled window, no longer closing:
settled_window_s: 0.3            # [s] before the planned touchdown or after it
settled_speed_m_s: 0.05          # [m/s] closing slower than this: the gear is on the deck
impact_height_m: 0.10            # [m] within this, in the same window, a drop of
impact_speed_m_s: 0.12           # [m/s] the closing speed by this between odometry samples
landed_dwell_s: 1.0              # [s] on the deck this long: LANDED
on_deck_height_m: 0.06           # [m] gear within this of the deck
on_deck_speed_m_s: 0.3           # [m/s] and moving with it within this
# Aborts
acquire_limit_s: 3.0             # [s] no estimate of the platform by then: abort
acquire_sigma_m: 0.25            # [m] a camera has fixed the platform: relative sigma this small;
acquire_fix_limit_s: 10.0        # [s] until then the drone flies to where the cameras can see; no fix by then: abort
acquire_elevation_rad: 0.6       # [rad] that is, this far above the deck's horizon, at its own height (34 deg)
max_go_arounds: 3                # [-] after this many go-arounds: abort
planner_silent_s: 1.0            # [s] no sign of the planner for this long before the commit
climb_m: 1.5                     # [m] abort: climb this far above where the drone is
climb_s: 2.0                     # [s] and hold for this long (no contact may follow)
# The estimator's front (estimation/front.py)
odom_position_period_s: 0.1      # [s] odometry position into the EKF this often
odom_position_sigma_m: 0.05      # [m] with this standard deviation
