"""guidance/readiness.py: every refusal of the landing command, in order, and the yes."""
import pytest

from coop_landing.guidance.readiness import landing_refusal

READY = dict(phase_name="IDLE", armed=True, offboard=True, platform_report_age_s=0.05,
             link_timeout_s=1.0, planner_tick_age_s=0.05, planner_silent_s=1.0,
             odometry_rate_hz=120.0, control_rate_hz=100.0)


def test_ready_is_accepted():
    assert landing_refusal(**READY) is None


@pytest.mark.parametrize("change, reason", [
    ({"phase_name": "APPROACH"}, "a landing is under way (phase APPROACH)"),
    ({"armed": False}, "not armed"),
    ({"offboard": False}, "not in OFFBOARD"),
    ({"odometry_rate_hz": 30.0}, "odometry at 30 Hz, below the controller's 100 Hz"),
    ({"platform_report_age_s": None}, "no platform state over the radio yet"),
    ({"platform_report_age_s": 1.5}, "no platform state over the radio for 1.50 s"),
    ({"planner_tick_age_s": None}, "the planner is cold"),
    ({"planner_tick_age_s": 2.0}, "the planner is silent (2.00 s"),
])
def test_each_refusal_names_its_reason(change, reason):
    assert reason in landing_refusal(**{**READY, **change})
