"""Supervisor decisions against closed-form deck kinematics (rate limit 0.6 rad/s, delay
0.2 s, config/platform.yaml) and its bookkeeping."""
import math
from dataclasses import replace

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.estimation.estimate import Estimate
from coop_landing.guidance.reference import persistence, platform_for_plan
from coop_landing.guidance.supervisor import (
    DeckReport,
    OdometryJumpDetector,
    Phase,
    Supervisor,
)
from coop_landing.link.mavlink import VehicleOdometry
from coop_landing.planning.plan import Feasibility, Plan, PlanKind, PlatformState

CONFIG = load_config()
PLATFORM, RULES = CONFIG.platform, CONFIG.supervisor
COMMIT_SIGMA_M, DECK_MISMATCH_RAD = RULES.commit_sigma_m, RULES.deck_mismatch_rad
GO_AROUND_MIN_HEIGHT_M = RULES.go_around_min_height_m
GO_AROUND_LAG_S, GO_AROUND_BRAKE_M_S2 = RULES.go_around_lag_s, RULES.go_around_brake_m_s2
RATE, DELAY = PLATFORM.tilt_rate_max_rad_s, PLATFORM.actuation_delay_s
TARGET = math.radians(-15.0)


def supervisor_with(*reports):
    s = Supervisor(PLATFORM, RULES)
    for r in reports:
        s.deck.update(r)
    return s


def test_a_still_deck_is_given_delay_plus_travel():
    need = DELAY + (abs(TARGET) - DECK_MISMATCH_RAD) / RATE      # just reaches the tolerance
    s = supervisor_with(DeckReport(10.0, 0.0, 0.0, 0.0))          # no target taken yet
    assert s.commit_blocker(10.0 + need + 0.01, TARGET, 0.01) is None
    reason = s.commit_blocker(10.0 + need - 0.05, TARGET, 0.01)
    assert reason is not None and "cannot reach its target -15.0 deg" in reason


def test_a_moving_deck_is_judged_at_its_reported_rate():
    slow = 0.1 * RATE
    s = supervisor_with(DeckReport(10.0, -0.1, -slow, TARGET))
    left = (abs(TARGET) - 0.1) / slow
    assert s.commit_blocker(10.0 + left, TARGET, 0.01) is None
    assert s.commit_blocker(10.0 + 0.5 * left, TARGET, 0.01) is not None


def test_a_deck_that_took_its_target_and_never_moved_is_not_moving():
    s = supervisor_with(DeckReport(10.0, 0.0, 0.0, TARGET),
                        DeckReport(10.0 + DELAY + 0.2, 0.0, 0.0, TARGET))
    reason = s.commit_blocker(20.0, TARGET, 0.01)                 # time enough, but stuck
    assert reason is not None and reason.startswith("deck not moving")


def test_uncertain_relative_position_blocks_the_commit():
    s = supervisor_with(DeckReport(10.0, TARGET, 0.0, TARGET))
    assert s.commit_blocker(11.0, TARGET, COMMIT_SIGMA_M * 0.5) is None
    assert "too uncertain" in s.commit_blocker(11.0, TARGET, COMMIT_SIGMA_M * 2)


def test_an_odometry_off_the_estimators_drone_position_blocks_the_commit():
    """The motor cut judges the height from the odometry and the platform estimate: an
    odometry that has wandered off the EKF's drone position moves that height with it."""
    s = supervisor_with(DeckReport(10.0, TARGET, 0.0, TARGET))
    limit = RULES.odometry_offset_max_m
    assert s.commit_blocker(11.0, TARGET, 0.01, odometry_offset_m=0.5 * limit) is None
    reason = s.commit_blocker(11.0, TARGET, 0.01, odometry_offset_m=2.0 * limit)
    assert "off the estimator's drone position" in reason
    assert s.commit_blocker(11.0, TARGET, 0.01, odometry_offset_m=math.nan) is not None


