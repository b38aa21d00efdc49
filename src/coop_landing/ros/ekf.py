"""Node `ekf` (drone): the bidirectional EKF (Eq. 11-12) on the drone's computer, fed by the
estimator front (estimation/front.py, the in-process runner's too).

in: `landing_command` (the estimate starts there), `mavros/odometry` (drives the
prediction; position pseudo-measurement at 10 Hz), `tag_detections` (z^b, drone camera),
`radio/platform_state` (platform velocity, deck report), `radio/relative_observation`
(z^p from the platform's upward camera);
out: `platform_estimate` (PlatformEstimate) at the odometry rate; `servo_aid` (ServoAid:
the drone camera's pose relative to the deck for the deck's visual servo, at
radio/servo_aid_rate_hz, platform/servo_aid.py; the radio carries it); `tag_prediction`
(nav_msgs/Odometry in `~camera_frame`, default drone/camera_optical: where the deck tag
should be in the drone camera, its normal and velocity there, for the detector's region of
interest; ros/convert/camera.py) at each odometry once the EKF runs.
"""
from __future__ import annotations

import threading

import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from coop_landing.estimation.front import EstimatorFront
from coop_landing.msg import (
    DeckState,
    PlatformEstimate,
    RelativeObservation,
    ServoAid,
    TagDetectionArray,
)
from coop_landing.platform.servo_aid import AidSchedule
from coop_landing.ros import node
from coop_landing.ros.convert import (
    estimate_to_msg,
    odometry_from_msg,
    platform_report_from_msg,
    relative_observation_from_msg,
    servo_aid_to_msg,
    tag_detections_from_msg,
    tag_prediction_to_msg,
)


class EkfNode:
    def __init__(self) -> None:
        self.cfg = node.start("ekf")
        c = self.cfg
        self.front = EstimatorFront(c.estimator, c.supervisor, c.camera.drone_camera_tilt_rad,
                                    c.camera.drone.fx_px)
        self.tag_id = c.platform.tag_id
        self.camera_frame = node.param("camera_frame", "drone/camera_optical", str,
                                       lambda v: bool(v.strip()), "a frame id")
        self.lock = threading.Lock()
        self.guard = node.InputGuard(self.cfg)
        self.pub = rospy.Publisher("platform_estimate", PlatformEstimate, **node.FAST)
        self.pub_prediction = rospy.Publisher("tag_prediction", Odometry, **node.FAST)
        self.pub_aid = rospy.Publisher("servo_aid", ServoAid, queue_size=10, tcp_nodelay=True)
        self.aid_schedule = AidSchedule(c.radio.servo_aid_rate_hz)
        for topic, kind, callback in (
                ("mavros/odometry", Odometry, self.on_odometry),
                ("tag_detections", TagDetectionArray, self.on_detections),
                ("radio/platform_state", DeckState, self.on_platform_state),
                ("radio/relative_observation", RelativeObservation, self.on_relative),
                ("landing_command", Header, self.on_command)):
            rospy.Subscriber(topic, kind, self.guard.wrap(topic, callback), queue_size=10,
                             tcp_nodelay=True)

    # -- inputs ------------------------------------------------------------------------------
    def on_command(self, msg) -> None:
        """The estimate is for one landing: it starts (afresh) at the landing command, with
        the platform already at speed; the deck report so far stays."""
        with self.lock:
            self.front.start(msg.stamp.to_sec())

    def on_odometry(self, msg) -> None:
        od = odometry_from_msg(msg)
        with self.lock:
            self.front.on_odometry(od)
            aid = self.front.servo_aid(od.t) if self.aid_schedule.due(od.t) else None
            self.publish(od.t)
            prediction = self.front.tag_prediction(od.t, self.tag_id)
        if aid is not None:
            self.pub_aid.publish(servo_aid_to_msg(od.t, aid))
        if prediction is not None:
            self.pub_prediction.publish(tag_prediction_to_msg(od.t, prediction,
                                                                  self.camera_frame))

    def on_platform_state(self, msg) -> None:
        report = platform_report_from_msg(msg)
        with self.lock:
            self.front.on_platform_report(report)

    def on_relative(self, msg) -> None:
        t, _, p_rel, C = relative_observation_from_msg(msg)
        with self.lock:
            self.front.on_relative(t, p_rel, C)

    def on_detections(self, msg) -> None:
        t, found = tag_detections_from_msg(msg)
        found = [f for f in found if f[0] == self.tag_id]
        if found:
            with self.lock:
                self.front.on_detection(t, found[0][1])

    # -- output ------------------------------------------------------------------------------
    def publish(self, t: float) -> None:
        ekf = self.front.ekf
        msg = estimate_to_msg(ekf.t if ekf.initialised else t, self.front.estimate(),
                              self.front.report)
        c = ekf.counters
        self.guard.values.update(fused=str(c.fused), fused_late=str(c.fused_late),
                                 rejected_gate=str(c.rejected_gate),
                                 rejected_too_old=str(c.rejected_too_old),
                                 rejected_non_finite=str(c.rejected_non_finite),
                                 by_source=str(c.by_label))
        msg.updates = c.fused
        msg.rejected = c.rejected_non_finite + c.rejected_gate + c.rejected_too_old
        self.pub.publish(msg)


def main() -> None:
    EkfNode()
    rospy.spin()
