"""Node `replay_summary` (replay.launch): what the replayed `ekf` and `planner` nodes answered
beside what the bag's drone flew, printed when the replay ends (rosbag play done, the launch
shutting down): the summary `coop-landing replay` prints (replay/report.py), per
plan flown vs replayed and the platform estimate against the truth or the flown estimate.
The nodes replay the estimator and the planner only: the bag's own supervisor status drives
the planner, so there are no replayed phases (`coop-landing replay` re-runs the sequencer
too, in process).

in: `landing_plan`, `platform_estimate` (the replayed nodes', in this namespace); `~bag`
the bag being played.
"""
from __future__ import annotations

import threading

import numpy as np
import rospy

from coop_landing.msg import LandingPlan, PlatformEstimate
from coop_landing.replay.drone_replay import Replayed, ReplayedPlan
from coop_landing.replay.report import compare, format_report
from coop_landing.ros import node
from coop_landing.ros.bag_inputs import DETECTIONS, PLAN_STATUS_NAMES, BagError, read_inputs
from coop_landing.ros.convert import estimate_from_msg


class ReplaySummaryNode:
    def __init__(self) -> None:
        self.cfg = node.start("replay_summary")
        self.bag = node.param("bag", "", str, lambda v: bool(v.strip()),
                              "a bag file (replay.launch bag:=FILE)")
        self.lock = threading.Lock()
        self.replayed = Replayed()
        # The bag is read while it plays, so that the shutdown only compares and prints
        # (roslaunch escalates to SIGTERM ~15 s after its SIGINT).
        self.inputs: object = None
        self.reader = threading.Thread(target=self.read, daemon=True)
        self.reader.start()
        self.guard = node.InputGuard()
        rospy.Subscriber("landing_plan", LandingPlan, self.guard.wrap("landing_plan",
                                                                    self.on_plan),
                         queue_size=50)
        rospy.Subscriber("platform_estimate", PlatformEstimate,
                         self.guard.wrap("platform_estimate", self.on_estimate), queue_size=200)
        rospy.on_shutdown(self.summary)

    def on_plan(self, msg) -> None:
        status = PLAN_STATUS_NAMES.get(msg.status)
        if status is None:
            return
        a = np.array([msg.terminal_acceleration.x, msg.terminal_acceleration.y,
                      msg.terminal_acceleration.z])
        with self.lock:
            self.replayed.plans.append(ReplayedPlan(
                msg.header.stamp.to_sec(), int(msg.sequence), status, float(msg.phi_opt),
                float(msg.t_f), a, msg.reason, True))

    def on_estimate(self, msg) -> None:
        est = estimate_from_msg(msg)
        if est is not None:
            with self.lock:
                self.replayed.estimates.append((est.t, est.p))

    def read(self) -> None:
        try:
            self.inputs = read_inputs(self.bag)
        except BagError as exc:
            self.inputs = exc

    def summary(self) -> None:
        self.reader.join()
        inputs = self.inputs
        if isinstance(inputs, BagError):
            print(f"replay summary: {inputs}", flush=True)
            return
        played = "recorded detections" if DETECTIONS in inputs.topics else "none"
        with self.lock:
            report = compare(inputs, self.replayed, self.cfg.planner.replan_period_s,
                             detections_from=played)
        print("replay summary (replay.launch: the ekf and planner nodes on the played bag)\n"
              + format_report(report, inputs.command_t), flush=True)


def main() -> None:
    ReplaySummaryNode()
    rospy.spin()
