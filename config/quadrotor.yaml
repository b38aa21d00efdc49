# The quadrotor as planner and controller see it: the paper's 1.86 kg, TWR 2.33 airframe.
mass_kg: 1.86               # [kg] take-off mass with battery
thrust_to_weight: 2.33      # [-] max collective thrust / weight
thrust_min_ratio: 0.05      # [-] min collective thrust as a fraction of max (motor idle)
body_rate_max_rad_s: 6.0    # [rad/s] body-rate limit used by the feasibility check
gear_height_m: 0.15         # [m] body reference point above the landing gear's contact points
gear_footprint_m: [0.26, 0.24]  # [m] the gear's contact outline: length (body x), width (body y)
