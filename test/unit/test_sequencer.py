"""The landing sequencer (guidance/sequencer.py) with no world and no ROS: every phase
transition and every abort and go-around reason of docs/FAULTS.md, driven by synthetic
odometry, estimates and plans. Geometry: the deck's centre moves along +x at 1 m/s at
height 0.6 m; the gear is GEAR below the drone's centre."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.control.offboard import Reference
from coop_landing.estimation.estimate import Estimate, PlatformReport
from coop_landing.guidance.sequencer import (
    FlightCommand,
    LandingSequencer,
    closes_window,
    may_replan,
    replan_from,
    takes_plan,
)
from coop_landing.guidance.supervisor import Phase
from coop_landing.link.mavlink import VehicleOdometry
from coop_landing.planning.plan import Feasibility, Plan, PlanKind, PlanStatus

CONFIG = load_config()
RULES = CONFIG.supervisor
ACQUIRE_LIMIT_S, CLIMB_M, CUT_HEIGHT_M = RULES.acquire_limit_s, RULES.climb_m, RULES.cut_height_m
HOLD_FLOWN_S, LANDED_DWELL_S = RULES.hold_flown_s, RULES.landed_dwell_s
ODOMETRY_TOO_OLD_S, PLANNER_SILENT_S = RULES.odometry_too_old_s, RULES.planner_silent_s
COMMIT_S, COMMIT_SIGMA_M = RULES.commit_s, RULES.commit_sigma_m
GEAR = CONFIG.quadrotor.gear_height_m
LINK_TIMEOUT = CONFIG.radio.link_timeout_s
V = np.array([1.0, 0.0, 0.0])
DECK_Z = 0.6
TARGET = math.radians(-15.0)


def deck_at(t):
    return np.array([t, 0.0, DECK_Z])


def odometry(t, height, v=None, dx=-1.0):
    """The drone `height` [m] of gear above the deck, dx [m] behind its centre."""
    v = V if v is None else np.asarray(v, float)
    p = deck_at(t) + np.array([dx, 0.0, GEAR + height])
    return VehicleOdometry(t, p, v, np.eye(3), np.zeros(3))


def estimate(t, sigma=0.01, report_t=None, lane=None, pitch=0.0):
    return Estimate(t, deck_at(t), V.copy(), 0.0, sigma, 0.02,
                    t if report_t is None else report_t, pitch, 0.0, pitch, lane)


def report(t, pitch, rate, target):
    """The platform's radio report with this deck (pitch [rad], rate [rad/s], target)."""
    return PlatformReport(t, deck_at(t), V.copy(), 0.0, pitch, rate, target, None, 1.5, 0.05)


def plan(t0, t_f=3.0, kind=PlanKind.COOPERATIVE, reason="ok", target=TARGET, sequence=1,
         status=None):
    coeffs = np.zeros((1, 6, 3))
    coeffs[0, 0] = deck_at(t0) + np.array([-3.0, 0.0, 3.0])
    coeffs[0, 1, 0] = 2.0
    return Plan(kind, reason, sequence, t0, t_f, target, 0.0, np.array([0.0, t_f]), coeffs,
                deck_at(t0 + t_f), V.copy(), np.zeros(3), Feasibility.FEASIBLE,
                deck_target_rad=target, status=status or (
                    PlanStatus.OK if kind is PlanKind.COOPERATIVE else PlanStatus.HOLD))


def sequencer(commit_checks=True):
    return LandingSequencer(CONFIG, commit_checks=commit_checks)


def approaching(t_command=0.0, t_plan=0.5, t_f=3.0):
    s = sequencer()
    s.command(t_command)
    assert s.on_plan(t_plan, plan(t_plan, t_f))
    return s


def phases(s):
    return [tr.phase for tr in s.sup.history]


def test_idle_does_nothing_until_the_landing_command():
    s = sequencer()
    step = s.step(1.0, odometry(1.0, 3.0), estimate(1.0), 1.0)
    assert step.phase is Phase.IDLE and not step.motors_cut
    s.command(2.0)
    assert s.phase is Phase.ACQUIRE and s.reason == "landing command"


