"""When the drone may begin a landing: the supervisor's answer to the operator's command.

Refused, with the reason, while a landing is under way, the FC is not armed and in
OFFBOARD, its odometry comes slower than the controller's rate (PX4 streams 30 Hz unless the
bridge's request was granted), no platform state has come over the radio within the link
timeout, or the planner has not ticked within its silence limit (still warming up, or dead).
"""
from __future__ import annotations


def landing_refusal(phase_name: str, armed: bool, offboard: bool,
                    platform_report_age_s: float | None, link_timeout_s: float,
                    planner_tick_age_s: float | None, planner_silent_s: float,
                    odometry_rate_hz: float, control_rate_hz: float) -> str | None:
    """None when a landing may begin, else why not. Ages [s] are None when nothing came;
    odometry_rate_hz [Hz] as counted over the last second."""
    if phase_name != "IDLE":
        return f"a landing is under way (phase {phase_name})"
    if not armed:
        return "the FC is not armed"
    if not offboard:
        return "the FC is not in OFFBOARD"
    if odometry_rate_hz < control_rate_hz:
        return (f"odometry at {odometry_rate_hz:.0f} Hz, below the controller's "
                f"{control_rate_hz:.0f} Hz (controller/rate_hz): the FC streams 30 Hz unless "
                "the bridge's request (controller/odometry_rate_hz) is granted")
    if platform_report_age_s is None:
        return "no platform state over the radio yet"
    if platform_report_age_s > link_timeout_s:
        return (f"no platform state over the radio for {platform_report_age_s:.2f} s "
                f"(> {link_timeout_s} s)")
    if planner_tick_age_s is None:
        return "the planner is cold (no tick yet)"
    if planner_tick_age_s > planner_silent_s:
        return f"the planner is silent ({planner_tick_age_s:.2f} s since its last tick)"
    return None
