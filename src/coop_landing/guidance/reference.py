"""From a plan to what the controller flies, and back: the reference at time t, the state a
replan starts from, and the landing window's end from the platform's lane report. Shared by
the in-process runner and the planner and controller nodes."""
from __future__ import annotations

import math

import numpy as np

from coop_landing.control.offboard import Reference
from coop_landing.planning.plan import DroneState, Plan, PlanKind, PlatformState

REANCHOR_POSITION_M = 0.3    # replan from the odometry beyond this tracking error
REANCHOR_VELOCITY_MPS = 0.5
KEEP_DESCENDING_M = 0.05     # past the planned touchdown: aim this far into the gear


def plan_reference(t: float, plan: Plan, platform: PlatformState, deck_normal: np.ndarray,
                   gear_m: float, jerk_lead_s: float, touchdown_speed_m_s: float) -> Reference:
    """The plan's point at t, with the jerk taken jerk_lead_s ahead (rate feed-forward).
    A hold or go-around that ran out keeps its end velocity; past the planned touchdown
    without contact the drone keeps descending onto the deck along its normal, moving with
    it, with the terminal acceleration (so its attitude stays that of the deck)."""
    if plan.kind is PlanKind.HOLD and t > plan.touchdown_time:
        p = plan.sample(plan.touchdown_time)[0]
        v = plan.terminal_velocity
        return Reference(p + v * (t - plan.touchdown_time), v, np.zeros(3), np.zeros(3),
                         yaw=platform.heading_rad)
    if t <= plan.touchdown_time:
        p, v, a, _ = plan.sample(t)
        j = plan.sample(t + jerk_lead_s)[3]
        return Reference(p, v, a, j, yaw=platform.heading_rad)
    target = np.asarray(platform.p_deck_world, float) + deck_normal * (gear_m - KEEP_DESCENDING_M)
    return Reference(target, np.asarray(platform.v_world, float) - touchdown_speed_m_s
                     * deck_normal, plan.terminal_acceleration, np.zeros(3),
                     yaw=platform.heading_rad)


def replan_start(t: float, plan: Plan | None, p_odom: np.ndarray, v_odom: np.ndarray
                 ) -> DroneState:
    """Replan from the reference state while the drone tracks it (so replanning does not
    push the touchdown later by the tracking lag each time), from the odometry once the
    drone is off it by more than the re-anchoring thresholds."""
    if plan is None:
        return DroneState(p_odom, v_odom, np.zeros(3))
    p, v, a, _ = plan.sample(t)
    if (np.linalg.norm(p_odom - p) < REANCHOR_POSITION_M
            and np.linalg.norm(v_odom - v) < REANCHOR_VELOCITY_MPS):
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


GO_AROUND_S = 1.5         # a go-around: at least this long, to a point GO_AROUND_BACK_M
GO_AROUND_BACK_M = 2.5    # behind and GO_AROUND_UP_M above the deck (both tags in view
GO_AROUND_UP_M = 2.5      # again), moving with the platform; closing at most
GO_AROUND_SPEED_M_S = 2.0  # this fast relative to it; then replan


def go_around_goal(p_drone: np.ndarray, platform: PlatformState) -> tuple[np.ndarray, float]:
    """(world point [m], duration [s]) of a go-around: back to where both cameras see their
    tags again, behind and above the deck, where the deck will be by then."""
    heading = platform.heading_rad
    back = np.array([-math.cos(heading), -math.sin(heading), 0.0]) * GO_AROUND_BACK_M
    p_deck = np.asarray(platform.p_deck_world, float)
    v = np.asarray(platform.v_world, float)
    rel_goal = back + np.array([0.0, 0.0, GO_AROUND_UP_M])
    T = max(GO_AROUND_S, float(np.linalg.norm(rel_goal - (p_drone - p_deck)))
            / GO_AROUND_SPEED_M_S)
    return p_deck + v * T + rel_goal, T
