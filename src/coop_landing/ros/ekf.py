"""Node `ekf` (drone): the bidirectional EKF (Eq. 11-12) on the drone's computer.

in: `landing_command` (the estimate starts there), `mavros/odometry` (drives the
prediction; position pseudo-measurement at 10 Hz), `tag_detections` (z^b, drone camera),
`radio/platform_state` (platform velocity, deck report), `radio/relative_observation`
(z^p from the platform's upward camera);
out: `platform_estimate` (PlatformEstimate) at the odometry rate.
The same calls, in the same order, as the in-process runner's drone side.
"""
from __future__ import annotations

import math
import threading

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from std_msgs.msg import Header

from coop_landing.estimation.ekf import BidirectionalEKF
from coop_landing.guidance.landing import (
    ODOM_POSITION_PERIOD_S,
    ODOM_POSITION_SIGMA_M,
    PLATFORM_VELOCITY_SIGMA,
)
from coop_landing.msg import DeckState, PlatformEstimate, RelativeObservation, TagDetectionArray
from coop_landing.perception.extrinsics import (
    DRONE_TAG_IN_BODY,
    T_BODY_DRONE_CAMERA,
    drone_camera_rotation,
)
from coop_landing.ros import node
from coop_landing.ros.convert import (
    deck_state_from_msg,
    odometry_from_msg,
    relative_observation_from_msg,
    tag_detections_from_msg,
)


def largest_sigma(P: np.ndarray) -> float:
    return math.sqrt(max(float(np.max(np.linalg.eigvalsh(0.5 * (P + P.T)))), 0.0))


class EkfNode:
    def __init__(self) -> None:
        self.cfg = node.start("ekf")
        self.ekf = BidirectionalEKF(self.cfg.estimator)
        self.R_body_optical = drone_camera_rotation(self.cfg.camera.drone_camera_tilt_rad)
        self.fx = self.cfg.camera.drone.fx_px
        self.tag_id = self.cfg.platform.tag_id
        self.lock = threading.Lock()
        self.od = None
        self.view: dict | None = None
        self.next_position_update = -math.inf
        self.t_command = math.inf     # the first platform report after it starts the EKF
        self.guard = node.InputGuard()
        self.pub = rospy.Publisher("platform_estimate", PlatformEstimate, **node.FAST)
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
        the platform already at speed, as in the in-process runner."""
        with self.lock:
            self.ekf = BidirectionalEKF(self.cfg.estimator)
            self.t_command = msg.stamp.to_sec()
            self.next_position_update = -math.inf

    def on_odometry(self, msg) -> None:
        od = odometry_from_msg(msg)
        with self.lock:
            self.od = od
            ekf = self.ekf
            if not ekf.initialised and self.view is not None and \
                    self.view["t"] >= self.t_command:
                v = self.view
                ekf.initialise(min(v["t"], od.t), od.p, v["p"], v["v"], 0.3, 0.3, od.v)
            if ekf.initialised:
                ekf.predict_to(od.t, od.v)
                if od.t + 1e-9 >= self.next_position_update:
                    self.next_position_update = max(self.next_position_update
                                                    + ODOM_POSITION_PERIOD_S, od.t)
                    ekf.update_drone_position(od.t, od.p, ODOM_POSITION_SIGMA_M)
            self.publish(od.t)

    def on_platform_state(self, msg) -> None:
        state = deck_state_from_msg(msg)
        with self.lock:
            self.view = state
            if self.ekf.initialised:
                self.ekf.update_platform_velocity(state["t"], state["v"],
                                                  PLATFORM_VELOCITY_SIGMA)

    def on_relative(self, msg) -> None:
        t, _, p_rel, C = relative_observation_from_msg(msg)
        with self.lock:
            if self.ekf.initialised and self.od is not None:
                # z^p measures the deck relative to the drone's tag: add the tag's offset.
                z = p_rel + self.od.R @ DRONE_TAG_IN_BODY
                self.ekf.update_relative_covariance(t, z, C, "platform_camera")

    def on_detections(self, msg) -> None:
        t, found = tag_detections_from_msg(msg)
        found = [f for f in found if f[0] == self.tag_id]
        with self.lock:
            od = self.od
            if not found or od is None or not self.ekf.initialised:
                return
            p_cam_tag = found[0][1]
            R_wc = od.R @ self.R_body_optical
            z = od.R @ T_BODY_DRONE_CAMERA + R_wc @ p_cam_tag
            self.ekf.update_relative(t, z, R_wc, float(p_cam_tag[2]), self.fx, "drone_camera",
                                     omega_b=od.R @ od.omega_body)

    # -- output ------------------------------------------------------------------------------
    def publish(self, t: float) -> None:
        ekf, view = self.ekf, self.view
        msg = PlatformEstimate(header=Header(stamp=rospy.Time.from_sec(ekf.t if
                                                                       ekf.initialised else t),
                                             frame_id="world"))
        if ekf.initialised and view is not None:
            p, v = ekf.p_p, ekf.v_p
            msg.valid = bool(np.all(np.isfinite(p)) and np.all(np.isfinite(v)))
            if msg.valid:
                msg.position.x, msg.position.y, msg.position.z = (float(c) for c in p)
                msg.velocity.x, msg.velocity.y, msg.velocity.z = (float(c) for c in v)
                msg.sigma_relative = largest_sigma(ekf.relative()[1])
                msg.sigma_velocity = largest_sigma(ekf.P[6:9, 6:9])
        if view is not None:
            msg.heading = view["heading"]
            msg.report_stamp = rospy.Time.from_sec(view["t"])
            msg.deck_pitch, msg.deck_pitch_rate = view["pitch"], view["pitch_rate"]
            msg.deck_pitch_target = view["pitch_target"]
            lane = view["lane_remaining_m"]      # None: radio_link decoded "no lane known"
            msg.lane_known = lane is not None
            msg.lane_remaining = lane if lane is not None else 0.0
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
