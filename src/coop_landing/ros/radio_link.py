"""Node `radio_link`: one end of the drone<->platform radio (the paper's LoRa), one on each
side; the only thing that crosses between the two namespaces.

`~side: drone` sends each landing plan's summary (PLAN_SUMMARY) and each `servo_aid`
(SERVO_AID, the drone camera's pose for the deck's visual servo) and publishes what arrives
as `radio/platform_state` (DeckState) and `radio/relative_observation`;
`~side: platform` sends `deck/state` at `radio/platform_state_rate_hz` (PLATFORM_STATE; at
once when the platform's velocity changes: platform/reports.py's StateSchedule) and
every `relative_observation` (z^p), and publishes arriving plans as `radio/plan_summary`
(DeckCommand, mode TRACK: the drone's request) and servo aids as `radio/servo_aid`
(ServoAid stamped with its arrival). Frames are coop_landing.link.radio's
(CRC, version, sequence); the decoder drops and counts malformed or replayed ones
(~diagnostics). `~transport: serial` uses the modem on `radio/serial_port`; `emulated` (sim)
sends UDP datagrams to the other end through the link model (latency, jitter, loss,
bandwidth of config/radio.yaml), timed in ROS time: each message as of its stamp, in stamp
order (link/outbox.py), held by the receiver until it arrives. In lockstep each end ticks
on /clock and answers each tick (`drone_radio`, `platform_radio`), so what arrives by a
sim time is delivered by it on any machine.
Faults: radio_loss=P, radio_latency=S (both ends); radio_dead=T0 (drone end, both
directions: nothing passes T0 s after the landing command).
"""
from __future__ import annotations

import threading

import rospy
from rosgraph_msgs.msg import Clock

from coop_landing.control.deck import DeckMode
from coop_landing.faults.spec import with_conditions
from coop_landing.link.outbox import Outbox
from coop_landing.link.radio import (
    FrameDecoder,
    MessageType,
    Sender,
    pack_covariance,
)
from coop_landing.link.radio_transport import LinkModel, SerialRadio, UdpEmulated
from coop_landing.msg import (
    DeckCommand,
    DeckState,
    LandingPlan,
    RelativeObservation,
    ServoAid,
    SupervisorStatus,
)
from coop_landing.platform.deck_side import PlanSummary
from coop_landing.platform.reports import (
    StateSchedule,
    platform_state_fields,
    reported_target,
)
from coop_landing.platform.servo_aid import ServoAid as ServoAidData
from coop_landing.ros import node
from coop_landing.ros.convert import (
    deck_command_to_msg,
    deck_state_from_msg,
    plan_from_msg,
    radio_relative_to_msg,
    radio_state_to_msg,
    relative_observation_from_msg,
    servo_aid_from_msg,
    servo_aid_to_msg,
)

TICK_S = 0.01           # [s] delivery resolution (the in-process runner's control period)


