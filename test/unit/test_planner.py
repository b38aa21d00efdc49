"""The two-stage planner: stage two meets the predicted platform at T_f, rotates with the
heading, replans warm, and falls back safely — never NaN."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.planning.plan import Feasibility
from coop_landing.planning.planner import (
    CooperativePlanner,
    DroneState,
    PlanKind,
    PlanStatus,
    PlatformState,
    plane_rotation,
)

CONFIG = load_config()
DECK_Z = 0.45      # [m] deck surface height
OFFSET = 0.10      # [m] drone reference point above its gear
PAPER = [(0.8, (-5.0, 0.0, 5.0)), (1.0, (-5.0, 0.0, 5.0)), (1.3, (-5.0, 0.0, 5.0)),
         (1.5, (-5.0, 0.0, 5.0)), (2.0, (-16.0, 0.0, 3.0))]


def states(speed, start, heading=0.0, lateral_v=0.0):
    R = plane_rotation(heading)
    deck = np.array([3.0, -2.0, DECK_Z])
    drone = DroneState(p_world=deck + R @ (np.array(start) + [0, 0, OFFSET]),
                       v_world=np.zeros(3))
    platform = PlatformState(p_deck_world=deck, v_world=R @ np.array([speed, lateral_v, 0]),
                             heading_rad=heading)
    return drone, platform


@pytest.mark.parametrize("speed, start", PAPER)
def test_stage_two_meets_the_predicted_platform(speed, start):
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(speed, start)
    plan = planner.plan(10.0, drone, platform)
    assert plan.kind is PlanKind.COOPERATIVE, plan.reason
    p, v, a, _ = plan.sample(plan.touchdown_time)
    deck_at_T = platform.p_deck_world + platform.v_world * plan.t_f
    normal = np.array([math.sin(plan.phi_opt), 0.0, math.cos(plan.phi_opt)])
    np.testing.assert_allclose(p, deck_at_T + OFFSET * normal, atol=0.01)        # 1 cm
    v_goal = platform.v_world - CONFIG.planner.touchdown_speed_m_s * normal
    np.testing.assert_allclose(v, v_goal, atol=0.01)                             # 1 cm/s
    # Terminal attitude: thrust along the deck normal (a_y = 0, pitch phi_opt).
    thrust = a + [0, 0, CONFIG.planner.gravity_m_s2]
    assert math.atan2(thrust[0], thrust[2]) == pytest.approx(plan.phi_opt, abs=1e-6)
    assert a[1] == pytest.approx(0.0, abs=1e-9)
    # Starts where the drone is, at rest.
    p0, v0, a0, _ = plan.sample(10.0)
    np.testing.assert_allclose(p0, drone.p_world, atol=1e-9)
    np.testing.assert_allclose(v0, 0.0, atol=1e-9)
    np.testing.assert_allclose(a0, 0.0, atol=1e-9)
    # Continuous across segment knots (position to acceleration).
    for knot in plan.knots[1:-1]:
        before = plan.sample(10.0 + knot - 1e-9)
        after = plan.sample(10.0 + knot + 1e-9)
        for x, y in zip(before[:3], after[:3], strict=True):
            np.testing.assert_allclose(x, y, atol=1e-6)
    # Within the limits stage one respects, and flyable.
    assert plan.stage_two_margins["stage_two_speed"] >= -0.05
    assert plan.stage_two_margins["stage_two_acceleration"] >= -0.05
    assert plan.feasibility is Feasibility.FEASIBLE


def test_heading_rotates_the_plan():
    base = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    turned = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    heading = 2.2
    plan0 = base.plan(0.0, *states(1.0, (-5.0, 0.0, 5.0)))
    plan1 = turned.plan(0.0, *states(1.0, (-5.0, 0.0, 5.0), heading=heading))
    assert plan1.t_f == pytest.approx(plan0.t_f, abs=1e-6)
    assert plan1.phi_opt == pytest.approx(plan0.phi_opt, abs=1e-6)
    R = plane_rotation(heading)
    deck = np.array([3.0, -2.0, DECK_Z])
    t = np.linspace(0.0, plan0.t_f, 17)
    p0 = plan0.sample(t)[0]
    p1 = plan1.sample(t)[0]
    np.testing.assert_allclose(p1 - deck, (p0 - deck) @ R.T, atol=1e-6)


def test_lateral_offset_is_removed_with_zero_end_roll():
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(1.0, (-5.0, 1.5, 5.0), lateral_v=0.2)
    plan = planner.plan(0.0, drone, platform)
    p, v, a, _ = plan.sample(plan.touchdown_time)
    assert p[1] == pytest.approx((platform.p_deck_world + platform.v_world * plan.t_f)[1],
                                 abs=1e-6)
    assert v[1] == pytest.approx(0.2, abs=1e-6)
    assert a[1] == pytest.approx(0.0, abs=1e-9)


def test_replanning_along_the_plan_keeps_the_touchdown():
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(1.0, (-5.0, 0.0, 5.0))
    first = planner.plan(0.0, drone, platform)
    for k in range(1, 6):
        t = 0.1 * k
        p, v, a, _ = first.sample(t)
        moved = PlatformState(p_deck_world=platform.p_deck_world + platform.v_world * t,
                              v_world=platform.v_world)
        plan = planner.plan(t, DroneState(p, v, a), moved)
        assert plan.kind is PlanKind.COOPERATIVE
        assert plan.sequence == first.sequence + k
        # Bellman: the rest of an optimal plan stays (nearly) optimal.
        assert plan.touchdown_time == pytest.approx(first.touchdown_time, abs=0.02)
        assert plan.stage_one.iterations < first.stage_one.iterations   # warm start


def test_bad_state_gives_a_finite_hold():
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(1.0, (-5.0, 0.0, 5.0))
    bad = DroneState(p_world=drone.p_world, v_world=np.array([np.nan, 0, 0]))
    plan = planner.plan(0.0, bad, platform)
    assert plan.kind is PlanKind.HOLD and "non-finite" in plan.reason
    p, v, a, j = plan.sample(np.linspace(0, plan.t_f, 20))
    assert all(np.all(np.isfinite(x)) for x in (p, v, a, j))
    assert np.all(p[:, 2] >= drone.p_world[2] - 1e-9)   # a hold never descends
    np.testing.assert_allclose(v[-1], 0.0, atol=1e-9)


def test_failed_replan_keeps_the_previous_plan_then_holds():
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(1.0, (-5.0, 0.0, 5.0))
    first = planner.plan(0.0, drone, platform)
    runaway = PlatformState(p_deck_world=platform.p_deck_world,
                            v_world=np.array([9.0, 0.0, 0.0]))
    kept = planner.plan(0.1, DroneState(*first.sample(0.1)[:3]), runaway)
    assert kept.kind is PlanKind.PREVIOUS and kept.sequence == first.sequence
    assert "keeping plan" in kept.reason
    late = planner.plan(first.touchdown_time + 0.1, DroneState(*first.sample(0.1)[:3]),
                        runaway)
    assert late.kind is PlanKind.HOLD


def test_closed_window_aborts_to_hold():
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(1.0, (-5.0, 0.0, 5.0))
    plan = planner.plan(5.0, drone, platform, window_end_s=5.5)
    assert plan.kind is PlanKind.HOLD
    assert "window" in plan.reason


def test_time_optimal_bound_reported():
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    plan = planner.plan(0.0, *states(1.3, (-5.0, 0.0, 5.0)), with_bound=True)
    assert plan.t_f_time_optimal is not None
    assert plan.t_f_time_optimal <= plan.t_f <= 1.10 * plan.t_f_time_optimal


def test_a_plan_no_curve_can_fly_is_never_flown():
    """Stage one knows no thrust or body-rate limit; with body rates capped far below what
    any approach needs, every stage-two candidate (stage one's own curve included) fails
    Mueller's test: the planner answers with a named status, never with that curve."""
    import dataclasses
    slow = dataclasses.replace(CONFIG, quadrotor=dataclasses.replace(
        CONFIG.quadrotor, body_rate_max_rad_s=0.01))
    planner = CooperativePlanner(slow, contact_offset_m=OFFSET)
    drone, platform = states(1.3, (-5.0, 0.0, 5.0))
    first = planner.plan(0.0, drone, platform)
    assert first.kind is PlanKind.HOLD and first.status is PlanStatus.DYNAMICALLY_INFEASIBLE
    assert "stage two" in first.reason and "INFEASIBLE_RATES" in first.reason
    assert "Mueller" in first.reason
    p, v, a, _ = first.sample(np.linspace(0.0, first.t_f, 20))
    assert np.all(p[:, 2] >= drone.p_world[2] - 1e-9)          # the hold never descends
    assert planner.previous is None and planner.stage_one._last is not None

    # With a flyable plan before it, that plan is kept (not the new, unflyable one) ...
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    kept_plan = planner.plan(0.0, drone, platform)
    planner.config = slow

    def moved(t):
        return PlatformState(p_deck_world=platform.p_deck_world + platform.v_world * t,
                             v_world=platform.v_world)

    later = planner.plan(0.1, DroneState(*kept_plan.sample(0.1)[:3]), moved(0.1))
    assert later.kind is PlanKind.PREVIOUS and later.sequence == kept_plan.sequence
    assert later.status is PlanStatus.DYNAMICALLY_INFEASIBLE
    assert planner.previous is kept_plan
    # ... and the next replan warm-starts from the newest stage-one solution, 0.1 s on.
    planner.config = CONFIG
    again = planner.plan(0.2, DroneState(*kept_plan.sample(0.2)[:3]), moved(0.2))
    assert again.kind is PlanKind.COOPERATIVE and again.status is PlanStatus.OK
    assert again.touchdown_time == pytest.approx(kept_plan.touchdown_time, abs=0.02)
    assert again.stage_one.iterations < kept_plan.stage_one.iterations


def test_when_no_curve_meets_every_limit_stage_ones_own_is_flown_if_flyable():
    """A lateral offset the single lateral quintic overshoots: no segment count meets the
    acceleration limit between stage one's nodes, and stage one's own curve (K = N) is
    flown, as always (thrust and rates are fine)."""
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    plan = planner.plan(0.0, *states(1.0, (-3.0, 1.0, 2.0)))
    assert plan.kind is PlanKind.COOPERATIVE and plan.status is PlanStatus.OK
    assert len(plan.knots) - 1 == CONFIG.planner.n_intervals
    assert plan.stage_two_margins["stage_two_acceleration"] < -0.05     # over, by a little
    assert plan.feasibility is Feasibility.FEASIBLE


@pytest.mark.parametrize("speed, start", [(2.0, (-16.0, 0.0, 3.0)), (1.3, (-5.0, 0.0, 5.0))])
def test_a_coarser_curve_is_not_flown_in_place_of_an_unflyable_one(speed, start):
    """With a body-rate limit of 1.5 rad/s stage one's own curve fails Mueller's test while
    a one- or two-segment curve passes it far over the speed limit (7.4 m/s against 5 in a
    review's run): neither is flown."""
    import dataclasses
    slow = dataclasses.replace(CONFIG, quadrotor=dataclasses.replace(
        CONFIG.quadrotor, body_rate_max_rad_s=1.5))
    plan = CooperativePlanner(slow, contact_offset_m=OFFSET).plan(0.0, *states(speed, start))
    assert plan.kind is PlanKind.HOLD and plan.status is PlanStatus.DYNAMICALLY_INFEASIBLE


def test_the_warm_start_shifts_from_the_newest_stage_one_solution():
    """After a dynamically infeasible answer the flown plan is older than stage one's last
    solution: the next warm start is shifted by the time since that solution."""
    import dataclasses
    planner = CooperativePlanner(CONFIG, contact_offset_m=OFFSET)
    drone, platform = states(1.3, (-5.0, 0.0, 5.0))
    planner.plan(0.0, drone, platform)
    planner.config = dataclasses.replace(CONFIG, quadrotor=dataclasses.replace(
        CONFIG.quadrotor, body_rate_max_rad_s=0.01))
    planner.plan(0.1, drone, platform)
    planner.config = CONFIG
    shifts = []
    solve = planner.stage_one.solve

    def spy(problem, warm_start=True, elapsed_s=0.0):
        shifts.append((warm_start, elapsed_s))
        return solve(problem, warm_start=warm_start, elapsed_s=elapsed_s)

    planner.stage_one.solve = spy
    planner.plan(0.25, drone, platform)
    assert shifts == [(True, pytest.approx(0.15))]
