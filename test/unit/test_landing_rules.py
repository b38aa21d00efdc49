"""The landing rules shared by the in-process runner and the ROS nodes, against closed-form
truths: the motor cut and land detector, the deck's levelling on radio silence, the late
deck at the commit, the go-around goal, the landing window's end, the plan reference."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.control.deck import link_lost_before_touchdown
from coop_landing.guidance.landing import motors_to_idle
from coop_landing.guidance.reference import go_around_goal, plan_reference, window_end
from coop_landing.guidance.supervisor import DeckReport, Supervisor
from coop_landing.planning.plan import Feasibility, Plan, PlanKind, PlatformState

CONFIG = load_config()
PLATFORM, RULES = CONFIG.platform, CONFIG.supervisor
CUT_HEIGHT_M, SETTLED_HEIGHT_M = RULES.cut_height_m, RULES.settled_height_m
SETTLED_SPEED_M_S, SETTLED_WINDOW_S = RULES.settled_speed_m_s, RULES.settled_window_s
DECK_START_TOLERANCE_S = RULES.deck_start_tolerance_s
GO_AROUND_BACK_M, GO_AROUND_UP_M = RULES.go_around_back_m, RULES.go_around_up_m
GO_AROUND_S, GO_AROUND_SPEED_M_S = RULES.go_around_s, RULES.go_around_speed_m_s
RATE, DELAY = PLATFORM.tilt_rate_max_rad_s, PLATFORM.actuation_delay_s
MARGIN = CONFIG.deck_control.track_margin_s


def test_motors_cut_at_the_height_or_when_the_deck_has_stopped_the_drone():
    assert motors_to_idle(RULES, CUT_HEIGHT_M - 1e-4, 0.3, 0.0, None)
    assert not motors_to_idle(RULES, CUT_HEIGHT_M + 1e-4, 0.3, 0.0, None)
    td = 10.0
    resting = (SETTLED_HEIGHT_M - 0.01, SETTLED_SPEED_M_S - 0.01)
    assert motors_to_idle(RULES, *resting, td - SETTLED_WINDOW_S + 0.01, td)
    assert not motors_to_idle(RULES, *resting, td - SETTLED_WINDOW_S - 0.01, td)   # too early
    assert not motors_to_idle(RULES, SETTLED_HEIGHT_M - 0.01, 0.15, td, td)        # still closing
    assert not motors_to_idle(RULES, SETTLED_HEIGHT_M + 0.01, 0.0, td, td)         # too high


def test_the_deck_levels_only_when_the_silence_ran_out_before_the_touchdown():
    timeout = CONFIG.radio.link_timeout_s
    # Last plan 0.6 s before the touchdown (the drone committed): never levels under it.
    assert not link_lost_before_touchdown(20.0, 10.0, 9.4, CONFIG)
    # The radio died 3 s before the touchdown: levels once the timeout ran out, and stays.
    assert not link_lost_before_touchdown(7.0 + timeout - 0.01, 10.0, 7.0, CONFIG)
    assert link_lost_before_touchdown(7.0 + timeout + 0.01, 10.0, 7.0, CONFIG)
    assert link_lost_before_touchdown(30.0, 10.0, 7.0, CONFIG)
    assert not link_lost_before_touchdown(30.0, None, 7.0, CONFIG)
    off = SimpleNamespace(deck_control=SimpleNamespace(level_on_link_loss=False),
                          radio=CONFIG.radio)
    assert not link_lost_before_touchdown(30.0, 10.0, 7.0, off)


def test_a_deck_that_should_already_track_but_reports_no_target_is_late():
    target = math.radians(-15.0)
    touchdown = 10.0
    start = touchdown - DELAY - abs(target) / RATE - MARGIN      # when tracking must begin
    s = Supervisor(PLATFORM, RULES, MARGIN)
    s.deck.update(DeckReport(start + DECK_START_TOLERANCE_S - 0.01, 0.0, 0.0, 0.0))
    assert s.commit_blocker(touchdown, target, 0.01) is None
    s.deck.update(DeckReport(start + DECK_START_TOLERANCE_S + 0.01, 0.0, 0.0, 0.0))
    reason = s.commit_blocker(touchdown, target, 0.01)
    assert reason is not None and reason.startswith("deck not tracking")
    # Without the margin (the old rule) the same report still passes: time is left.
    old = Supervisor(PLATFORM, RULES)
    old.deck.update(DeckReport(start + DECK_START_TOLERANCE_S + 0.01, 0.0, 0.0, 0.0))
    assert old.commit_blocker(touchdown, target, 0.01) is None


def test_go_around_goal_is_behind_and_above_where_the_deck_will_be():
    platform = PlatformState(np.array([3.0, 1.0, 0.6]), np.array([0.0, 2.0, 0.0]),
                             heading_rad=math.pi / 2)
    drone = np.array([3.0, 0.9, 1.0])
    goal, T = go_around_goal(RULES, drone, platform)
    rel_goal = np.array([0.0, -GO_AROUND_BACK_M, GO_AROUND_UP_M])
    expected_T = max(GO_AROUND_S, float(np.linalg.norm(rel_goal - (drone - platform.p_deck_world)))
                     / GO_AROUND_SPEED_M_S)
    assert pytest.approx(expected_T) == T
    np.testing.assert_allclose(goal, platform.p_deck_world + platform.v_world * T + rel_goal,
                               atol=1e-12)


def test_window_end_keeps_the_deck_rear_edge_in_the_lane():
    assert window_end(5.0, 12.0, np.array([2.0, 0.0, 0.0]), 0.6) == pytest.approx(
        5.0 + (12.0 - 0.3) / 2.0)
    assert window_end(5.0, 0.1, np.array([2.0, 0.0, 0.0]), 0.6) == pytest.approx(5.0)
    assert window_end(5.0, None, np.array([2.0, 0.0, 0.0]), 0.6) is None
    assert window_end(5.0, 12.0, np.array([0.05, 0.0, 0.0]), 0.6) is None


def straight_plan(t0=1.0, t_f=2.0, v=1.0):
    """p(t) = [v (t - t0), 0, 5], one segment."""
    coeffs = np.zeros((1, 6, 3))
    coeffs[0, 0, 2] = 5.0
    coeffs[0, 1, 0] = v
    return Plan(PlanKind.COOPERATIVE, "ok", 1, t0, t_f, -0.2, 0.0, np.array([0.0, t_f]),
                coeffs, np.array([v * t_f, 0, 0.6]), np.array([v, 0, 0]), np.array([0, 0, 0.0]),
                Feasibility.FEASIBLE)


def test_plan_reference_samples_then_descends_along_the_deck_normal():
    plan = straight_plan()
    platform = PlatformState(np.array([4.0, 0.0, 0.6]), np.array([1.0, 0.0, 0.0]))
    normal = np.array([math.sin(0.3), 0.0, math.cos(0.3)])
    r = plan_reference(2.0, plan, platform, normal, 0.15, 0.05, 0.15, 0.05)
    np.testing.assert_allclose(r.p, [1.0, 0.0, 5.0])
    np.testing.assert_allclose(r.v, [1.0, 0.0, 0.0])
    past = plan_reference(3.5, plan, platform, normal, 0.15, 0.05, 0.15, 0.05)
    np.testing.assert_allclose(past.p, platform.p_deck_world + normal * (0.15 - 0.05))
    np.testing.assert_allclose(past.v, platform.v_world - 0.15 * normal)
