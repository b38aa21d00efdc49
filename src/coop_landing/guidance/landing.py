"""The touchdown decision: when the motors go to idle (thresholds in config/supervisor.yaml,
why each value: docs/HISTORY.md). cut_height_m 0.01: the gear touches at ~8 mm by this
measure (its geometry); from 3 cm the drone fell onto the deck at 0.6 m/s, at 0 it bounced.
aim_below_m 0.02 (the plan's touchdown point into the deck): 3 cm made contact 0.2 s early,
0.15 m/s faster along the normal; 1 cm left too little room for the estimate's error."""
from __future__ import annotations

from coop_landing.config import SupervisorConfig


def motors_to_idle(rules: SupervisorConfig, est_height_m: float, closing_speed_m_s: float,
                   t: float, touchdown_time: float | None,
                   closing_drop_m_s: float | None = None) -> bool:
    """The gear within cut_height_m of the deck (estimate), or, from settled_window_s before
    the planned touchdown on (the plan closes at >= its touchdown speed there), within
    settled_height_m and closing slower than settled_speed_m_s: the deck has stopped the
    drone (a land detector, for an estimate a few cm off the deck). closing_drop_m_s (the
    closing speed's drop since the previous odometry sample): in that window and within
    impact_height_m, a drop beyond impact_speed_m_s is the gear's impact."""
    r = rules
    if est_height_m < r.cut_height_m:
        return True
    if touchdown_time is None or t <= touchdown_time - r.settled_window_s:
        return False
    if closing_drop_m_s is not None and est_height_m < r.impact_height_m and \
            closing_drop_m_s > r.impact_speed_m_s:
        return True
    return est_height_m < r.settled_height_m and closing_speed_m_s < r.settled_speed_m_s