def test_no_estimate_by_the_acquire_limit_is_target_lost():
    s = sequencer()
    s.command(0.0)
    assert s.step(ACQUIRE_LIMIT_S - 0.01, odometry(2.9, 3.0), None, 2.9).phase is Phase.ACQUIRE
    step = s.step(ACQUIRE_LIMIT_S + 0.01, odometry(3.01, 3.0), None, 3.0)
    assert step.phase is Phase.ABORT and step.outcome == "target_lost"
    assert "no platform estimate" in step.reason


def test_a_cooperative_plan_starts_the_approach_and_counts_as_a_replan():
    s = approaching()
    assert s.phase is Phase.APPROACH and s.replans == 1
    assert s.reason.startswith("plan 1: touchdown in 3.00 s")
    # The planner's choice: a hold does not replace a cooperative plan, another one does.
    assert not takes_plan(plan(0.6, kind=PlanKind.HOLD, reason="infeasible"), s.plan)
    assert takes_plan(plan(0.7, sequence=2), s.plan)
    assert s.on_plan(0.7, plan(0.7, sequence=2)) and s.replans == 2


def test_the_planner_closing_the_window_aborts():
    s = approaching()
    window = plan(0.9, kind=PlanKind.HOLD, reason="landing window closes before the touchdown",
                  status=PlanStatus.WINDOW_MISSED)
    assert closes_window(window)
    # The status decides, not the words of the reason.
    assert not closes_window(plan(0.9, kind=PlanKind.HOLD, reason="window cleaning"))
    s.window_closing(0.9, window.reason)
    assert s.phase is Phase.ABORT and s.outcome == "aborted"
    assert "landing window closing" in s.reason


def test_a_dynamically_infeasible_first_plan_is_held_then_replanned():
    """No cooperative plan yet and the planner's first answer is a hold because no curve
    meets the limits: the hold is flown (there is nothing else), the landing stays in
    ACQUIRE (no approach on a plan that is not flown), and replanning resumes once the
    hold is flown to within hold_flown_s of its end."""
    s = sequencer()
    s.command(0.0)
    hold = plan(0.5, t_f=1.5, kind=PlanKind.HOLD, reason="stage two: no curve meets the limits",
                status=PlanStatus.DYNAMICALLY_INFEASIBLE)
    assert takes_plan(hold, s.plan) and s.on_plan(0.5, hold)
    assert s.phase is Phase.ACQUIRE and s.replans == 0
    assert not closes_window(hold)
    assert not may_replan(RULES, 0.6, s.phase, s.plan)
    assert may_replan(RULES, 2.0 - HOLD_FLOWN_S + 0.01, s.phase, s.plan)


def test_the_lane_running_out_is_window_missed():
    s = approaching()
    step = s.step(1.0, odometry(1.0, 3.0), estimate(1.0, lane=0.0), 1.0)
    assert step.phase is Phase.ABORT and step.outcome == "window_missed"


def test_an_odometry_jump_aborts():
    s = approaching()
    s.step(1.0, odometry(1.0, 3.0), estimate(1.0), 1.0)
    jumped = odometry(1.01, 3.0)
    jumped = VehicleOdometry(jumped.t, jumped.p + np.array([0.5, 0.0, 0.0]), jumped.v,
                             jumped.R, jumped.omega_body)
    step = s.step(1.01, jumped, estimate(1.01), 1.01)
    assert step.phase is Phase.ABORT and "odometry jump" in step.reason


def test_a_stale_radio_aborts_before_the_cut_only():
    s = approaching()
    old = 1.5 - LINK_TIMEOUT - 0.05
    step = s.step(1.5, odometry(1.5, 3.0), estimate(1.5, report_t=old), 1.5)
    assert step.phase is Phase.ABORT and "radio link stale" in step.reason
    # Unilateral sensing has no radio: no report, no staleness.
    u = approaching()
    assert u.step(1.5, odometry(1.5, 3.0), estimate(1.5, report_t=None), 1.5).phase \
        is Phase.APPROACH


@pytest.mark.parametrize("go_around_first", [False, True])
def test_a_silent_planner_aborts_in_the_approach_and_in_a_go_around(go_around_first):
    s = approaching()
    t = 1.0
    if go_around_first:
        s.sup.going_around(t, "test")
    step = s.step(0.5 + PLANNER_SILENT_S + 0.05, odometry(1.6, 3.0), estimate(1.6), 0.5)
    assert step.phase is Phase.ABORT and "planner silent" in step.reason