def test_below_the_decision_height_the_estimate_is_checked_before_the_commit():
    # The decision height: floor + lag + stopping distance, in closed form.
    c = 2.0
    dh = GO_AROUND_MIN_HEIGHT_M + c * GO_AROUND_LAG_S + c**2 / (2 * GO_AROUND_BRAKE_M_S2)
    assert Supervisor(PLATFORM, RULES).decision_height(c) == pytest.approx(dh, abs=1e-12)
    assert Supervisor(PLATFORM, RULES).decision_height(-1.0) == GO_AROUND_MIN_HEIGHT_M    # climbing
    # Checked: committed (above the go-around floor), or below the decision height.
    assert Supervisor(PLATFORM, RULES).check_due(True, 2.0, c)
    assert not Supervisor(PLATFORM, RULES).check_due(False, dh + 0.01, c)
    assert Supervisor(PLATFORM, RULES).check_due(False, dh - 0.01, c)
    assert not Supervisor(PLATFORM, RULES).check_due(False, dh - 0.01, 0.5)   # slow: lower
    assert not Supervisor(PLATFORM, RULES).check_due(True, GO_AROUND_MIN_HEIGHT_M - 0.01, c)
    assert not Supervisor(PLATFORM, RULES).check_due(False, GO_AROUND_MIN_HEIGHT_M - 0.01, c)
    # Before the commit only the estimate counts: a deck that cannot make it yet is the
    # commit's business (it may still be given time by a replan).
    s = supervisor_with(DeckReport(10.0, 0.0, 0.0, 0.0))
    assert s.commit_blocker(10.3, TARGET, 0.01, committed=True) is not None
    assert s.commit_blocker(10.3, TARGET, 0.01, committed=False) is None
    assert "too uncertain" in s.commit_blocker(10.3, TARGET, COMMIT_SIGMA_M * 2,
                                               committed=False)


def test_second_go_around_with_an_unmoved_level_deck_falls_back_to_level():
    s = supervisor_with(DeckReport(10.0, 0.0, 0.0, TARGET))
    s.going_around(10.5, "first")
    assert not s.level_fallback and s.phase is Phase.GO_AROUND
    s.going_around(13.0, "second")
    assert s.level_fallback and s.go_arounds == 2
    moved = supervisor_with(DeckReport(10.0, 0.0, 0.0, TARGET))
    moved.going_around(10.5, "first")
    moved.deck.update(DeckReport(12.0, -0.2, -0.5, TARGET))
    moved.going_around(13.0, "second")
    assert not moved.level_fallback


def test_transitions_are_recorded_once_with_reasons():
    s = Supervisor(PLATFORM, RULES)
    s.to(1.0, Phase.ACQUIRE, "landing command")
    s.to(1.1, Phase.ACQUIRE, "again")
    s.to(1.2, Phase.APPROACH, "plan 1")
    assert [t.phase for t in s.history] == [Phase.ACQUIRE, Phase.APPROACH]
    assert s.reasons[1] == "1.20 s APPROACH: plan 1"


def test_odometry_jump_against_its_own_velocity():
    d = OdometryJumpDetector(RULES.odom_jump_m)
    v = np.array([2.0, 0.0, 0.0])

    def od(t, x):
        return VehicleOdometry(t, np.array([x, 0.0, 5.0]), v, np.eye(3), np.zeros(3))

    assert not d.jumped(od(0.0, 0.0))
    assert not d.jumped(od(0.01, 0.02))          # moved as its velocity says
    assert d.jumped(od(0.02, 0.04 + 0.5))        # half a metre more
    assert d.last_jump_m == pytest.approx(0.5)


