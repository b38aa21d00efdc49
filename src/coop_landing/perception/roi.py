"""Where to look for a tag: the region of interest (ROI) and the decimation for one frame,
from a predicted tag position and its covariance in the camera's optical frame (z forward,
x right, y down) projected through the pinhole model (the centre through the lens
distortion too; the box's size is the pinhole one, which the margin covers for the barrel
lenses of these cameras; a strong pincushion lens needs a larger margin).

The box holds the circle around the tag with its white border, around the projected centre
(through the lens distortion when there is one), grown by `roi_sigma` standard deviations
of the projected position uncertainty and a fixed margin:

    sigma_px^2 = J Sigma_cam J^T,   J = [[fx/z, 0, -fx x/z^2], [0, fy/z, -fy y/z^2]]
    half_u     = fx r / z_near sqrt(1 + ((|x| + r + n sigma_x) / z_near)^2) + n sigma_u + margin
    z_near     = z - r - n sigma_z,   r = 1.25 size / sqrt(2)

The nearest point of the tag may be r closer than its centre and the depth n sigma_z
closer than predicted; off the axis a disc looks wider along that axis (the square root);
the box only grows with uncertainty.

The decimation is the largest integer (up to `roi_max_decimate`) that keeps, in the
decimated image, the tag's side at its farthest, s = f size / (z + r + n sigma_z), at least
`roi_min_tag_px` pixels and its foreshortened side, s cos(view), at least
`roi_min_short_side_px`: a near tag is found on a coarse image, a far or oblique one on a
finer one. The viewing angle comes from the tag's predicted normal when the prediction has
one (the deck's reported attitude), else the tag is taken to face the camera.
The box's corners lie on the grid of the detector's 4x4 threshold tiles of the decimated
image (4 d pixels), so a crop sees the same tiles around the tag as the full frame does.

No ROI (None, with the reason) when the prediction is not finite, behind or too near the
camera, too uncertain (position sigma above `roi_max_sigma_m`) or entirely outside the
image: then the full frame is searched at the configured decimation. A box that would cover
more than `roi_max_area_fraction` of the image becomes the whole image, still at the
decimation chosen for the tag's predicted size. A box searched no finer than the full frame
whose decimated pixels are as many as the full frame's is not worth searching first (None);
one that needs a finer decimation is searched, whatever it costs.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import cv2
import numpy as np

from coop_landing.config import PerceptionConfig

TILE_PX = 4           # the apriltag library's threshold tile, in decimated pixels
BORDER_FACTOR = 1.25  # the tag with its white border (10 cells) over the black square (8)
MAX_TAN = 10.0        # a prediction farther off the optical axis (84 deg) is not in view


@dataclass(frozen=True)
class TagPrediction:
    """Where a tag should be: its centre in the camera's optical frame [m] and that
    position's covariance [m^2] there."""

    tag_id: int
    p_cam: np.ndarray          # (3,)
    covariance_cam: np.ndarray  # (3, 3)
    normal_cam: np.ndarray | None = None   # (3,) the tag's normal, if known
    v_cam: np.ndarray | None = None        # (3,) [m/s] d p_cam / dt, if known

    def carried(self, dt_s: float) -> TagPrediction:
        """The prediction dt_s [s] later, at v_cam (the same without it)."""
        if self.v_cam is None:
            return self
        return dataclasses.replace(self, p_cam=self.p_cam + self.v_cam * dt_s)


@dataclass(frozen=True)
class Roi:
    """A crop [x0, x1) x [y0, y1) of the image [px] and the decimation to search it with."""

    x0: int
    y0: int
    x1: int
    y1: int
    decimate: float

    @property
    def area_px(self) -> int:
        return (self.x1 - self.x0) * (self.y1 - self.y0)


