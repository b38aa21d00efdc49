"""The platform's acceleration from the estimate to the planner, against closed forms: the
estimate carried at its acceleration, the fading acceleration's constant equivalent
(guidance/reference.py persistence), no reversal of a braking platform, and what
platform_for_plan hands stage one."""
import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import dblquad

from coop_landing.config import load_config
from coop_landing.estimation.estimate import Estimate
from coop_landing.guidance.reference import (
    no_reversal,
    persistence,
    planner_inputs,
    platform_for_plan,
)
from coop_landing.planning.plan import Feasibility, Plan, PlanKind


def estimate(v, a, t=10.0, p=(1.0, 2.0, 0.5)):
    return Estimate(t, np.asarray(p, float), np.asarray(v, float), 0.0, 0.02, 0.02, t,
                    a=np.asarray(a, float))


def plan_until(touchdown_time: float) -> Plan:
    return Plan(PlanKind.COOPERATIVE, "ok", 1, touchdown_time - 1.0, 1.0, 0.0, 0.0,
                np.array([0.0, 1.0]), np.zeros((1, 6, 3)), np.zeros(3), np.zeros(3),
                np.zeros(3), Feasibility.FEASIBLE)


def test_the_estimate_is_carried_at_its_acceleration():
    est = estimate([1.0, 0.0, 0.0], [-0.5, 0.2, 0.0])
    platform = est.platform_at(10.4)
    np.testing.assert_allclose(platform.p_deck_world,
                               [1.0 + 0.4 - 0.25 * 0.16, 2.0 + 0.1 * 0.16, 0.5], atol=1e-12)
    np.testing.assert_allclose(platform.v_world, [1.0 - 0.2, 0.08, 0.0], atol=1e-12)
    np.testing.assert_allclose(platform.a_world, [-0.5, 0.2, 0.0])
    # Never carried backwards in time.
    np.testing.assert_allclose(est.platform_at(9.0).p_deck_world, est.p)


@pytest.mark.parametrize("horizon", [0.05, 0.6, 1.0, 3.0, 8.0])
def test_persistence_covers_the_fading_acceleration_s_distance(horizon):
    """a * persistence(T) * T^2 / 2 = the distance a e^{-t/s} adds in T (double integral)."""
    s = 0.7
    distance, _ = dblquad(lambda u, t: math.exp(-u / s), 0.0, horizon, 0.0, lambda t: t)
    assert persistence(horizon, s) * horizon**2 / 2 == pytest.approx(distance, rel=1e-9)


def test_persistence_is_whole_at_no_horizon_and_fades_as_2s_over_t():
    assert persistence(0.0, 1.0) == 1.0
    assert persistence(1e-6, 1.0) == pytest.approx(1.0, abs=1e-6)
    assert persistence(1000.0, 1.0) == pytest.approx(2.0 / 1000.0, rel=2e-3)
    values = [persistence(T, 1.0) for T in np.linspace(0.0, 10.0, 101)]
    assert np.all(np.diff(values) < 0.0)


def test_braking_that_would_reverse_the_platform_stops_it_at_the_horizon():
    v = np.array([0.6, 0.8, 0.0])                   # 1 m/s along (0.6, 0.8)
    a = -1.0 * v + np.array([0.8, -0.6, 0.0]) * 0.3  # 1 m/s^2 braking, 0.3 across
    out = no_reversal(v, a, 2.0)
    u = v / 1.0
    assert float(out @ u) == pytest.approx(-0.5)     # stops at 2 s: 1 - 0.5 * 2 = 0
    assert float(out @ np.array([0.8, -0.6, 0.0])) == pytest.approx(0.3)
    # It stops within 0.5 s only beyond that: unchanged.
    np.testing.assert_allclose(no_reversal(v, a, 0.5), a)
    # Speeding up, standing, or no horizon: unchanged.
    np.testing.assert_allclose(no_reversal(v, -a, 5.0), -a)
    np.testing.assert_allclose(no_reversal(np.zeros(3), a, 5.0), a)
    np.testing.assert_allclose(no_reversal(v, a, 0.0), a)


def test_stage_one_gets_the_faded_acceleration_over_the_plan_s_remaining_time():
    est = estimate([2.0, 0.0, 0.0], [0.5, 0.0, 0.0])
    s = 1.0
    platform = platform_for_plan(est, 10.0, plan_until(12.0), s)
    np.testing.assert_allclose(platform.a_world, [0.5 * persistence(2.0, s), 0.0, 0.0])
    np.testing.assert_allclose(platform.p_deck_world, est.p)
    # No landing plan (none, or a hold: the first plan of an approach), or one that has
    # ended: no horizon to fade over, the platform at constant velocity.
    np.testing.assert_allclose(platform_for_plan(est, 10.0, None, s).a_world, 0.0)
    hold = dataclasses.replace(plan_until(12.0), kind=PlanKind.HOLD)
    np.testing.assert_allclose(platform_for_plan(est, 10.0, hold, s).a_world, 0.0)
    np.testing.assert_allclose(platform_for_plan(est, 13.0, plan_until(12.0), s).a_world,
                               0.0)
    # Its position and velocity are still the estimate's, carried at its acceleration.
    np.testing.assert_allclose(platform_for_plan(est, 10.5, None, s).v_world,
                               est.v + est.a * 0.5)


def test_a_braking_platform_is_planned_to_stop_not_to_reverse():
    est = estimate([1.0, 0.0, 0.0], [-2.0, 0.0, 0.0])
    platform = platform_for_plan(est, 10.0, plan_until(13.0), 1.0)
    T = 3.0
    v_T = platform.v_world + platform.a_world * T
    assert v_T[0] == pytest.approx(0.0, abs=1e-12)
    assert platform.a_world[0] == pytest.approx(-1.0 / 3.0)


def test_a_replan_s_inputs_are_the_faded_platform_and_the_lane_s_window():
    config = load_config()
    est = dataclasses.replace(estimate([2.0, 0.0, 0.0], [0.5, 0.0, 0.0]), lane_remaining_m=9.0)
    platform, window = planner_inputs(config, 10.0, est, plan_until(12.0))
    s = config.planner.platform_accel_persistence_s
    np.testing.assert_allclose(platform.a_world, [0.5 * persistence(2.0, s), 0.0, 0.0])
    assert window == pytest.approx(10.0 + (9.0 - 0.5 * config.platform.deck_size_m) / 2.0)
    # No lane report (the unilateral baselines): no window.
    assert planner_inputs(config, 10.0, estimate([2.0, 0.0, 0.0], [0.0] * 3), None)[1] is None
