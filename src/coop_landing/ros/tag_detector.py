"""Node `tag_detector`: AprilTag detection (Debian's python3-apriltag) and pose from the
corners on one camera's images. The drone runs it for the deck tag (`~target: deck`), the
platform for the drone's tag (`~target: drone`).

in: `camera/image_raw` (mono8/16, rgb8, bgr8, rgba8, bgra8: convert/camera.py),
`camera/camera_info` (K and the plumb_bob or rational_polynomial distortion, used in the
pose); out: `tag_detections` (TagDetectionArray, header copied from the image: stamp =
capture time).
`~faults` (simulation): tag_flip and tag_jump act on the deck tag's detections here,
where a detector's pose ambiguity or a false corner would (faults/spec.py).
"""
from __future__ import annotations

import threading

import numpy as np
import rospy
from sensor_msgs.msg import CameraInfo, Image

from coop_landing.faults.detection import DetectionFaults
from coop_landing.faults.spec import FaultSet
from coop_landing.link.frames import rot_to_quat
from coop_landing.msg import TagDetection, TagDetectionArray
from coop_landing.perception.tags import TagDetector
from coop_landing.ros import node
from coop_landing.ros.convert import MessageError, camera_info_from_msg, image_from_msg


def detection_msg(obs) -> TagDetection:
    d = TagDetection(id=obs.tag_id, family="tag36h11", hamming=obs.hamming,
                     decision_margin=obs.decision_margin,
                     corners=[float(c) for c in obs.corners_px.ravel()])
    pose = d.pose.pose
    pose.position.x, pose.position.y, pose.position.z = (float(c) for c in obs.p_cam_tag)
    q = rot_to_quat(obs.R_cam_tag)
    pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = (
        float(c) for c in q)
    cov = np.zeros((6, 6))
    cov[:3, :3] = obs.covariance_cam
    cov[3:, 3:] = np.eye(3) * 0.01
    d.pose.covariance = [float(c) for c in cov.ravel()]
    return d


class TagDetectorNode:
    def __init__(self) -> None:
        cfg = node.start("tag_detector")
        target = node.param("target", "deck", str, lambda v: v in ("deck", "drone"),
                            "deck or drone")
        tags = ({cfg.platform.tag_id: cfg.platform.tag_size_m} if target == "deck" else
                {cfg.camera.drone_tag_id: cfg.camera.drone_tag_size_m})
        self.detector = TagDetector(cfg.perception, cfg.estimator, tags)
        self.faults = DetectionFaults(node.faults_param() if target == "deck" else FaultSet())
        self.K: np.ndarray | None = None
        self.dist: np.ndarray | None = None     # the lens distortion (CameraInfo.D)
        self.guard = node.InputGuard()
        self.images = 0
        self.pending = None
        self.wake = threading.Event()
        self.found = 0
        self.pub = rospy.Publisher("tag_detections", TagDetectionArray, queue_size=5,
                                   tcp_nodelay=True)
        rospy.Subscriber("camera/camera_info", CameraInfo,
                         self.guard.wrap("camera/camera_info", self.on_info), **node.FAST)
        rospy.Subscriber("camera/image_raw", Image, self.on_image, **node.IMAGE)

    def on_info(self, msg) -> None:
        self.K, self.dist = camera_info_from_msg(msg)

    def on_image(self, msg) -> None:
        """Subscriber thread: keep the newest image for the main thread (the apriltag
        library cannot start its workers from rospy's callback threads)."""
        self.pending = msg
        self.wake.set()

    def run(self) -> None:
        while not rospy.is_shutdown():
            if not self.wake.wait(timeout=0.1):
                continue
            self.wake.clear()
            msg, self.pending = self.pending, None
            if msg is not None:
                try:
                    self.process(msg)
                except MessageError as exc:
                    self.guard.reject("camera/image_raw", str(exc))

    def process(self, msg) -> None:
        if self.K is None:
            return
        image = image_from_msg(msg)
        found, rejected = self.detector.detect(image, self.K, self.dist)
        found = [self.faults.apply(msg.header.stamp.to_sec(), o) for o in found]
        out = TagDetectionArray(header=msg.header, detections=[detection_msg(o) for o in found],
                                rejected=len(rejected),
                                reject_reason=rejected[-1].reason if rejected else "")
        self.pub.publish(out)
        self.images += 1
        self.found += bool(found)
        if self.images % 30 == 0:
            self.guard.values.update(images=str(self.images), with_detection=str(self.found))


def main() -> None:
    node.quiet_at_shutdown(lambda: TagDetectorNode().run())()
