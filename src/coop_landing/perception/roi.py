"""Where to look for a tag: the region of interest (ROI) and the decimation for one frame,
from a predicted tag position and its covariance in the camera's optical frame (z forward,
x right, y down) projected through the pinhole model.

The box holds the tag's circumscribed circle around the projected centre, grown by
`roi_sigma` standard deviations of the projected position uncertainty and a fixed margin:

    sigma_px^2 = J Sigma_cam J^T,   J = [[fx/z, 0, -fx x/z^2], [0, fy/z, -fy y/z^2]]
    radius_px  = fx r / (z - r - n sigma_z),   r = size / sqrt(2)

The nearest point of the tag may be r closer than its centre and the depth n sigma_z
closer than predicted; the radius uses both, so the box only grows with uncertainty.

The decimation is the largest integer (up to `roi_max_decimate`) that keeps, in the
decimated image, the tag's side at its farthest, s = f size / (z + n sigma_z), at least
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
decimation chosen for the tag's predicted size.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import PerceptionConfig

TILE_PX = 4           # the apriltag library's threshold tile, in decimated pixels


@dataclass(frozen=True)
class TagPrediction:
    """Where a tag should be: its centre in the camera's optical frame [m] and that
    position's covariance [m^2] there."""

    tag_id: int
    p_cam: np.ndarray          # (3,)
    covariance_cam: np.ndarray  # (3, 3)
    normal_cam: np.ndarray | None = None   # (3,) the tag's normal, if known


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
             image_shape: tuple[int, int], cfg: PerceptionConfig) -> tuple[Roi | None, str]:
    """The ROI for a tag of black-square size size_m [m] predicted at `prediction`, in an
    image of image_shape (rows, columns) seen through the camera matrix K; (None, why) when
    the full frame must be searched."""
    p = np.asarray(prediction.p_cam, float).reshape(-1)
    S = np.asarray(prediction.covariance_cam, float)
    if p.shape != (3,) or S.shape != (3, 3) or not (np.all(np.isfinite(p)) and
                                                    np.all(np.isfinite(S))):
        return None, "prediction not finite"
    variances = np.diag(S)
    if np.any(variances < 0.0):
        return None, "prediction covariance not positive"
    sigma_m = math.sqrt(float(np.max(variances)))
    if sigma_m > cfg.roi_max_sigma_m:
        return None, f"prediction too uncertain (sigma {sigma_m:.2f} m)"
    n = cfg.roi_sigma
    x, y, z = (float(c) for c in p)
    r = size_m / math.sqrt(2.0)
    sigma_z = math.sqrt(float(variances[2]))
    z_near = z - r - n * sigma_z
    if z_near < cfg.min_range_m:
        return None, "prediction behind or too near the camera"
    fx, fy, cx, cy = float(K[0, 0]), float(K[1, 1]), float(K[0, 2]), float(K[1, 2])
    u, v = cx + fx * x / z, cy + fy * y / z
    J = np.array([[fx / z, 0.0, -fx * x / z**2], [0.0, fy / z, -fy * y / z**2]])
    sigma_uv = np.sqrt(np.maximum(np.diag(J @ S @ J.T), 0.0))
    radius = max(fx, fy) * r / z_near
    half_u = radius + n * sigma_uv[0] + cfg.roi_margin_px
    half_v = radius + n * sigma_uv[1] + cfg.roi_margin_px
    rows, cols = int(image_shape[0]), int(image_shape[1])
    side_far = min(fx, fy) * size_m / (z + n * sigma_z)
    side_short = side_far * _cos_view(prediction.normal_cam, p)
    d = int(max(1, min(cfg.roi_max_decimate, math.floor(side_far / cfg.roi_min_tag_px),
                       math.floor(side_short / cfg.roi_min_short_side_px))))
    grid = TILE_PX * d
    x0 = max(0, int(math.floor((u - half_u) / grid)) * grid)
    y0 = max(0, int(math.floor((v - half_v) / grid)) * grid)
    x1 = min(cols, int(math.ceil((u + half_u) / grid)) * grid)
    y1 = min(rows, int(math.ceil((v + half_v) / grid)) * grid)
    if x1 - x0 < 2 * grid or y1 - y0 < 2 * grid:
        return None, "prediction outside the image"
    roi = Roi(x0, y0, x1, y1, d)
    if roi.area_px > cfg.roi_max_area_fraction * rows * cols:
        return Roi(0, 0, cols, rows, d), ""
    return roi, ""


def _cos_view(normal, p: np.ndarray) -> float:
    """|cos| of the angle between the tag normal and the line of sight (1: unknown)."""
    if normal is None:
        return 1.0
    n = np.asarray(normal, float).reshape(-1)
    norm = float(np.linalg.norm(n)) if n.shape == (3,) else math.nan
    if not math.isfinite(norm) or norm < 1e-6:
        return 1.0
    return abs(float(n @ p)) / (norm * float(np.linalg.norm(p)))
