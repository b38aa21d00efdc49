"""Node `planner` (drone): the two-stage cooperative planner (Eq. 2 with CasADi, then the
minimum-jerk primitives), replanning every `planner/replan_period_s` from the reference
state, and the go-around trajectory when the supervisor calls one.

in: `mavros/odometry`, `platform_estimate`, `supervisor/status`,
`mavros/setpoint_raw/rates_thrust` (the controller's feedback bias);
out: `landing_plan` (LandingPlan; STATUS_WINDOW_MISSED with the reason when the landing
window closes), `markers` (plan, predicted touchdown point, landing window), `planner/tick`
(every replan period once the landing began, from its own thread: the supervisor's
liveness check).
When to replan, which plan replaces the current one, the start state, the go-around hold
and the acquisition hold before a camera has fixed the platform (SupervisorStatus
camera_fixed) are the landing sequencer's rules (guidance/sequencer.py), as in the
in-process runner.
"""
from __future__ import annotations

import threading
import time

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header
from visualization_msgs.msg import MarkerArray

from coop_landing.guidance.falanga import level_deck_config
from coop_landing.guidance.reference import planner_inputs
from coop_landing.guidance.sequencer import (
    acquisition_plan,
    camera_fixed,
    closes_window,
    go_around_plan,
    may_replan,
    replan_from,
    takes_plan,
)
from coop_landing.guidance.supervisor import Phase
from coop_landing.msg import LandingPlan, PlatformEstimate, RatesThrust, SupervisorStatus
from coop_landing.planning.planner import CooperativePlanner, warm_up
from coop_landing.ros import markers, node
from coop_landing.ros.convert import estimate_from_msg, odometry_from_msg, plan_to_msg


