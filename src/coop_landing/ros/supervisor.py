"""Node `supervisor` (drone): the landing state machine of DESIGN.md, phases and reasons.

IDLE -> ACQUIRE (the operator's `land` service: accepted once the FC is armed in OFFBOARD,
the platform's state comes over the radio and the planner is warm, else refused with the
reason, guidance/readiness.py; accepted, `landing_command` is published) -> APPROACH (a cooperative
plan) -> COMMIT (touchdown within COMMIT_S, deck within tolerance of phi_opt and the
estimate certain enough; otherwise GO_AROUND, and the planner replans after it) ->
TOUCHDOWN (gear at the deck: motors to idle) -> LANDED (on the deck, moving with it, for
LANDED_DWELL_S). ABORT from any phase: landing window closing or missed, radio link stale,
no estimate, odometry jump. Evaluated on every odometry message (100 Hz), in the order the
in-process runner uses; out: `supervisor/status` (SupervisorStatus).
"""
from __future__ import annotations

import math
import threading
from collections import deque

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from coop_landing.guidance.landing import ACQUIRE_LIMIT_S, motors_to_idle
from coop_landing.guidance.readiness import landing_refusal
from coop_landing.guidance.supervisor import (
    COMMIT_S,
    DeckReport,
    Phase,
    Supervisor,
)
from coop_landing.link.frames import rot_zyx
from coop_landing.msg import (
    DeckState,
    FlightStatus,
    LandingPlan,
    PlatformEstimate,
    SupervisorStatus,
)
from coop_landing.planning.plan import PlanKind
from coop_landing.ros import node
from coop_landing.ros.convert import (
    deck_state_from_msg,
    estimate_from_msg,
    odometry_from_msg,
    plan_from_msg,
)
from coop_landing.srv import Land, LandResponse

LANDED_DWELL_S = 1.0          # on the deck this long: landed
ON_DECK_HEIGHT_M = 0.06       # gear within this of the deck
ON_DECK_SPEED_M_S = 0.3       # and moving with it within this
DONE = (Phase.LANDED, Phase.ABORT)
STATUS_RATE_HZ = 50.0
PLANNER_SILENT_S = 1.0        # no planner tick for this long before the commit: abort
# The planner must stay alive through a go-around too: once the go-around's hold is flown
# the controller follows the last plan onto the deck (a planner killed mid-approach had the
# drone go around, then touch down on the hold's end with no plan, session 7).
PLANNER_NEEDED = (Phase.ACQUIRE, Phase.PLAN, Phase.APPROACH, Phase.GO_AROUND)


class RateCounter:
    """Messages per second over the last second (stamps in sim or ROS time [s])."""

    def __init__(self, window_s: float = 1.0) -> None:
        self.window_s = window_s
        self.stamps: deque = deque()

    def count(self, stamp: float) -> None:
        self.stamps.append(stamp)
        while self.stamps[0] <= stamp - self.window_s:
            self.stamps.popleft()

    def rate_hz(self, t: float) -> float:
        while self.stamps and self.stamps[0] <= t - self.window_s:
            self.stamps.popleft()
        return len(self.stamps) / self.window_s


def deck_normal(pitch: float, heading: float) -> np.ndarray:
    return rot_zyx(0.0, pitch, heading)[:, 2]


