"""AprilTag detection (Debian's python3-apriltag, tag36h11) and the tag pose from its four
corners with the camera intrinsics (OpenCV's IPPE for squares).

Poses are in the camera's optical frame (z forward, x right, y down). The tag frame is
AprilTag's: origin at the tag centre, x to the right and y up as the tag is printed, z out
of the tag towards the viewer. Each observation carries the position covariance of
Sigma_cam(Z) (see estimation.ekf.camera_covariance) in the camera frame.

Detections are rejected with a reason: an id that is not expected, too many corrected
bits, a weak decoding margin, or an implausible pose (range, viewing angle, corner
reprojection error).

Given a prediction of where the tag is (perception/roi.py), the detector first searches a
crop around it at a decimation suited to the tag's predicted size, corners mapped back to
the full image; when the crop yields no accepted detection of the predicted tag, or there
is no usable prediction, it searches the full frame at the configured decimation.
"""
from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass

import cv2
import numpy as np

from coop_landing.config import EstimatorConfig, PerceptionConfig
from coop_landing.perception.detector_options import set_min_white_black_diff
from coop_landing.perception.roi import Roi, TagPrediction, plan_roi


@dataclass(frozen=True)
class TagObservation:
    """One accepted detection."""

    tag_id: int
    hamming: int
    decision_margin: float
    corners_px: np.ndarray        # (4, 2): lb, rb, rt, lt as the detector orders them
    center_px: np.ndarray         # (2,)
    R_cam_tag: np.ndarray         # (3, 3)
    p_cam_tag: np.ndarray         # (3,) [m]
    covariance_cam: np.ndarray    # (3, 3) [m^2] position covariance, camera frame
    reprojection_px: float
    view_angle_rad: float         # between the tag normal and the line of sight

    @property
    def range_m(self) -> float:
        return float(np.linalg.norm(self.p_cam_tag))


@dataclass(frozen=True)
class Rejection:
    tag_id: int
    reason: str


@dataclass
class SearchCounts:
    """How the frames were searched: `roi` found the tag in its crop, `fallback` searched
    the full frame after a crop found nothing, `full` had no usable prediction."""

    roi: int = 0
    fallback: int = 0
    full: int = 0
    last_reason: str = ""

    def as_dict(self) -> dict:
        return {"roi": self.roi, "fallback": self.fallback, "full": self.full}


_errno_location = ctypes.CDLL(None).__errno_location
_errno_location.restype = ctypes.POINTER(ctypes.c_int)


def _clear_errno() -> None:
    _errno_location().contents.value = 0


def square_object_points(size_m: float) -> np.ndarray:
    """The black square's corners in the tag frame, in the order IPPE_SQUARE wants:
    top-left, top-right, bottom-right, bottom-left (x right, y up)."""
    h = size_m / 2.0
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