class PlannerNode:
    def __init__(self) -> None:
        self.cfg = node.start("planner")
        gear = self.cfg.quadrotor.gear_height_m
        self.rules = self.cfg.supervisor
        offset = gear - self.rules.aim_below_m     # the plan aims a little into the deck
        self.planners = {False: CooperativePlanner(self.cfg, contact_offset_m=offset),
                         True: CooperativePlanner(level_deck_config(self.cfg),
                                                  contact_offset_m=offset)}
        self.lock = threading.Lock()
        self.od = None
        self.estimate = None
        self.status = None
        self.bias = np.zeros(3)
        self.plan = None
        self.go_arounds_done = 0
        self.markers_cleared = False
        self.next_plan: float | None = None       # set by the landing command
        self.solve_ms: list[float] = []
        # The estimate is counted as the replans take it (FAST: the newest, one at a time):
        # no rate expected of it here, where a solve holds its callback.
        self.guard = node.InputGuard(self.cfg, expect=("mavros/odometry",))
        self.answer: node.LockstepAnswer | None = None     # lockstep answers once warm
        self.pub = rospy.Publisher("landing_plan", LandingPlan, queue_size=5, tcp_nodelay=True,
                                   latch=True)
        self.pub_markers = rospy.Publisher("markers", MarkerArray, queue_size=2)
        self.pub_tick = rospy.Publisher("planner/tick", Header, queue_size=1, tcp_nodelay=True)
        for topic, kind, callback in (
                ("mavros/odometry", Odometry, self.on_odometry),
                ("platform_estimate", PlatformEstimate, self.on_estimate),
                ("supervisor/status", SupervisorStatus, self.on_status),
                ("mavros/setpoint_raw/rates_thrust", RatesThrust, self.on_setpoint)):
            rospy.Subscriber(topic, kind, self.guard.wrap(topic, callback), **node.FAST)
        self.warm_up()
        self.answer = node.LockstepAnswer("planner")
        # Liveness for the supervisor from its own thread: a slow solve (an infeasible
        # window problem runs to IPOPT's iteration limit) is not a dead planner.
        node.timer(self.cfg.planner.replan_period_s, self.on_tick)

    def on_tick(self, _event) -> None:
        """Ticks from the end of the warm-up on: the supervisor reports the drone ready."""
        self.pub_tick.publish(Header(stamp=rospy.Time.now()))

    def warm_up(self) -> None:
        warm_up(self.planners.values())

    def on_odometry(self, msg) -> None:
        self.od = odometry_from_msg(msg)

    def on_estimate(self, msg) -> None:
        """Replans are due every replan period from the landing command on, checked on each
        estimate (100 Hz), so the first plan follows the first estimate at once (as in the
        in-process runner)."""
        stamp = msg.header.stamp.to_sec()
        try:
            self.estimate = estimate_from_msg(msg)
            t = node.control_time(stamp)
            if self.estimate is None:
                return
            if self.next_plan is None or t + 1e-9 < self.next_plan:
                return
            self.next_plan = max(self.next_plan + self.cfg.planner.replan_period_s, t)
            with self.lock:
                self.replan(t)
        finally:
            if self.answer is not None:
                self.answer.answered(stamp)

    def on_setpoint(self, msg) -> None:
        b = np.array([msg.feedback_bias.x, msg.feedback_bias.y, msg.feedback_bias.z])
        if np.all(np.isfinite(b)):
            self.bias = b

    def on_status(self, msg) -> None:
        self.status = msg
        self.clear_markers_on_abort(msg)
        if self.next_plan is None and msg.landing_command.to_sec() > 0.0:
            self.next_plan = msg.landing_command.to_sec()
        if msg.phase == SupervisorStatus.GO_AROUND and msg.go_arounds > self.go_arounds_done:
            with self.lock:
                self.go_around(node.control_time(msg.header.stamp.to_sec()), msg)

    def clear_markers_on_abort(self, msg) -> None:
        """An aborted landing flies no plan: its markers go (once per abort); a new landing
        command draws again."""
        aborted = msg.phase == SupervisorStatus.ABORT
        with self.lock:                # after a replan under way, not before it
            if aborted and not self.markers_cleared:
                self.pub_markers.publish(markers.clear_markers())
            self.markers_cleared = aborted

    # -- planning ----------------------------------------------------------------------------
    def planner(self) -> CooperativePlanner:
        return self.planners[bool(self.status is not None and self.status.level_fallback)]

    def publish(self, plan, status: int | None = None) -> None:
        msg = plan_to_msg(plan)
        if status is not None:
            msg.status = status
        self.pub.publish(msg)
        est = self.estimate
        self.pub_markers.publish(markers.plan_markers(plan, est, self.cfg.platform.deck_size_m))

    def go_around(self, t: float, status) -> None:
        od, est, plan = self.od, self.estimate, self.plan
        self.go_arounds_done = status.go_arounds
        if od is None or est is None or plan is None:
            return
        self.plan = go_around_plan(self.rules, self.planner(), t, od, plan, est, status.reason,
                                   status.level_fallback)
        self.publish(self.plan)

    def replan(self, t: float) -> None:
        od, est, status, plan = self.od, self.estimate, self.status, self.plan
        if od is None or est is None or status is None or \
                not may_replan(self.rules, t, Phase(status.phase), plan):
            return
        if status.phase == SupervisorStatus.GO_AROUND and status.go_arounds > self.go_arounds_done:
            return                           # its go-around comes with the status callback
        if not (status.camera_fixed or camera_fixed(self.rules, est)):
            hold = acquisition_plan(self.rules, self.planner(), t, od, plan, est)
            if hold is not None:
                self.plan = hold
                self.publish(hold)
            return
        start = replan_from(self.rules, t, plan, od)
        if start is None:
            rospy.logwarn_throttle(1.0, f"planner: odometry {t - od.t:.2f} s old: no replan")
            return
        platform, window = planner_inputs(self.cfg, t, est, plan)
        wall = time.perf_counter()
        new = self.planner().plan(t, start, platform, window_end_s=window,
                                  force_bias_m_s2=self.bias)
        self.solve_ms.append(1e3 * (time.perf_counter() - wall))
        self.guard.values.update(first_solve_ms=f"{self.solve_ms[0]:.1f}",
                                 median_solve_ms=f"{np.median(self.solve_ms):.1f}",
                                 max_solve_ms=f"{max(self.solve_ms):.1f}")
        if closes_window(new):
            self.publish(new, LandingPlan.STATUS_WINDOW_MISSED)
            return
        if takes_plan(new, plan):
            self.plan = new
            self.publish(new)


def main() -> None:
    PlannerNode()
    rospy.spin()
