"""From a plan to what the controller flies, and back: the reference at time t, the state a
replan starts from, and the landing window's end from the platform's lane report. Shared by
the in-process runner and the planner and controller nodes."""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import SupervisorConfig
from coop_landing.control.offboard import Reference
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


def window_end(report_t: float, lane_remaining_m: float | None, v_platform: np.ndarray,
               deck_size_m: float) -> float | None:
    """Latest touchdown time [s]: the deck's rear edge must still be in the landing lane.
    None without a lane report or when the platform is (nearly) standing."""
    if lane_remaining_m is None:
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
