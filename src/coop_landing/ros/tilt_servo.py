"""Node `tilt_servo` (platform): the deck's active control, hosting the platform's deck
decisions (platform/deck_side.py, the in-process runner's too): level without a plan, SERVO
while there is time, TRACK phi_opt once the deck must start moving, level from a landing
plan's planned touchdown on (the drone is down), level on a silent radio before it.

in: `radio/plan_summary` (DeckCommand from the drone's plan), `radio/servo_aid` (the drone
camera's pose for SERVO, Eq. 24), `deck/state`;
out: `deck/command` (DeckCommand to the deck joints: the sim world or the servo driver),
stamped with the deck state it answers. A plan summary or servo aid takes effect at the
first deck state after its arrival. In lockstep each deck state is answered (`tilt_servo`) by its
command or, when there is none, on `/lockstep/answers`; the world applies a command the
lockstep latency after its state, on any machine.
Fault deck_delay=S: the actuation is held back S s after the deck first wanted to move
(paper Experiment 3).
"""
from __future__ import annotations

import threading
from collections import deque

import rospy

from coop_landing.faults.actuation import ActuationHold
from coop_landing.msg import DeckCommand, DeckState, ServoAid
from coop_landing.platform.deck_side import DeckSide, PlanSummary
from coop_landing.ros import node
from coop_landing.ros.convert import (
    deck_command_from_msg,
    deck_command_to_msg,
    deck_state_from_msg,
    servo_aid_from_msg,
)


class TiltServoNode:
    def __init__(self) -> None:
        self.cfg = node.start("tilt_servo")
        faults = node.faults_param()
        self.side = DeckSide(self.cfg, ActuationHold(faults.get("deck_delay")))
        self.guard = node.InputGuard()
        self.pub = rospy.Publisher("deck/command", DeckCommand, queue_size=5, tcp_nodelay=True)
        self.answer = node.LockstepAnswer("tilt_servo")
        self.lock = threading.Lock()
        self.plans: deque = deque(maxlen=8)      # (stamp [s], PlanSummary) not yet applied
        self.aids: deque = deque(maxlen=8)       # (arrival [s], ServoAid) not yet applied
        rospy.Subscriber("radio/plan_summary", DeckCommand,
                         self.guard.wrap("radio/plan_summary", self.on_plan), queue_size=10,
                         tcp_nodelay=True)
        rospy.Subscriber("radio/servo_aid", ServoAid,
                         self.guard.wrap("radio/servo_aid", self.on_aid), queue_size=10,
                         tcp_nodelay=True)
        rospy.Subscriber("deck/state", DeckState, self.guard.wrap("deck/state", self.on_state),
                         **node.FAST)

    def on_plan(self, msg) -> None:
        c = deck_command_from_msg(msg)
        with self.lock:
            self.plans.append((node.control_time(c["t"]), PlanSummary(
                c["pitch_target"], c["needed_by"], c["plan_sequence"], c["touchdown"])))

    def on_aid(self, msg) -> None:
        arrival, aid = servo_aid_from_msg(msg)
        with self.lock:
            self.aids.append((node.control_time(arrival), aid))

    def on_state(self, msg) -> None:
        command = None
        try:
            with self.lock:
                state = deck_state_from_msg(msg)
                t = node.control_time(state["t"])
                while self.plans and self.plans[0][0] < t:
                    refusal = self.side.on_plan(*self.plans.popleft())
                    if refusal is not None:
                        self.guard.reject("radio/plan_summary", refusal)
                while self.aids and self.aids[0][0] < t:
                    self.side.on_servo_aid(self.aids.popleft()[1])
                command = self.side.step(t, state["pitch"], state["roll"])
            if command is not None:
                self.pub.publish(deck_command_to_msg(t, command.mode, command.pitch,
                                                     command.needed_by, command.sequence,
                                                     roll=command.roll))
        finally:
            if command is None:
                self.answer.answered(msg.header.stamp.to_sec())


def main() -> None:
    TiltServoNode()
    rospy.spin()