class RadioLinkNode:
    def __init__(self) -> None:
        cfg = node.start("radio_link")
        self.side = node.param("side", "drone", str, lambda v: v in ("drone", "platform"),
                               "drone or platform")
        transport = node.param("transport", "emulated", str,
                               lambda v: v in ("emulated", "serial"), "emulated or serial")
        self.faults = node.faults_param()
        cfg, _ = with_conditions(cfg, None, radio_loss=self.faults.get("radio_loss"),
                                 radio_latency_s=self.faults.get("radio_latency"))
        self.cfg = cfg
        r = cfg.radio
        # The modem sends at once; the emulator in stamp order, half its latency later.
        self.outbox = None if transport == "serial" else Outbox(0.5 * r.latency_s)
        if self.outbox is not None and 0.5 * r.latency_s < TICK_S:
            rospy.logwarn(f"radio_link: latency {r.latency_s} s < {2 * TICK_S} s: a frame "
                          "may be sent after its arrival tick; deliveries may differ run to run")
        if transport == "serial":
            try:
                self.transport = SerialRadio(r.serial_port, r.baudrate)
            except OSError as exc:
                node.fail_start(str(exc))
        else:
            local = node.param("local_port", 14600, int, lambda v: 1024 <= v <= 65535,
                               "a UDP port in 1024..65535")
            peer = node.param("peer_port", 14601, int, lambda v: 1024 <= v <= 65535,
                              "a UDP port in 1024..65535")
            seed = node.param("seed", 0, int, lambda v: v >= 0, "a non-negative integer")
            model = LinkModel(r.latency_s, r.jitter_s, r.loss, r.bandwidth_bps)
            try:
                self.transport = UdpEmulated(model, seed * 2 + (1 if self.side == "platform"
                                                                else 2), local, peer)
            except OSError as exc:
                node.fail_start(f"parameter ~local_port: cannot bind {local}: {exc}")
        self.lock = threading.Lock()
        self.sender, self.decoder = Sender(), FrameDecoder()
        self.guard = node.InputGuard()
        self.t_command: float | None = None
        self.schedule = StateSchedule(cfg.radio.platform_state_rate_hz)
        if self.side == "drone":
            self.pub_state = rospy.Publisher("radio/platform_state", DeckState, queue_size=10,
                                             tcp_nodelay=True)
            self.pub_rel = rospy.Publisher("radio/relative_observation", RelativeObservation,
                                           queue_size=10, tcp_nodelay=True)
            subs = (("landing_plan", LandingPlan, self.on_plan),
                    ("supervisor/status", SupervisorStatus, self.on_status),
                    ("servo_aid", ServoAid, self.on_servo_aid))
        else:
            self.pub_plan = rospy.Publisher("radio/plan_summary", DeckCommand, queue_size=10,
                                            tcp_nodelay=True, latch=True)
            self.pub_aid = rospy.Publisher("radio/servo_aid", ServoAid, queue_size=10,
                                           tcp_nodelay=True)
            subs = (("deck/state", DeckState, self.on_deck_state),
                    ("relative_observation", RelativeObservation, self.on_relative))
        for topic, kind, callback in subs:
            rospy.Subscriber(topic, kind, self.guard.wrap(topic, callback), queue_size=10,
                             tcp_nodelay=True)
        if node.lockstep():
            self.answer = node.LockstepAnswer(f"{self.side}_radio")
            rospy.Subscriber("/clock", Clock, self.guard.wrap("/clock", self.on_clock),
                             queue_size=50, tcp_nodelay=True)
        else:
            node.timer(TICK_S, lambda _: self.tick(node.now()))
        node.timer(1.0, lambda _: self.report())

    def dead(self, t: float) -> bool:
        dead = self.faults.get("radio_dead")
        return dead is not None and self.t_command is not None and t - self.t_command >= dead

    def send(self, kind: MessageType, stamp: float, fields: dict) -> None:
        """Send a message measured at `stamp` [s]: the modem at once, the emulator as of
        the stamp (in lockstep; else as of the later of now and the stamp) at a tick."""
        t = node.control_time(stamp)
        with self.lock:
            if self.outbox is not None:
                self.outbox.put(t, kind.value, (stamp, fields))
            elif not self.dead(t):
                try:
                    self.transport.send(self.sender.frame(kind, stamp, fields), t)
                except (ValueError, OverflowError) as exc:    # a field the frame cannot carry
                    self.guard.reject("radio", f"{kind.name} not sent: {exc}")

    # -- drone end ---------------------------------------------------------------------------
    def on_status(self, msg) -> None:
        if msg.landing_command.to_sec() > 0.0 and self.t_command is None:
            self.t_command = msg.landing_command.to_sec()

    def on_plan(self, msg) -> None:
        if msg.status not in (LandingPlan.STATUS_OK, LandingPlan.STATUS_HOLD):
            return
        plan = plan_from_msg(msg)
        self.send(MessageType.PLAN_SUMMARY, plan.t0, plan.summary_fields())

    def on_servo_aid(self, msg) -> None:
        _, aid = servo_aid_from_msg(msg)
        self.send(MessageType.SERVO_AID, aid.t, aid.fields())

    # -- platform end ------------------------------------------------------------------------
    def on_deck_state(self, msg) -> None:
        d = deck_state_from_msg(msg)
        if not self.schedule.due(d["t"], d["v"]):
            return
        self.send(MessageType.PLATFORM_STATE, d["t"], platform_state_fields(
            d["p"], d["v"], d["heading"], d["pitch"], d["roll"], d["pitch_rate"],
            d["roll_rate"], d["accel_norm"], d["lane_remaining_m"],
            reported_target(d["mode"], d["pitch_target"]),
            d["position_sigma_m"], d["velocity_sigma_m_s"]))

    def on_relative(self, msg) -> None:
        t, source, p_rel, C = relative_observation_from_msg(msg)
        self.send(MessageType.RELATIVE_OBSERVATION, t, {
            "source": source, "p_rel": p_rel, "covariance": pack_covariance(C)})

    # -- both --------------------------------------------------------------------------------
    def on_clock(self, msg) -> None:
        t = msg.clock.to_sec()
        try:
            self.tick(t)
        finally:
            self.answer.answered(t)

    def tick(self, t: float) -> None:
        """Put what is due on the air, deliver what has arrived by t [s]."""
        with self.lock:
            for out in self.outbox.due(t) if self.outbox is not None else ():
                kind, (stamp, fields) = MessageType(out.kind), out.message
                if self.dead(out.stamp):
                    continue
                try:
                    self.transport.send(self.sender.frame(kind, stamp, fields), out.stamp)
                except (ValueError, OverflowError) as exc:    # a field the frame cannot carry
                    self.guard.reject("radio", f"{kind.name} not sent: {exc}")
            data = self.transport.receive(t)
        if self.dead(t):
            return
        for message in self.decoder.feed(data, t):
            self.deliver(message, t)

    def deliver(self, message, t: float) -> None:
        f = message.fields
        if self.side == "drone" and message.kind is MessageType.PLATFORM_STATE:
            self.pub_state.publish(radio_state_to_msg(message.stamp_s, f))
        elif self.side == "drone" and message.kind is MessageType.RELATIVE_OBSERVATION:
            self.pub_rel.publish(radio_relative_to_msg(message.stamp_s, f))
        elif self.side == "platform" and message.kind is MessageType.PLAN_SUMMARY:
            summary = PlanSummary.from_fields(f)
            self.pub_plan.publish(deck_command_to_msg(
                t, DeckMode.TRACK, summary.pitch_target, summary.touchdown_time,
                summary.sequence, touchdown=summary.landing))
        elif self.side == "platform" and message.kind is MessageType.SERVO_AID:
            try:
                aid = ServoAidData.from_fields(message.stamp_s, f)
            except ValueError as exc:
                self.guard.reject("radio", str(exc))
                return
            self.pub_aid.publish(servo_aid_to_msg(t, aid))
        else:
            self.guard.reject("radio", f"{message.kind.name} is not for the {self.side} end")

    def report(self) -> None:
        self.guard.values.update({f"radio dropped {k}": str(v)
                                  for k, v in self.decoder.counts.items()})


def main() -> None:
    RadioLinkNode()
    rospy.spin()
