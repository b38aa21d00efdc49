"""The numbers of one landing that the in-process runner and the ROS nodes share: when
the motors go to idle, where the plan aims, how an abort climbs, how the estimator takes
the odometry and the radio's platform velocity."""

CUT_HEIGHT_M = 0.01       # gear this close to the deck (estimate, along its normal): idle;
#                           the gear touches at ~8 mm by this measure (its geometry); from
#                           3 cm the drone fell onto the deck at 0.6 m/s; at 0 it bounced
AIM_BELOW_M = 0.02        # [m] the plan's touchdown point lies this far into the deck;
#                           3 cm made contact 0.2 s early, 0.15 m/s faster along the normal;
#                           1 cm left too little room for the estimate's error in the graph
ACQUIRE_LIMIT_S = 3.0     # no estimate of the platform by then: abort
CLIMB_M = 1.5             # abort: climb this far above where the drone is
CLIMB_S = 2.0             # and hold for this long (no contact may follow)
ODOM_POSITION_PERIOD_S = 0.1   # [s] odometry position into the EKF this often
ODOM_POSITION_SIGMA_M = 0.05    # [m] with this standard deviation
PLATFORM_VELOCITY_SIGMA = 0.05  # [m/s] the radio's platform velocity
SETTLED_HEIGHT_M = 0.05   # within this of the deck (estimate), in the last SETTLED_WINDOW_S
SETTLED_WINDOW_S = 0.3    # before the planned touchdown or after it, and no longer closing
SETTLED_SPEED_M_S = 0.05  # on it faster than this: the gear is on the deck


IMPACT_HEIGHT_M = 0.10    # within this of the deck (estimate), in the same window, a drop of
IMPACT_SPEED_M_S = 0.12   # the closing speed by this between two odometry samples: contact


def motors_to_idle(est_height_m: float, closing_speed_m_s: float, t: float,
                   touchdown_time: float | None, closing_drop_m_s: float | None = None
                   ) -> bool:
    """The touchdown decision: the gear within CUT_HEIGHT_M of the deck (estimate), or, from
    SETTLED_WINDOW_S before the planned touchdown on (the plan closes at >= its touchdown
    speed there), within SETTLED_HEIGHT_M and no longer closing: the deck has stopped the
    drone (a land detector, for an estimate a few cm off the deck). closing_drop_m_s (the
    closing speed's drop since the previous odometry sample; the ROS supervisor gives it,
    the in-process runner, whose batch figures predate it, does not): in that window and
    within IMPACT_HEIGHT_M, a drop beyond IMPACT_SPEED_M_S is the gear's impact."""
    if est_height_m < CUT_HEIGHT_M:
        return True
    if touchdown_time is None or t <= touchdown_time - SETTLED_WINDOW_S:
        return False
    if closing_drop_m_s is not None and est_height_m < IMPACT_HEIGHT_M and \
            closing_drop_m_s > IMPACT_SPEED_M_S:
        return True
    return est_height_m < SETTLED_HEIGHT_M and closing_speed_m_s < SETTLED_SPEED_M_S