class TagDetector:
    """Detector + pose for a set of expected tags {id: black-square size [m]}."""

    def __init__(self, cfg: PerceptionConfig, noise: EstimatorConfig,
                 expected_tags: dict[int, float]) -> None:
        self.cfg = cfg
        self.noise = noise
        self.expected = dict(expected_tags)
        self._detectors: dict[float, object] = {}
        self.counts = SearchCounts()
        # The full frame's detector now: a missing library shows at start-up.
        self._detector(cfg.decimate)

    def _detector(self, decimate: float):
        """The library's detector at one decimation (built once, kept)."""
        if decimate not in self._detectors:
            import apriltag  # Debian's python3-apriltag

            cfg = self.cfg
            detector = apriltag.apriltag(
                "tag36h11", threads=cfg.threads, maxhamming=cfg.max_hamming,
                decimate=decimate, blur=cfg.blur_px, refine_edges=cfg.refine_edges)
            set_min_white_black_diff(detector, cfg.min_white_black_diff, threads=cfg.threads,
                                     decimate=decimate, blur=cfg.blur_px,
                                     refine_edges=cfg.refine_edges)
            self._detectors[decimate] = detector
        return self._detectors[decimate]

    def detect(self, image: np.ndarray, K: np.ndarray, dist: np.ndarray | None = None,
               prediction: TagPrediction | None = None
               ) -> tuple[list[TagObservation], list[Rejection]]:
        """All expected tags in a mono8 image, with the camera matrix K and the distortion
        coefficients `dist` (OpenCV's order, CameraInfo.D of plumb_bob or
        rational_polynomial; None: none) of the image's lens; `prediction`: where one of
        them should be (then its crop is searched first)."""
        if image is None or image.ndim != 2 or image.dtype != np.uint8 or min(image.shape) < 8:
            shape = None if image is None else (image.shape, image.dtype)
            return [], [Rejection(-1, f"not a mono8 image: {shape}")]
        roi, why = self._plan(prediction, K, dist, image.shape)
        if roi is not None:
            accepted, rejected = self._search(image, K, dist, roi)
            if any(o.tag_id == prediction.tag_id for o in accepted):
                self.counts.roi += 1
                self.counts.last_reason = ""
                return accepted, rejected
            self.counts.fallback += 1
            why = "nothing accepted in the ROI"
        else:
            self.counts.full += 1
        self.counts.last_reason = why
        full = Roi(0, 0, image.shape[1], image.shape[0], self.cfg.decimate)
        return self._search(image, K, dist, full)

    def _plan(self, prediction, K, dist, shape) -> tuple[Roi | None, str]:
        if prediction is None or not self.cfg.roi:
            return None, "no prediction"
        if prediction.tag_id not in self.expected:
            return None, f"prediction for tag {prediction.tag_id}, not an expected tag"
        return plan_roi(prediction, self.expected[prediction.tag_id], K, shape, self.cfg,
                        dist, self.cfg.decimate)

    def _search(self, image, K, dist, roi: Roi) -> tuple[list[TagObservation], list[Rejection]]:
        """Detect in the crop `roi`, corners in the full image's pixels."""
        crop = np.ascontiguousarray(image[roi.y0:roi.y1, roi.x0:roi.x1])
        offset = np.array([roi.x0, roi.y0], float)
        accepted, rejected = [], []
        # python3-apriltag reports "Unable to create threads" whenever an image has no
        # detection and errno happens to hold EAGAIN from an earlier call in this thread
        # (a non-blocking socket read, say): clear errno first.
        _clear_errno()
        for d in self._detector(float(roi.decimate)).detect(crop):
            tag_id = int(d["id"])
            reason = self._screen(d)
            if reason is None:
                obs, reason = self._pose(d, K, dist, offset)
                if obs is not None:
                    accepted.append(obs)
                    continue
            rejected.append(Rejection(tag_id, reason))
        return accepted, rejected

    def _screen(self, d) -> str | None:
        tag_id = int(d["id"])
        if tag_id not in self.expected:
            return f"id {tag_id} is not an expected tag ({sorted(self.expected)})"
        if d["hamming"] > self.cfg.accept_hamming:
            return f"{d['hamming']} corrected bits > {self.cfg.accept_hamming}"
        if d["margin"] < self.cfg.min_decision_margin:
            return f"decision margin {d['margin']:.1f} < {self.cfg.min_decision_margin}"
        return None

    def _pose(self, d, K, dist, offset=(0.0, 0.0)) -> tuple[TagObservation | None, str]:
        cfg = self.cfg
        size = self.expected[int(d["id"])]
        lb, rb, rt, lt = np.asarray(d["lb-rb-rt-lt"], dtype=float) + offset
        image_pts = np.array([lt, rt, rb, lb])
        object_pts = square_object_points(size)
        ok, rvec, tvec = cv2.solvePnP(object_pts, image_pts, K, dist,
                                      flags=cv2.SOLVEPNP_IPPE_SQUARE)
        if not ok or not np.all(np.isfinite(tvec)):
            return None, "no pose solution"
        R, _ = cv2.Rodrigues(rvec)
        p = tvec.ravel()
        projected, _ = cv2.projectPoints(object_pts, rvec, tvec, K, dist)
        reprojection = float(np.max(np.linalg.norm(projected.reshape(-1, 2) - image_pts,
                                                   axis=1)))
        rng = float(np.linalg.norm(p))
        view = math.acos(max(-1.0, min(1.0, float(-R[:, 2] @ p) / rng)))
        if not cfg.min_range_m <= rng <= cfg.max_range_m:
            return None, f"implausible range {rng:.2f} m"
        if view > cfg.max_view_angle_rad or p[2] <= 0:
            return None, f"implausible viewing angle {math.degrees(view):.0f} deg"
        if reprojection > cfg.max_reprojection_px:
            return None, f"corner reprojection error {reprojection:.1f} px"
        f = float(K[0, 0])
        lateral = (self.noise.sigma_px * p[2] / f) ** 2
        cov = np.diag([lateral, lateral, self.noise.k_z * p[2] ** 2])
        centre = np.asarray(d["center"], float) + offset
        if dist is not None:     # the pinhole pixel the estimator's projection model expects
            centre = cv2.undistortPoints(centre.reshape(1, 1, 2), K, dist, P=K).reshape(2)
        return TagObservation(int(d["id"]), int(d["hamming"]), float(d["margin"]),
                              np.array([lb, rb, rt, lt]), centre, R,
                              p, cov, reprojection, view), ""