def plan_roi(prediction: TagPrediction, size_m: float, K: np.ndarray,
             image_shape: tuple[int, int], cfg: PerceptionConfig,
             dist: np.ndarray | None = None, full_decimate: float = 1.0
             ) -> tuple[Roi | None, str]:
    """The ROI for a tag of black-square size size_m [m] predicted at `prediction`, in an
    image of image_shape (rows, columns) seen through the camera matrix K and the lens
    distortion `dist` (OpenCV's order; None: none); (None, why) when the full frame, searched
    at full_decimate, must be searched or is the cheaper search."""
    try:
        p = np.asarray(prediction.p_cam, float).reshape(-1)
        S = np.asarray(prediction.covariance_cam, float)
        K = np.asarray(K, float)
    except (TypeError, ValueError):
        return None, "prediction malformed"
    if p.shape != (3,) or S.shape != (3, 3) or K.shape != (3, 3) or not full_decimate >= 1.0:
        return None, "prediction malformed"
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(S)) and np.all(np.isfinite(K))):
        return None, "prediction not finite"
    if not (K[0, 0] > 0.0 and K[1, 1] > 0.0):
        return None, "camera matrix without positive focal lengths"
    variances = np.diag(S)
    if np.any(variances < 0.0):
        return None, "prediction covariance not positive"
    sigma_m = math.sqrt(float(np.max(variances)))
    if sigma_m > cfg.roi_max_sigma_m:
        return None, f"prediction too uncertain (sigma {sigma_m:.2f} m)"
    n = cfg.roi_sigma
    x, y, z = (float(c) for c in p)
    r = BORDER_FACTOR * size_m / math.sqrt(2.0)
    sigma = np.sqrt(variances)
    z_near = z - r - n * sigma[2]
    if z <= 0.0:
        return None, "prediction behind the camera"
    if z > cfg.max_range_m:
        return None, "prediction beyond the detector's range"
    if z_near < cfg.min_range_m:
        return None, "prediction too near the camera"
    if max(abs(x), abs(y)) > MAX_TAN * z:
        return None, "prediction outside the image"
    fx, fy, cx, cy = float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])
    u, v = cx + fx * x / z, cy + fy * y / z
    if dist is not None:
        try:
            uv, _ = cv2.projectPoints(p.reshape(1, 3), np.zeros(3), np.zeros(3), K,
                                      np.asarray(dist, float))
        except (cv2.error, TypeError, ValueError):
            return None, "lens distortion malformed"
        u, v = (float(c) for c in uv.reshape(2))
    J = np.array([[fx / z, 0.0, -fx * x / (z * z)], [0.0, fy / z, -fy * y / (z * z)]])
    sigma_uv = np.sqrt(np.maximum(np.diag(J @ S @ J.T), 0.0))
    # Perspective: off the axis a disc looks wider along that axis, by up to this factor.
    stretch_u = math.sqrt(1.0 + ((abs(x) + r + n * sigma[0]) / z_near) ** 2)
    stretch_v = math.sqrt(1.0 + ((abs(y) + r + n * sigma[1]) / z_near) ** 2)
    half_u = fx * r / z_near * stretch_u + n * sigma_uv[0] + cfg.roi_margin_px
    half_v = fy * r / z_near * stretch_v + n * sigma_uv[1] + cfg.roi_margin_px
    if not all(math.isfinite(c) for c in (u, v, half_u, half_v)):
        return None, "prediction outside the image"
    rows, cols = int(image_shape[0]), int(image_shape[1])
    side_far = min(fx, fy) * size_m / (z + r + n * sigma[2])
    side_short = side_far * _cos_view(prediction.normal_cam, p)
    d = int(max(1, min(cfg.roi_max_decimate, math.floor(side_far / cfg.roi_min_tag_px),
                       math.floor(side_short / cfg.roi_min_short_side_px))))
    grid = TILE_PX * d
    x0 = max(0, int(math.floor(max(u - half_u, -grid) / grid)) * grid)
    y0 = max(0, int(math.floor(max(v - half_v, -grid) / grid)) * grid)
    x1 = min(cols, int(math.ceil(min(u + half_u, cols + grid) / grid)) * grid)
    y1 = min(rows, int(math.ceil(min(v + half_v, rows + grid) / grid)) * grid)
    if x1 - x0 < 2 * grid or y1 - y0 < 2 * grid:
        return None, "prediction outside the image"
    roi = Roi(x0, y0, x1, y1, d)
    if roi.area_px > cfg.roi_max_area_fraction * rows * cols:
        roi = Roi(0, 0, cols, rows, d)
    if d >= full_decimate and roi.area_px / d**2 >= rows * cols / full_decimate**2:
        return None, "the ROI would cost as much as the full frame"
    return roi, ""


def newest_before(predictions, t: float, max_age_s: float, margin_s: float
                  ) -> TagPrediction | None:
    """Of (stamp [s], prediction) pairs, the newest stamped at least margin_s before t [s]
    (one of the same simulation step as the image would depend on which message came
    first), carried to t, if it is at most max_age_s older than t."""
    older = [(stamp, prediction) for stamp, prediction in predictions if stamp <= t - margin_s]
    if not older:
        return None
    stamp, prediction = max(older, key=lambda sp: sp[0])
    return prediction.carried(t - stamp) if t - stamp <= max_age_s else None


def _cos_view(normal, p: np.ndarray) -> float:
    """|cos| of the angle between the tag normal and the line of sight (1: unknown)."""
    if normal is None:
        return 1.0
    n = np.asarray(normal, float).reshape(-1)
    norm = float(np.linalg.norm(n)) if n.shape == (3,) else math.nan
    if not math.isfinite(norm) or norm < 1e-6:
        return 1.0
    return abs(float(n @ p)) / (norm * float(np.linalg.norm(p)))