def test_commit_with_a_matched_deck_and_a_known_position():
    s = approaching(t_f=3.0)                        # touchdown at 3.5 s
    t = 3.5 - COMMIT_S + 0.05
    s.on_deck_report(report(t, TARGET, 0.0, TARGET))
    step = s.step(t, odometry(t, 0.5, v=[1.0, 0.0, -0.5]), estimate(t, pitch=TARGET), t)
    assert step.phase is Phase.COMMIT and step.go_around is None
    assert not may_replan(RULES, t, step.phase, s.plan)


def test_an_uncertain_position_below_the_decision_height_goes_around_and_replans():
    s = approaching(t_f=3.0)
    t = 2.0                                          # 1.5 s out: not committed yet
    od = odometry(t, 0.3, v=[1.0, 0.0, -1.0])        # below the decision height at 1 m/s
    step = s.step(t, od, estimate(t, sigma=COMMIT_SIGMA_M + 0.01), t)
    assert step.phase is Phase.GO_AROUND and "too uncertain" in step.go_around
    assert s.plan is None and s.plan_before_go_around is not None
    # A plan the planner made before the go-around is superseded by it.
    assert not s.on_plan(t + 0.01, plan(t - 0.01))
    hold = plan(t, t_f=1.5, kind=PlanKind.HOLD, reason="go-around")
    assert s.on_plan(t + 0.01, hold) and s.phase is Phase.GO_AROUND
    assert not may_replan(RULES, t + 0.5, s.phase, s.plan)                   # fly the hold first
    assert may_replan(RULES, t + 1.5 - HOLD_FLOWN_S + 0.01, s.phase, s.plan)
    assert s.on_plan(t + 1.3, plan(t + 1.3, sequence=2))
    assert phases(s)[-2:] == [Phase.GO_AROUND, Phase.APPROACH]


def test_a_platform_that_speeds_up_under_the_committed_plan_goes_around():
    """The plan was made for the platform at 1 m/s at its touchdown; the estimate now says
    it goes 1 m/s faster by then than that by more than platform_departure_m_s."""
    import dataclasses
    s = sequencer()
    s.command(0.0)
    made_for = dataclasses.replace(plan(0.5, 3.0), platform_velocity=V.copy())
    assert s.on_plan(0.5, made_for)
    t = 3.5 - COMMIT_S + 0.05
    s.on_deck_report(report(t, TARGET, 0.0, TARGET))
    od = odometry(t, 0.5, v=[1.0, 0.0, -0.5])
    same = s.step(t, od, estimate(t, pitch=TARGET), t)
    assert same.phase is Phase.COMMIT and same.go_around is None
    faster = dataclasses.replace(estimate(t + 0.01, pitch=TARGET),
                                 v=V + [RULES.platform_departure_m_s + 0.02, 0.0, 0.0])
    step = s.step(t + 0.01, od, faster, t + 0.01)
    assert step.phase is Phase.GO_AROUND and "platform left the plan" in step.go_around


def test_a_deck_that_cannot_reach_its_target_goes_around():
    s = approaching(t_f=3.0)
    t = 3.5 - COMMIT_S + 0.05
    s.on_deck_report(report(t, 0.0, 0.0, 0.0))          # still level, no target taken
    step = s.step(t, odometry(t, 0.5, v=[1.0, 0.0, -0.5]), estimate(t), t)
    assert step.phase is Phase.GO_AROUND
    assert "cannot reach its target" in step.go_around or "not tracking" in step.go_around


def test_a_deck_that_never_moves_goes_around_twice_then_plans_level():
    s = approaching(t_f=3.0)
    t = 3.5 - COMMIT_S + 0.05
    s.on_deck_report(report(t - 1.0, 0.0, 0.0, TARGET))   # took the target 1 s ago
    s.on_deck_report(report(t, 0.0, 0.0, TARGET))
    step = s.step(t, odometry(t, 0.5, v=V), estimate(t), t)
    assert "deck not moving" in step.go_around and not s.sup.level_fallback
    t2 = t + 3.0
    assert s.on_plan(t2 - 2.9, plan(t2 - 2.9, t_f=3.0, sequence=2))
    s.on_deck_report(report(t2, 0.0, 0.0, TARGET))
    step = s.step(t2 + 0.1, odometry(t2 + 0.1, 0.5, v=V), estimate(t2 + 0.1),
                  t2 + 0.1)
    assert step.go_around is not None and s.sup.level_fallback
    assert "next: level touchdown" in s.reason


