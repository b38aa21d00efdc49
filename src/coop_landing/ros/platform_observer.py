"""Node `platform_observer` (platform): z^p of Eq. 12 from the upward camera. The drone's
tag seen in the camera (`tag_detections`), the camera's pose at that image (`camera/pose`:
AGV localisation and the mount), and the deck centre (`deck/state`, carried to the image
time at the platform's velocity) give the deck centre relative to the drone's tag in the
world frame, with its covariance R^p (platform/reports.py, the in-process runner's too).

out: `relative_observation` (RelativeObservation, stamp = capture time), sent on by the
platform's radio_link. In lockstep it answers each image's detections
(`platform_observer`) once its observation, if any, is out.
"""
from __future__ import annotations

from collections import deque

import numpy as np
import rospy
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Header

from coop_landing.msg import DeckState, RelativeObservation, TagDetectionArray
from coop_landing.platform.reports import relative_observation
from coop_landing.ros import node
from coop_landing.ros.convert import (
    MessageError,
    deck_state_from_msg,
    pose_from_msg,
    tag_detections_from_msg,
)

HISTORY = 64           # camera poses and deck states kept to match image stamps
MATCH_S = 0.02         # a camera pose this close to the image stamp belongs to it


class PlatformObserverNode:
    def __init__(self) -> None:
        self.cfg = node.start("platform_observer")
        self.fx = self.cfg.camera.platform.fx_px
        self.tag_id = self.cfg.camera.drone_tag_id
        self.poses: deque = deque(maxlen=HISTORY)
        self.decks: deque = deque(maxlen=HISTORY)
        self.guard = node.InputGuard()
        self.pub = rospy.Publisher("relative_observation", RelativeObservation, queue_size=10,
                                   tcp_nodelay=True)
        self.answer = node.LockstepAnswer("platform_observer")
        rospy.Subscriber("camera/pose", PoseStamped,
                         self.guard.wrap("camera/pose", self.on_pose), queue_size=10)
        rospy.Subscriber("deck/state", DeckState, self.guard.wrap("deck/state", self.on_deck),
                         queue_size=10)
        rospy.Subscriber("tag_detections", TagDetectionArray,
                         self.guard.wrap("tag_detections", self.answering), queue_size=10)

    def on_pose(self, msg) -> None:
        self.poses.append(pose_from_msg(msg))

    def on_deck(self, msg) -> None:
        self.decks.append(deck_state_from_msg(msg))

    def answering(self, msg) -> None:
        try:
            self.on_detections(msg)
        finally:
            self.answer.answered(msg.header.stamp.to_sec())

    def on_detections(self, msg) -> None:
        t, found = tag_detections_from_msg(msg)
        found = [f for f in found if f[0] == self.tag_id]
        if not found or not self.poses or not self.decks:
            return
        pose = min(self.poses, key=lambda item: abs(item[0] - t))
        if abs(pose[0] - t) > MATCH_S:
            raise MessageError(f"TagDetectionArray: no camera pose within {MATCH_S} s of "
                               f"the image stamp {t:.3f}")
        deck = min(self.decks, key=lambda d: abs(d["t"] - t))
        _, p_cam, R_cam = pose
        centre = deck["p"] + deck["v"] * (t - deck["t"])
        p_rel, R = relative_observation(self.cfg.estimator, centre, p_cam, R_cam, found[0][1],
                                        self.fx, deck["accel_norm"])
        out = RelativeObservation(header=Header(stamp=msg.header.stamp, frame_id="world"),
                                  source=RelativeObservation.SOURCE_PLATFORM_CAMERA)
        out.p_rel.x, out.p_rel.y, out.p_rel.z = (float(c) for c in p_rel)
        out.covariance = [float(c) for c in np.ravel(R)]
        self.pub.publish(out)


def main() -> None:
    PlatformObserverNode()
    rospy.spin()
