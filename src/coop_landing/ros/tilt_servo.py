"""Node `tilt_servo` (platform): the deck's active control. Level without a plan; once the
deck must start moving to reach phi_opt by the touchdown (delay plus rate-limited travel
plus `deck_control/track_margin_s`), TRACK phi_opt; level again when the drone's radio has
been silent for `radio/link_timeout_s` before the planned touchdown (after it the deck
holds: the drone may be on it).

in: `radio/plan_summary` (DeckCommand from the drone's plan), `deck/state`;
out: `deck/command` (DeckCommand to the deck joints: the sim world or the servo driver).
Fault deck_delay=S: the actuation is held back S s after the deck first wanted to move
(paper Experiment 3). The same rules as the in-process runner's platform side.
"""
from __future__ import annotations

import math

import rospy

from coop_landing.control.deck import DeckMode, DeckTiltController, link_lost_before_touchdown
from coop_landing.faults.actuation import ActuationHold
from coop_landing.msg import DeckCommand, DeckState
from coop_landing.ros import node
from coop_landing.ros.convert import deck_command_from_msg, deck_command_to_msg, deck_state_from_msg

RETARGET_RAD = math.radians(0.5)    # a new target only when it differs by more than this


class TiltServoNode:
    def __init__(self) -> None:
        self.cfg = node.start("tilt_servo")
        self.faults = node.faults_param()
        self.ctrl = DeckTiltController(self.cfg.deck_control, self.cfg.platform)
        self.plan: dict | None = None
        self.plan_t = -math.inf
        self.target: float | None = None
        self.hold = ActuationHold(self.faults.get("deck_delay"))
        self.guard = node.InputGuard()
        self.pub = rospy.Publisher("deck/command", DeckCommand, queue_size=5, tcp_nodelay=True)
        rospy.Subscriber("radio/plan_summary", DeckCommand,
                         self.guard.wrap("radio/plan_summary", self.on_plan), queue_size=10,
                         tcp_nodelay=True)
        rospy.Subscriber("deck/state", DeckState, self.guard.wrap("deck/state", self.on_state),
                         **node.FAST)

    def on_plan(self, msg) -> None:
        command = deck_command_from_msg(msg)
        if abs(command["pitch_target"]) > self.cfg.platform.tilt_max_rad + 1e-9:
            self.guard.reject("radio/plan_summary", f"phi_opt {command['pitch_target']:.3f} "
                              f"rad beyond the deck's {self.cfg.platform.tilt_max_rad} rad")
            return
        self.plan = command
        self.plan_t = node.now()

    def on_state(self, msg) -> None:
        deck = deck_state_from_msg(msg)
        t = node.now()
        plan = self.plan
        if link_lost_before_touchdown(t, plan and plan["needed_by"], self.plan_t, self.cfg):
            plan = None                       # the drone has gone quiet: level the deck
        mode = self.ctrl.mode_for(t, plan["needed_by"] if plan else None, deck["pitch"],
                                  plan["pitch_target"] if plan else None)
        target = plan["pitch_target"] if mode is DeckMode.TRACK else (
            0.0 if mode is DeckMode.LEVEL and self.target is not None else None)
        if target is not None and (self.target is None or abs(self.target - target)
                                   > RETARGET_RAD) and self.hold.accepts(t):
            self.target = target
            self.pub.publish(deck_command_to_msg(t, DeckMode.TRACK if mode is DeckMode.TRACK
                                                 else DeckMode.LEVEL, target,
                                                 plan["needed_by"] if plan else 0.0,
                                                 plan["plan_sequence"] if plan else 0))


def main() -> None:
    TiltServoNode()
    rospy.spin()
