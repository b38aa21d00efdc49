"""Node `tag_detector`: AprilTag detection (Debian's python3-apriltag) and pose from the
corners on one camera's images. The drone runs it for the deck tag (`~target: deck`), the
platform for the drone's tag (`~target: drone`).

in: `camera/image_raw` (mono8/16, rgb8, bgr8, rgba8, bgra8: convert/camera.py),
`camera/camera_info` (K and the plumb_bob or rational_polynomial distortion, used in the
pose), for the deck tag `tag_prediction` (the ekf node's, nav_msgs/Odometry: where the tag
should be, for the region of interest; the newest one in the image's frame stamped at least
PREDICTION_MARGIN_S before the image and at most roi_max_prediction_age_s older, carried to
the image's stamp at its velocity); out: `tag_detections` (TagDetectionArray, header copied
from the image: stamp = capture time). In lockstep the margin keeps a prediction of the
image's own step out, so which of the two came first does not matter; which older
prediction has arrived still depends on the EKF's pace (it is not a lockstep participant),
and a prediction changes the crop and its decimation, so the corners may differ by a
fraction of a pixel from run to run.
`~faults` (simulation): tag_flip and tag_jump act on the deck tag's detections here,
where a detector's pose ambiguity or a false corner would (faults/spec.py).
"""
from __future__ import annotations

import collections
import threading

import numpy as np
import rospy
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image

from coop_landing.faults.detection import DetectionFaults
from coop_landing.faults.spec import FaultSet
from coop_landing.link.frames import rot_to_quat
from coop_landing.msg import TagDetection, TagDetectionArray
from coop_landing.perception.roi import newest_before
from coop_landing.perception.tags import TagDetector
from coop_landing.ros import node
from coop_landing.ros.convert import (
    MessageError,
    camera_info_from_msg,
    image_from_msg,
    tag_prediction_from_msg,
)

PREDICTION_MARGIN_S = 1e-3     # [s] a prediction must be this much older than the image
PREDICTIONS_KEPT = 32          # 0.27 s of them at 120 Hz odometry, above any max age used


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
        self.tag_id = next(iter(tags))
        self.max_age_s = cfg.perception.roi_max_prediction_age_s
        self.predictions: collections.deque = collections.deque(maxlen=PREDICTIONS_KEPT)
        self.predictions_lock = threading.Lock()
        self.frame_mismatch = 0
        self.faults = DetectionFaults(node.faults_param() if target == "deck" else FaultSet())
        self.lens: tuple | None = None          # (K, the distortion of CameraInfo.D)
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
        if target == "deck":
            rospy.Subscriber("tag_prediction", Odometry,
                             self.guard.wrap("tag_prediction", self.on_prediction),
                             queue_size=10, tcp_nodelay=True)

    def on_info(self, msg) -> None:
        self.lens = camera_info_from_msg(msg)         # (K, dist), replaced as one

    def on_prediction(self, msg) -> None:
        t, frame, prediction = tag_prediction_from_msg(msg, self.tag_id)
        with self.predictions_lock:
            self.predictions.append((t, frame, prediction))

    def prediction_for(self, t: float, frame: str):
        """The prediction for an image at t [s] in `frame` (perception/roi.newest_before)."""
        with self.predictions_lock:
            kept = list(self.predictions)
        frame = frame.lstrip("/")
        same = [(s, p) for s, f, p in kept if f.lstrip("/") == frame]
        if len(same) < len(kept):
            other = next(f for _, f, _ in kept if f.lstrip("/") != frame)
            self.frame_mismatch += 1       # images with some prediction in another frame
            rospy.logwarn_throttle(10.0, f"tag_prediction in frame {other!r}, the image "
                                         f"in {frame!r}: not used (ekf ~camera_frame)")
        return newest_before(same, t, self.max_age_s, PREDICTION_MARGIN_S)

    def on_image(self, msg) -> None:
        """Subscriber thread: keep the newest image for the main thread (the apriltag
        library cannot start its workers from rospy's callback threads)."""
        self.pending = msg
        self.wake.set()

    def run(self) -> None:
        rospy.on_shutdown(self.say_counts)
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
        if self.lens is None:
            return
        K, dist = self.lens
        image = image_from_msg(msg)
        t = msg.header.stamp.to_sec()
        found, rejected = self.detector.detect(image, K, dist,
                                               prediction=self.prediction_for(
                                                   t, msg.header.frame_id))
        found = [self.faults.apply(t, o) for o in found]
        out = TagDetectionArray(header=msg.header, detections=[detection_msg(o) for o in found],
                                rejected=len(rejected),
                                reject_reason=rejected[-1].reason if rejected else "")
        self.pub.publish(out)
        self.images += 1
        self.found += bool(found)
        if self.images % 30 == 0:
            c = self.detector.counts
            self.guard.values.update(images=str(self.images), with_detection=str(self.found),
                                     searched_roi=str(c.roi), roi_then_full=str(c.fallback),
                                     full_only=str(c.full),
                                     prediction_frame_mismatch=str(self.frame_mismatch))

    def say_counts(self) -> None:
        c = self.detector.counts
        rospy.loginfo(f"{self.images} images, {self.found} with a detection; searched in the "
                      f"ROI {c.roi}, ROI then full frame {c.fallback}, full frame only {c.full}")


def main() -> None:
    node.quiet_at_shutdown(lambda: TagDetectorNode().run())()
