"""What the drone camera saw along an approach, scored against truth (the Eq. 24 ablation's
figures): per frame the viewing angle (deck tag normal to the line of sight to the camera),
the range, whether the tag's centre was inside the image, whether it was detected and, if
so, the detected pose's position error."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CameraSample:
    t: float                  # [s] after the landing command
    view_angle_deg: float     # tag normal to the line of sight to the camera
    range_m: float
    in_view: bool             # the tag's centre projects inside the image, in front
    detected: bool
    error_m: float | None     # |detected tag position - true| in the camera frame [m]


def camera_sample(t: float, frame, deck, p_cam_tag: np.ndarray | None) -> CameraSample:
    """One frame (sim/cameras.Frame: its true pose) with the deck's truth (world.DeckTruth)
    and the detection's tag position in the optical frame (None: not detected)."""
    sight = frame.p_world_cam - deck.centre
    rng = float(np.linalg.norm(sight))
    cos_view = float(np.clip(deck.normal @ sight / max(rng, 1e-9), -1.0, 1.0))
    true_cam = frame.R_world_cam.T @ (deck.centre - frame.p_world_cam)
    width, height = frame.camera.size
    in_view = bool(true_cam[2] > 0.0)
    if in_view:
        u, v, w = frame.camera.K @ true_cam
        in_view = 0.0 <= u / w < width and 0.0 <= v / w < height
    error = None if p_cam_tag is None else float(np.linalg.norm(np.asarray(p_cam_tag) - true_cam))
    return CameraSample(t, math.degrees(math.acos(cos_view)), rng, in_view,
                        p_cam_tag is not None, error)
