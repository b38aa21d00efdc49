"""From a plan to what the controller flies, and back: the reference at time t, the state a
replan starts from, and the landing window's end from the platform's lane report. Shared by
the in-process runner and the planner and controller nodes."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from coop_landing.config import Config, SupervisorConfig
from coop_landing.control.offboard import Reference
from coop_landing.estimation.estimate import Estimate
from coop_landing.planning.plan import DroneState, Plan, PlanKind, PlatformState


def plan_reference(t: float, plan: Plan, platform: PlatformState, deck_normal: np.ndarray,
                   gear_m: float, jerk_lead_s: float, touchdown_speed_m_s: float,
                   keep_descending_m: float) -> Reference:
    """The plan's point at t, with the jerk taken jerk_lead_s ahead (rate feed-forward).
    A hold or go-around that ran out keeps its end velocity; past the planned touchdown
    without contact the drone keeps descending onto the deck along its normal (aiming
    keep_descending_m into the gear), moving with it, with the terminal acceleration (so
    its attitude stays that of the deck)."""
    if plan.kind is PlanKind.HOLD and t > plan.touchdown_time:
        p = plan.sample(plan.touchdown_time)[0]
        v = plan.terminal_velocity
        return Reference(p + v * (t - plan.touchdown_time), v, np.zeros(3), np.zeros(3),
                         yaw=platform.heading_rad)
    if t <= plan.touchdown_time:
        p, v, a, _ = plan.sample(t)
        j = plan.sample(t + jerk_lead_s)[3]
        return Reference(p, v, a, j, yaw=platform.heading_rad)
    target = np.asarray(platform.p_deck_world, float) + deck_normal * (gear_m
                                                                       - keep_descending_m)
    return Reference(target, np.asarray(platform.v_world, float) - touchdown_speed_m_s
                     * deck_normal, plan.terminal_acceleration, np.zeros(3),
                     yaw=platform.heading_rad)


def planner_inputs(config: Config, t: float, estimate: Estimate, plan: Plan | None
                   ) -> tuple[PlatformState, float | None]:
    """What a replan at t hands the planner from the estimate, in every host (the runner,
    the planner node, the replay): the platform as stage one is to predict it
    (platform_for_plan, over the current plan's horizon) and the latest touchdown time
    (window_end; None without a lane report)."""
    window = window_end(estimate.report_t, estimate.lane_remaining_m, estimate.v,
                        config.platform.deck_size_m)
    return platform_for_plan(estimate, t, plan,
                             config.planner.platform_accel_persistence_s), window


def platform_for_plan(estimate: Estimate, t: float, plan: Plan | None,
                      persistence_s: float) -> PlatformState:
    """The platform at t as stage one is to predict it over the landing, p + v T + a T^2 / 2
    (planning/terminal.py), with a = planned_acceleration over T, the current landing
    plan's remaining time (its horizon). Without a landing plan (none yet, or a hold: the
    first plan of an approach) there is no horizon to fade over, and the platform is
    planned at constant velocity; the next replan has one."""
    platform = estimate.platform_at(t)
    landing = plan is not None and plan.kind is not PlanKind.HOLD
    horizon = max(plan.touchdown_time - t, 0.0) if landing else 0.0
    return dataclasses.replace(platform, a_world=planned_acceleration(
        platform.v_world, platform.a_world, horizon, persistence_s))


def planned_acceleration(v: np.ndarray, a: np.ndarray, horizon_s: float,
                         persistence_s: float) -> np.ndarray:
    """The constant acceleration [m/s^2] a landing of horizon_s [s] is planned with, from the
    platform's velocity v [m/s] and estimated acceleration a: an estimated acceleration does
    not last a whole landing (an AGV speeds up to its cruise, brakes to its stop; the EKF's
    a_p has noise that T^2 / 2 would turn into metres over a long approach), so it is taken
    to fade as exp(-tau / persistence_s), and the constant one covers the same distance in
    T: a persistence(T) (a as estimated as T -> 0: the end of a landing gets the whole of
    it); then braking that would stop the platform and carry it backwards within T is
    reduced to the braking that stops it at T (no_reversal). No horizon (<= 0): zero."""
    if horizon_s <= 0.0:
        return np.zeros(3)
    return no_reversal(v, np.asarray(a, float) * persistence(horizon_s, persistence_s),
                       horizon_s)


def persistence(horizon_s: float, persistence_s: float) -> float:
    """2 s (T - s (1 - exp(-T / s))) / T^2 for T = horizon_s, s = persistence_s: the share
    of an acceleration fading as exp(-t / s) that a constant one needs to cover the same
    distance in T (1 at T = 0)."""
    x = horizon_s / persistence_s
    if x < 1e-4:
        return 1.0 - x / 3.0
    return 2.0 * (x - (1.0 - math.exp(-x))) / x**2


def no_reversal(v: np.ndarray, a: np.ndarray, horizon_s: float) -> np.ndarray:
    """a [m/s^2] with its component against the horizontal velocity v [m/s] reduced to
    what stops the platform in horizon_s [s] (unchanged if it does not stop by then, or
    horizon_s <= 0, or the platform is standing)."""
    v, a = np.asarray(v, float), np.asarray(a, float).copy()
    speed = math.hypot(v[0], v[1])
    if horizon_s <= 0.0 or speed < 1e-6:
        return a
    u = np.array([v[0], v[1], 0.0]) / speed
    along = float(a @ u)
    if speed + along * horizon_s < 0.0:
        a += (-speed / horizon_s - along) * u
    return a


def replan_start(rules: SupervisorConfig, t: float, plan: Plan | None, p_odom: np.ndarray,
                 v_odom: np.ndarray) -> DroneState:
    """Replan from the reference state while the drone tracks it (so replanning does not
    push the touchdown later by the tracking lag each time), from the odometry once the
    drone is off it by more than the re-anchoring thresholds."""
    if plan is None:
        return DroneState(p_odom, v_odom, np.zeros(3))
    p, v, a, _ = plan.sample(t)
    if (np.linalg.norm(p_odom - p) < rules.reanchor_position_m
            and np.linalg.norm(v_odom - v) < rules.reanchor_velocity_m_s):
        return DroneState(p, v, a)
    return DroneState(p_odom, v_odom, a)


def window_end(report_t: float | None, lane_remaining_m: float | None, v_platform: np.ndarray,
               deck_size_m: float) -> float | None:
    """Latest touchdown time [s]: the deck's rear edge must still be in the landing lane.
    None without a lane report or when the platform is (nearly) standing."""
    if lane_remaining_m is None or report_t is None:
        return None
    speed = float(np.linalg.norm(np.asarray(v_platform, float)[:2]))
    if speed < 0.1:
        return None
    return report_t + max(lane_remaining_m - 0.5 * deck_size_m, 0.0) / speed


def _behind_the_deck(rules: SupervisorConfig, p_drone: np.ndarray, platform: PlatformState,
                     back_m: float, up_m: float) -> tuple[np.ndarray, float]:
    """(world point [m], duration [s]): back_m behind and up_m above the deck, where the deck
    will be by then; at least go_around_s long, closing at most go_around_speed_m_s
    relative to the platform."""
    heading = platform.heading_rad
    p_deck = np.asarray(platform.p_deck_world, float)
    v = np.asarray(platform.v_world, float)
    rel_goal = np.array([-math.cos(heading) * back_m, -math.sin(heading) * back_m, up_m])
    T = max(rules.go_around_s, float(np.linalg.norm(rel_goal - (p_drone - p_deck)))
            / rules.go_around_speed_m_s)
    return p_deck + v * T + rel_goal, T


def acquisition_goal(rules: SupervisorConfig, p_drone: np.ndarray, platform: PlatformState
                     ) -> tuple[np.ndarray, float]:
    """Where to fly before a camera has fixed the platform: at the drone's own height (never
    lower: the platform's height may be metres off), behind the deck by as much as puts the
    drone acquire_elevation_rad above the deck's horizon - in the middle of the upward
    camera's view and of the drone camera's, whose forward tilt looks down about as steeply
    - at least go_around_back_m (see _behind_the_deck)."""
    height = max(float(p_drone[2] - np.asarray(platform.p_deck_world, float)[2]), 0.0)
    back = max(height / math.tan(rules.acquire_elevation_rad), rules.go_around_back_m)
    return _behind_the_deck(rules, p_drone, platform, back, height)


def go_around_goal(rules: SupervisorConfig, p_drone: np.ndarray, platform: PlatformState
                   ) -> tuple[np.ndarray, float]:
    """A go-around: back to where both cameras see their tags again, go_around_back_m
    behind and go_around_up_m above the deck (see _behind_the_deck)."""
    return _behind_the_deck(rules, p_drone, platform, rules.go_around_back_m,
                            rules.go_around_up_m)
