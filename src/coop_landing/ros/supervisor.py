"""Node `supervisor` (drone): hosts the landing sequencer (guidance/sequencer.py), the one
copy of the landing's decisions, on every odometry message; the operator's `land` service
(accepted once the FC is armed in OFFBOARD, the platform's state comes over the radio and the
planner is warm, else refused with the reason, guidance/readiness.py; accepted,
`landing_command` is published).

in: `mavros/odometry`, `mavros/state`, `platform_estimate`, `radio/platform_state` (the deck
report), `landing_plan`, `planner/tick` (the planner's sign of life);
out: `supervisor/status` (SupervisorStatus) at STATUS_RATE_HZ and on each transition.
"""
from __future__ import annotations

import threading
from collections import deque

import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from coop_landing.guidance.readiness import landing_refusal
from coop_landing.guidance.sequencer import LandingSequencer
from coop_landing.msg import (
    DeckState,
    FlightStatus,
    LandingPlan,
    PlatformEstimate,
    SupervisorStatus,
)
from coop_landing.ros import node
from coop_landing.ros.convert import (
    estimate_from_msg,
    odometry_from_msg,
    plan_from_msg,
    platform_report_from_msg,
)
from coop_landing.srv import Land, LandResponse

STATUS_RATE_HZ = 50.0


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


class SupervisorNode:
    def __init__(self) -> None:
        self.cfg = node.start("supervisor")
        c = self.cfg
        self.seq = LandingSequencer(c)
        self.silent_s = c.supervisor.planner_silent_s
        self.lock = threading.Lock()
        self.estimate = None
        self.next_publish = 0.0
        self.planner_tick: float | None = None
        self.flight = None
        self.odometry_rate = RateCounter()
        self.guard = node.InputGuard(self.cfg)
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
            f, report = self.flight, self.seq.sup.deck.report
            refusal = landing_refusal(
                self.seq.phase.name, f is not None and f.armed, f is not None and f.offboard,
                None if report is None else t - report.t, self.cfg.radio.link_timeout_s,
                None if self.planner_tick is None else t - self.planner_tick,
                self.silent_s, self.odometry_rate.rate_hz(t), self.cfg.controller.rate_hz)
            if refusal is not None:
                rospy.loginfo(f"supervisor: landing command refused: {refusal}")
                return LandResponse(accepted=False, reason=refusal)
            stamp = rospy.Time.from_sec(t)
            self.pub_command.publish(Header(stamp=stamp, frame_id="world"))
            before = len(self.seq.sup.history)
            self.seq.command(t)
            self.transitioned(t, before)
            return LandResponse(accepted=True, reason="", stamp=stamp)

    def on_flight(self, msg) -> None:
        self.flight = msg

    def on_planner_tick(self, msg) -> None:
        self.planner_tick = node.now()

    def on_estimate(self, msg) -> None:
        self.estimate = estimate_from_msg(msg)

    def on_deck(self, msg) -> None:
        self.seq.on_deck_report(platform_report_from_msg(msg))

    def on_plan(self, msg) -> None:
        with self.lock:
            t, before = node.now(), len(self.seq.sup.history)
            if msg.status == LandingPlan.STATUS_WINDOW_MISSED:
                self.seq.window_closing(t, msg.reason)
            else:
                self.seq.on_plan(t, plan_from_msg(msg))
            self.transitioned(t, before)

    def on_odometry(self, msg) -> None:
        try:
            od = odometry_from_msg(msg)
            self.odometry_rate.count(od.t)
            with self.lock:
                t, before = node.control_time(od.t), len(self.seq.sup.history)
                step = self.seq.step(t, od, self.estimate, self.planner_tick)
                if step.go_around is not None:
                    rospy.loginfo(f"supervisor: GO_AROUND: {step.go_around}")
                self.transitioned(t, before, force=step.go_around is not None)
                if t >= self.next_publish:
                    self.publish(t)    # readiness (and the last phase) stay visible
        finally:
            # Answered even when the message is rejected: the lockstep world must not wait
            # for an answer that cannot come.
            self.answer.answered(msg.header.stamp.to_sec())

    # -- output ------------------------------------------------------------------------------
    def transitioned(self, t: float, before: int, force: bool = False) -> None:
        """Log and publish each transition since history entry `before` at once, one status
        each (the controller and planner follow the phase; tools read the sequence)."""
        new = self.seq.sup.history[before:]
        for tr in new:
            rospy.loginfo(f"supervisor: {tr.t - (self.seq.t_command or 0.0):.2f} s "
                          f"{tr.phase.name}: {tr.reason}")
            self.publish(t, tr)
        if force and not new:
            self.publish(t)

    def publish(self, t: float, transition=None) -> None:
        self.next_publish = t + 1.0 / STATUS_RATE_HZ
        seq = self.seq
        plan = seq.plan
        phase = transition.phase if transition is not None else seq.phase
        reason = transition.reason if transition is not None else seq.reason
        msg = SupervisorStatus(header=Header(stamp=rospy.Time.from_sec(t)),
                               phase=int(phase), phase_name=phase.name,
                               reason=reason, replans=seq.replans,
                               deck_pitch_error=seq.deck_error,
                               time_to_touchdown=(plan.touchdown_time - t) if plan else -1.0,
                               go_arounds=seq.sup.go_arounds,
                               level_fallback=seq.sup.level_fallback,
                               camera_fixed=seq.fixed,
                               ready=self.planner_tick is not None
                               and t - self.planner_tick <= self.silent_s)
        if seq.t_command is not None:
            msg.landing_command = rospy.Time.from_sec(seq.t_command)
        self.pub.publish(msg)


def main() -> None:
    SupervisorNode()
    rospy.spin()