def test_unilateral_sequencing_has_no_commit_checks():
    s = sequencer(commit_checks=False)
    s.command(0.0)
    s.on_plan(0.5, plan(0.5))
    t = 2.0
    step = s.step(t, odometry(t, 0.3, v=[1.0, 0.0, -1.0]), estimate(t, sigma=0.5), t)
    assert step.go_around is None and step.phase is Phase.APPROACH


def test_motors_cut_at_the_deck_then_landed_after_the_dwell():
    s = approaching(t_f=3.0)
    t = 3.5
    s.on_deck_report(report(t, TARGET, 0.0, TARGET))
    step = s.step(t, odometry(t, CUT_HEIGHT_M / 2, v=V), estimate(t), t)
    assert step.phase is Phase.TOUCHDOWN and step.motors_cut
    assert "motors to idle" in step.reason
    assert not s.on_plan(t + 0.1, plan(t + 0.1, sequence=3))      # no plan after the cut
    # Stale radio after the cut is no abort: the drone may sit on the deck idle.
    late = t + LINK_TIMEOUT + 0.5
    k = 0
    while s.phase is not Phase.LANDED and k < 300:
        tk = t + 0.01 * (k + 1)
        s.step(tk, odometry(tk, 0.0), estimate(tk, report_t=t), tk)
        k += 1
    assert s.phase is Phase.LANDED
    assert 0.01 * k == pytest.approx(LANDED_DWELL_S, abs=0.02)
    assert late > t and s.outcome is None


def test_an_impact_in_the_touchdown_window_cuts_the_motors():
    s = approaching(t_f=3.0)
    t = 3.45                                        # within the settled window
    s.step(t, odometry(t, 0.06, v=[1.0, 0.0, -0.4]), estimate(t), t)
    assert not s.cut
    step = s.step(t + 0.01, odometry(t + 0.01, 0.055, v=[1.0, 0.0, -0.1]), estimate(t + 0.01),
                  t + 0.01)
    assert step.motors_cut and step.phase is Phase.TOUCHDOWN


def test_replan_gating_and_start_state():
    p = plan(1.0, t_f=3.0)
    assert may_replan(RULES, 2.0, Phase.APPROACH, p)
    assert not may_replan(RULES, 4.0 - COMMIT_S + 0.01, Phase.APPROACH, p)     # committed
    assert not may_replan(RULES, 2.0, Phase.TOUCHDOWN, p)
    assert takes_plan(plan(2.0, kind=PlanKind.HOLD), None)
    od = odometry(2.0, 3.0)
    assert replan_from(RULES, 2.0 + ODOMETRY_TOO_OLD_S + 0.01, p, od) is None
    far = VehicleOdometry(2.0, od.p + np.array([0.0, 0.0, 2.0]), od.v, od.R, od.omega_body)
    start = replan_from(RULES, 2.05, p, far)          # off the plan: from the odometry, carried
    np.testing.assert_allclose(start.p_world, far.p + far.v * 0.05)


def test_flight_command_per_phase():
    f = FlightCommand(CONFIG)
    hold = Reference.hold(np.array([1.0, 2.0, 3.0]))
    od = odometry(1.0, 2.0)
    p = plan(0.5)
    est = estimate(1.0)
    assert f.reference(1.0, Phase.ACQUIRE, od, None, est, hold) == (hold, False)
    ref, cut = f.reference(1.0, Phase.APPROACH, od, p, est, hold)
    np.testing.assert_allclose(ref.p, p.sample(1.0)[0]) and not cut
    ref, cut = f.reference(1.0, Phase.TOUCHDOWN, od, p, est, hold)
    assert cut
    climb, cut = f.reference(1.0, Phase.ABORT, od, p, est, hold)
    np.testing.assert_allclose(climb.p, od.p + np.array([0.0, 0.0, CLIMB_M]))
    later = odometry(2.0, 5.0)
    assert f.reference(2.0, Phase.ABORT, later, p, est, hold)[0] is climb    # holds it