def planned_for(v_td, touchdown_time=10.0):
    """A cooperative plan whose platform was to be at v_td at touchdown_time (only the
    fields the departure check reads)."""
    return Plan(PlanKind.COOPERATIVE, "ok", 1, touchdown_time - 2.0, 2.0, 0.0, 0.0,
                np.array([0.0, 2.0]), np.zeros((1, 6, 3)), np.zeros(3), np.zeros(3),
                np.zeros(3), Feasibility.FEASIBLE, platform_velocity=np.asarray(v_td, float))


def platform(v, a):
    return PlatformState(np.zeros(3), np.asarray(v, float), np.asarray(a, float))


PERSISTENCE_S = CONFIG.planner.platform_accel_persistence_s


def test_a_platform_on_its_planned_motion_has_not_departed():
    sup = Supervisor(CONFIG.platform, RULES)
    plan = planned_for([1.0, 0.0, 0.0])
    assert sup.departure(9.6, plan, platform([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]),
                         PERSISTENCE_S) is None
    # A plan that does not say what it was made for is not judged.
    assert sup.departure(9.6, replace(plan, platform_velocity=None),
                         platform([3.0, 0.0, 0.0], [2.0, 0.0, 0.0]), PERSISTENCE_S) is None


def test_a_platform_braking_to_a_stop_as_planned_has_not_departed():
    """The stop-and-go brake (1 m/s^2) from 0.4 m/s, planned 0.65 s before the touchdown
    through platform_for_plan: along its true motion (stopped after 0.4 s) the check finds
    the platform where the plan has it, every 10 ms to the touchdown."""
    sup = Supervisor(CONFIG.platform, RULES)
    touchdown, t0 = 10.0, 9.35
    est = Estimate(t0, np.zeros(3), np.array([0.4, 0.0, 0.0]), 0.0, 0.02, 0.02, t0,
                   a=np.array([-1.0, 0.0, 0.0]))
    made = platform_for_plan(est, t0, planned_for(np.zeros(3), touchdown),
                             PERSISTENCE_S)
    T = touchdown - t0
    plan = planned_for(made.v_world + made.a_world * T, touchdown)
    np.testing.assert_allclose(plan.platform_velocity, 0.0, atol=1e-12)
    for t in np.arange(t0, touchdown, 0.01):
        v = 0.4 - (t - t0)
        v, a = (v, -1.0) if v > 1e-9 else (0.0, 0.0)
        assert sup.departure(t, plan, platform([v, 0.0, 0.0], [a, 0.0, 0.0]),
                             PERSISTENCE_S) is None, t


def test_a_platform_that_speeds_up_or_brakes_off_the_plan_has_departed():
    sup = Supervisor(CONFIG.platform, RULES)
    plan = planned_for([1.0, 0.0, 0.0])
    dv = RULES.platform_departure_m_s
    # Faster by a little more than the limit at the planned touchdown (a = 0 still).
    reason = sup.departure(9.6, plan, platform([1.0 + 1.05 * dv, 0.0, 0.0], [0.0, 0.0, 0.0]),
                           PERSISTENCE_S)
    assert reason is not None and "velocity at touchdown" in reason
    assert sup.departure(9.6, plan, platform([1.0 + 0.95 * dv, 0.0, 0.0], [0.0, 0.0, 0.0]),
                         PERSISTENCE_S) is None
    # Braking the plan did not have: 0.2 m/s braking at 1 m/s^2 0.4 s before touchdown is
    # predicted to stop (not to reverse), 1.0 m/s off a plan for 1.0 m/s.
    reason = sup.departure(9.6, plan, platform([0.2, 0.0, 0.0], [-1.0, 0.0, 0.0]),
                           PERSISTENCE_S)
    assert reason is not None and "1.00 m/s off" in reason
    # The same braking from 1.0 m/s with 0.4 s left: 1.0 - 0.4 * persistence(0.4) * 1.0.
    expected = 0.4 * persistence(0.4, PERSISTENCE_S)
    reason = sup.departure(9.6, plan, platform([1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]),
                           PERSISTENCE_S)
    assert f"{expected:.2f} m/s off" in reason
