"""The image-based visual servoing baseline (after Wynn et al., IBVS with feed-forward):
the camera's translational velocity from the tag's image errors, plus the platform
velocity estimated by the drone itself as feed-forward.

Features (after de-rotating the image to a virtual camera with the drone's roll and pitch
removed, a common practice on multirotors since the attitude is what produces thrust):
the normalised tag centre (x, y) and its depth Z. Desired: the tag on the optical axis at
a depth Z* that shrinks at the descent speed down to the depth of the final height.
With L the interaction matrix of a point for translation only,

    L = [[-1/Z, 0, x/Z], [0, -1/Z, y/Z], [0, 0, -1]],   v_c = -lambda L^-1 (s - s*),

saturated at `ibvs_speed_max_m_s`. Below the final depth the last step onto the deck flies
on the estimate (as in hover_descend). No detection for `ibvs_lost_timeout_s`: target lost.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import BaselinesConfig
from coop_landing.control.offboard import Reference
from coop_landing.guidance.common import Command, GuidanceInput, RelativeMover
from coop_landing.guidance.hover_descend import INTO_DECK_M


def yaw_rotation(R: np.ndarray) -> np.ndarray:
    yaw = math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class Ibvs:
    def __init__(self, cfg: BaselinesConfig, camera_tilt_rad: float, gear_height_m: float,
                 R_body_cam: np.ndarray) -> None:
        self.cfg = cfg
        self.gear = gear_height_m
        self.R_body_cam = R_body_cam
        self.z_final = cfg.final_height_m / math.cos(camera_tilt_rad)
        self.z_star: float | None = None
        self.final = False
        self.mover = RelativeMover()
        self._t: float | None = None

    def step(self, g: GuidanceInput) -> Command:
        cfg = self.cfg
        dt = 0.0 if self._t is None else max(g.t - self._t, 0.0)
        self._t = g.t
        if self.final:
            final = np.array([0.0, 0.0, self.gear - INTO_DECK_M])
            return Command(self.mover.step(g, final, cfg.final_speed_m_s))
        tag = g.tag
        if tag is None or g.t - tag.stamp > cfg.ibvs_lost_timeout_s:
            return Command(None, abort=f"tag out of view for more than "
                           f"{cfg.ibvs_lost_timeout_s} s (IBVS has no image error)", lost=True)
        R_world_virtual = yaw_rotation(g.R) @ self.R_body_cam
        p = R_world_virtual.T @ tag.R_world_cam @ tag.p_cam_tag
        Z = float(p[2])
        if Z <= 0.05:
            return Command(None, abort="tag behind the virtual camera", lost=True)
        x, y = p[0] / Z, p[1] / Z
        if self.z_star is None:
            self.z_star = Z
        self.z_star = max(self.z_star - cfg.descent_speed_m_s * dt, self.z_final)
        e = np.array([x, y, Z - self.z_star])
        L = np.array([[-1.0 / Z, 0.0, x / Z], [0.0, -1.0 / Z, y / Z], [0.0, 0.0, -1.0]])
        v_c = -cfg.ibvs_gain_1_s * np.linalg.solve(L, e)
        n = float(np.linalg.norm(v_c))
        if n > cfg.ibvs_speed_max_m_s:
            v_c *= cfg.ibvs_speed_max_m_s / n
        v = R_world_virtual @ v_c + g.deck_v
        if self.z_star <= self.z_final and abs(Z - self.z_final) < 0.05 and \
                math.hypot(x, y) < 0.05:
            self.final = True
        return Command(Reference(g.p.copy(), v, np.zeros(3), np.zeros(3), yaw=g.heading))