def test_no_camera_fix_by_the_fix_limit_is_target_lost():
    """An estimate that only the AGV's GNSS placed (metre-level sigma) never lands: the
    drone flies toward it (acquisition holds), but without a camera's fix by
    acquire_fix_limit_s after the command it aborts."""
    s = sequencer()
    s.command(0.0)
    gnss = RULES.acquire_sigma_m + 1.0
    limit = RULES.acquire_fix_limit_s
    t = limit - 0.01
    step = s.step(t, odometry(t, 3.0), estimate(t, sigma=gnss), t)
    assert step.phase is Phase.ACQUIRE and not s.fixed
    t = limit + 0.01
    step = s.step(t, odometry(t, 3.0), estimate(t, sigma=gnss), t)
    assert step.phase is Phase.ABORT and step.outcome == "target_lost"
    assert "no camera fix" in step.reason


def test_before_a_camera_fix_the_plan_is_a_hold_to_where_the_cameras_see():
    from coop_landing.guidance.reference import acquisition_goal
    from coop_landing.guidance.sequencer import acquisition_plan, camera_fixed
    from coop_landing.planning.planner import CooperativePlanner
    est = estimate(1.0, sigma=1.5)
    assert not camera_fixed(RULES, est)
    assert camera_fixed(RULES, estimate(1.0, sigma=RULES.acquire_sigma_m))
    od = odometry(1.0, 8.0, dx=-12.0)
    hold = acquisition_plan(RULES, CooperativePlanner(CONFIG), 1.0, od, None, est)
    assert hold.kind is PlanKind.HOLD and hold.reason.startswith("acquire: no camera fix")
    assert hold.status is PlanStatus.ACQUIRE
    assert may_replan(RULES, 1.01, Phase.ACQUIRE, hold)       # replanned every period
    goal, T = acquisition_goal(RULES, od.p, est.platform_at(1.0))
    np.testing.assert_allclose(hold.touchdown_point, goal)
    # At the drone's height, acquire_elevation_rad above the deck's horizon (heading +x).
    deck = est.platform_at(1.0 + T).p_deck_world
    rel = goal - deck
    assert rel[2] == pytest.approx(od.p[2] - deck_at(1.0)[2])
    assert math.atan2(rel[2], -rel[0]) == pytest.approx(RULES.acquire_elevation_rad)
    assert hold.touchdown_time == pytest.approx(1.0 + T)
    np.testing.assert_allclose(hold.terminal_velocity, V)          # moving with the deck
    stale = odometry(1.0 - ODOMETRY_TOO_OLD_S - 0.01, 8.0, dx=-12.0)
    assert acquisition_plan(RULES, CooperativePlanner(CONFIG), 1.0, stale, None, est) is None


def test_a_camera_fix_once_is_enough_to_go_on():
    """Once a camera fixed it, a sigma that grows again (tag out of view) is the commit's
    matter, not an acquisition failure."""
    s = approaching(t_f=RULES.acquire_fix_limit_s + 10.0)
    s.step(1.0, odometry(1.0, 3.0), estimate(1.0, sigma=RULES.acquire_sigma_m), 1.0)
    t = RULES.acquire_fix_limit_s + 1.0
    step = s.step(t, odometry(t, 3.0), estimate(t, sigma=1.0), t)
    assert step.phase is Phase.APPROACH and s.fixed


def test_go_arounds_without_a_landing_end_in_an_abort():
    """Each plan's commit finds the position too uncertain: after max_go_arounds of them,
    an abort (not go-arounds until the lane ends)."""
    s = sequencer()
    s.command(0.0)
    for n in range(RULES.max_go_arounds):
        t0 = 10.0 * n
        assert s.on_plan(t0, plan(t0, t_f=3.0, sequence=n + 1))
        t = t0 + 3.0 - COMMIT_S + 0.05                       # committed
        step = s.step(t, odometry(t, 0.5), estimate(t, sigma=COMMIT_SIGMA_M + 0.01), t)
        assert step.phase is Phase.GO_AROUND and s.sup.go_arounds == n + 1
    t += 0.5
    step = s.step(t, odometry(t, 0.5), estimate(t), t)
    assert step.phase is Phase.ABORT and step.outcome == "aborted"
    assert f"{RULES.max_go_arounds} go-arounds" in step.reason