class SupervisorNode:
    def __init__(self) -> None:
        self.cfg = node.start("supervisor")
        self.sup = Supervisor(self.cfg.platform, self.cfg.deck_control.track_margin_s)
        self.gear = self.cfg.quadrotor.gear_height_m
        self.lock = threading.Lock()
        self.t_command: float | None = None
        self.plan = None
        self.estimate = None
        self.replans = 0
        self.cut = False
        self.on_deck_since: float | None = None
        self.deck_error = 0.0
        self.next_publish = 0.0
        self.planner_tick: float | None = None
        self.flight = None
        self.t_go_around = -math.inf
        self.closing_prev: float | None = None   # [m/s] at the previous odometry sample
        self.odometry_rate = RateCounter()
        self.guard = node.InputGuard()
        self.answer = node.LockstepAnswer("supervisor")
        self.pub = rospy.Publisher("supervisor/status", SupervisorStatus, queue_size=5,
                                   tcp_nodelay=True, latch=True)
        self.pub_command = rospy.Publisher("landing_command", Header, queue_size=1, latch=True)
        for topic, kind, callback in (
                ("mavros/odometry", Odometry, self.on_odometry),
                ("mavros/state", FlightStatus, self.on_flight),
                ("platform_estimate", PlatformEstimate, self.on_estimate),
                ("radio/platform_state", DeckState, self.on_deck),
                ("landing_plan", LandingPlan, self.on_plan),
                ("planner/tick", Header, self.on_planner_tick)):
            rospy.Subscriber(topic, kind, self.guard.wrap(topic, callback), queue_size=10,
                             tcp_nodelay=True)
        rospy.Service("land", Land, node.quiet_at_shutdown(self.on_land))
        self.publish(0.0)

    # -- inputs ------------------------------------------------------------------------------
    def on_land(self, request) -> LandResponse:
        """The operator's landing command: accepted when the drone is ready, else refused
        with the reason (nothing changes then)."""
        with self.lock:
            t = request.stamp.to_sec() or node.now()
            f, report = self.flight, self.sup.deck.report
            refusal = landing_refusal(
                self.sup.phase.name, f is not None and f.armed, f is not None and f.offboard,
                None if report is None else t - report.t, self.cfg.radio.link_timeout_s,
                None if self.planner_tick is None else t - self.planner_tick,
                PLANNER_SILENT_S, self.odometry_rate.rate_hz(t), self.cfg.controller.rate_hz)
            if refusal is not None:
                rospy.loginfo(f"supervisor: landing command refused: {refusal}")
                return LandResponse(accepted=False, reason=refusal)
            self.t_command = t
            stamp = rospy.Time.from_sec(t)
            self.pub_command.publish(Header(stamp=stamp, frame_id="world"))
            self.to(t, Phase.ACQUIRE, "landing command")
            return LandResponse(accepted=True, reason="", stamp=stamp)

    def on_flight(self, msg) -> None:
        self.flight = msg

    def on_planner_tick(self, msg) -> None:
        self.planner_tick = node.now()

    def on_estimate(self, msg) -> None:
        self.estimate = estimate_from_msg(msg)

    def on_deck(self, msg) -> None:
        d = deck_state_from_msg(msg)
        self.sup.deck.update(DeckReport(d["t"], d["pitch"], d["pitch_rate"], d["pitch_target"]))

    def on_plan(self, msg) -> None:
        with self.lock:
            t = node.now()
            if self.sup.phase in DONE or self.cut:
                return
            if msg.status == LandingPlan.STATUS_WINDOW_MISSED:
                self.abort(t, f"aborted: landing window closing: {msg.reason}")
                return
            plan = plan_from_msg(msg)
            if plan.t0 < self.t_go_around:
                return              # planned before the go-around: superseded by it
            self.plan = plan
            if plan.kind is PlanKind.COOPERATIVE:
                self.replans += 1
                if self.sup.phase in (Phase.ACQUIRE, Phase.PLAN, Phase.APPROACH,
                                      Phase.GO_AROUND):
                    self.to(t, Phase.APPROACH, f"plan {plan.sequence}: touchdown in "
                            f"{plan.t_f:.2f} s")

    def on_odometry(self, msg) -> None:
        try:
            od = odometry_from_msg(msg)
            self.odometry_rate.count(od.t)
            with self.lock:
                self.step(node.control_time(od.t), od)
        finally:
            # Answered even when the message is rejected: the lockstep world must not wait
            # for an answer that cannot come.
            self.answer.answered(msg.header.stamp.to_sec())

    # -- the checks ----------------------------------------------------------------------------
    def to(self, t: float, phase: Phase, reason: str) -> None:
        changed = phase is not self.sup.phase
        self.sup.to(t, phase, reason)
        if changed:
            rospy.loginfo(f"supervisor: {t - (self.t_command or 0.0):.2f} s {phase.name}: "
                          f"{reason}")
            self.publish(t)

    def abort(self, t: float, reason: str) -> None:
        self.to(t, Phase.ABORT, reason)

    def step(self, t: float, od) -> None:
        sup, cfg, est, plan = self.sup, self.cfg, self.estimate, self.plan
        if sup.phase is Phase.IDLE or sup.phase in DONE:
            if t >= self.next_publish:
                self.publish(t)            # readiness (and the last phase) stay visible
            return
        if est is not None and est.lane_remaining_m is not None and est.lane_remaining_m <= 0.0 \
                and not self.cut:
            return self.abort(t, "window_missed: the platform reached the no-landing zone "
                              "before touchdown")
        if sup.odometry.jumped(od):
            return self.abort(t, f"aborted: odometry jump: position moved "
                              f"{sup.odometry.last_jump_m:.2f} m beyond its velocity between "
                              "samples")
        if est is not None and not self.cut and t - est.report_t > cfg.radio.link_timeout_s:
            return self.abort(t, f"aborted: radio link stale: no platform state for "
                              f"{t - est.report_t:.2f} s > {cfg.radio.link_timeout_s} s")
        silent = t - (self.planner_tick if self.planner_tick is not None else self.t_command)
        if sup.phase in PLANNER_NEEDED and silent > PLANNER_SILENT_S:
            return self.abort(t, f"aborted: planner silent for {silent:.2f} s > "
                              f"{PLANNER_SILENT_S} s")
        if est is None:
            if t - self.t_command > ACQUIRE_LIMIT_S:
                self.abort(t, f"target_lost: no platform estimate after {ACQUIRE_LIMIT_S} s")
            return
        platform = est.platform_at(t)
        normal = deck_normal(est.deck_pitch, est.heading)
        cooperative = plan is not None and plan.kind is not PlanKind.HOLD
        committed = cooperative and plan.touchdown_time - t < COMMIT_S
        height = float((od.p - platform.p_deck_world)[2]) - self.gear
        sinking = float(platform.v_world[2] - od.v[2])
        if cooperative and not self.cut and sup.check_due(committed, height, sinking):
            blocker = sup.commit_blocker(plan.touchdown_time, plan.deck_target_rad,
                                         est.sigma_relative, committed)
            if blocker is not None:
                sup.going_around(t, blocker)
                self.t_go_around = t
                rospy.loginfo(f"supervisor: GO_AROUND: {blocker}")
                self.plan = None
                self.publish(t)
                return
            self.deck_error = abs((sup.deck.report.pitch if sup.deck.report else 0.0)
                                  - plan.deck_target_rad)
        est_height = float((od.p - platform.p_deck_world) @ normal) - self.gear
        if committed and not self.cut:
            self.to(t, Phase.COMMIT, f"touchdown within {COMMIT_S} s; deck and estimate "
                    "checked")
        closing = -float((od.v - platform.v_world) @ normal)
        planned = plan.touchdown_time if plan is not None and \
            plan.kind is not PlanKind.HOLD else None
        drop = (self.closing_prev - closing) if self.closing_prev is not None else None
        self.closing_prev = closing
        if not self.cut and motors_to_idle(est_height, closing, t, planned, drop):
            self.cut = True
            self.to(t, Phase.TOUCHDOWN, f"gear {est_height:.3f} m above the deck, closing at "
                    f"{closing:.2f} m/s: motors to idle")
        if self.cut:
            still = est_height < ON_DECK_HEIGHT_M and float(
                np.linalg.norm(od.v - platform.v_world)) < ON_DECK_SPEED_M_S
            if not still:
                self.on_deck_since = None
            elif self.on_deck_since is None:
                self.on_deck_since = t
            elif t - self.on_deck_since >= LANDED_DWELL_S:
                self.to(t, Phase.LANDED, f"on the deck for {LANDED_DWELL_S} s")
        if t >= self.next_publish:
            self.publish(t)

    def publish(self, t: float) -> None:
        self.next_publish = t + 1.0 / STATUS_RATE_HZ
        sup, plan = self.sup, self.plan
        msg = SupervisorStatus(header=Header(stamp=rospy.Time.from_sec(t)), phase=int(sup.phase),
                               phase_name=sup.phase.name,
                               reason=sup.history[-1].reason if sup.history else "",
                               replans=self.replans, deck_pitch_error=self.deck_error,
                               time_to_touchdown=(plan.touchdown_time - t) if plan else -1.0,
                               go_arounds=sup.go_arounds, level_fallback=sup.level_fallback,
                               ready=self.planner_tick is not None
                               and t - self.planner_tick <= PLANNER_SILENT_S)
        if self.t_command is not None:
            msg.landing_command = rospy.Time.from_sec(self.t_command)
        self.pub.publish(msg)


def main() -> None:
    SupervisorNode()
    rospy.spin()
