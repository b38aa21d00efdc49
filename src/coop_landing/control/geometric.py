"""Nonlinear tracking controller of Eq. 8-10 (after Lee et al. and Faessler et al.).

Frames: world ENU, body FLU; R_world_body maps body vectors into the world. Outputs are
the mass-normalised collective thrust c_cmd [m/s**2] and the desired body rates [rad/s]
(FLU), as PX4's SET_ATTITUDE_TARGET takes them after conversion in the MAVLink link.

    a_des = a_ref + K_p (p_ref - p) + K_v (v_ref - v) + g e_z + R D R^T v
                                  (the last term: linear rotor drag, after Faessler et al.)
    z_des = a_des / |a_des|; x_des = heading vector projected onto the plane normal to z_des
    e_R = 1/2 (R_des^T R - R^T R_des)^vee                                             (Eq. 8)
    c_cmd = a_des . e3 - k_h (v . (e1 + e2))^2     (e_i: the current body axes)       (Eq. 9)
    omega_des = omega_fb + omega_ref, omega_fb = -K_R e_R,
    omega_ref = R^T R_des omega_d, omega_d from the reference jerk (differential flatness)
                                                                                      (Eq. 10)

No small-angle step anywhere: e_R is the full SO(3) error, valid up to 180 deg.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import ControllerConfig

E_Z = np.array([0.0, 0.0, 1.0])


def vee(M: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix -> vector."""
    return np.array([M[2, 1], M[0, 2], M[1, 0]])


def attitude_error(R: np.ndarray, R_des: np.ndarray) -> np.ndarray:
    """e_R = 1/2 (R_des^T R - R^T R_des)^vee (Eq. 8), body frame [-]; |e_R| = sin(angle)."""
    return 0.5 * vee(R_des.T @ R - R.T @ R_des)


def desired_attitude(a_des: np.ndarray, yaw_ref: float, R: np.ndarray) -> np.ndarray:
    """R_des with z along a_des and x the heading (cos yaw, sin yaw, 0) projected onto the
    plane normal to z; near the singular case (heading along z) the current body x is
    projected instead."""
    z = a_des / np.linalg.norm(a_des)
    heading = np.array([math.cos(yaw_ref), math.sin(yaw_ref), 0.0])
    x = heading - (heading @ z) * z
    if np.linalg.norm(x) < 1e-3:
        x = R[:, 0] - (R[:, 0] @ z) * z
        if np.linalg.norm(x) < 1e-6:   # body x along z too: any perpendicular will do
            x = np.cross(z, [0.0, 1.0, 0.0]) if abs(z[1]) < 0.9 else np.cross(z, E_Z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


@dataclass(frozen=True)
class ControlOutput:
    """One controller step: c_cmd [m/s**2], body rates FLU [rad/s], and diagnostics."""

    thrust_m_s2: float
    body_rates: np.ndarray
    R_des: np.ndarray
    attitude_error: np.ndarray
    a_des: np.ndarray
    a_feedback: np.ndarray        # the K_p, K_v part of a_des (after its cap) [m/s**2]


class GeometricController:
    """Eq. 8-10; stateless, gains from ControllerConfig."""

    def __init__(self, config: ControllerConfig, gravity_m_s2: float = 9.81) -> None:
        self.cfg = config
        self.g = gravity_m_s2
        self.kp = np.asarray(config.kp_pos_1_s2, dtype=float)
        self.kv = np.asarray(config.kv_vel_1_s, dtype=float)
        self.kr = np.asarray(config.k_att_1_s, dtype=float)
        self.drag = np.asarray(config.rotor_drag_1_s, dtype=float)

    def compute(self, p: np.ndarray, v: np.ndarray, R: np.ndarray,
                p_ref: np.ndarray, v_ref: np.ndarray, a_ref: np.ndarray,
                j_ref: np.ndarray, yaw_ref: float, yaw_rate_ref: float = 0.0,
                a_integral: np.ndarray | None = None) -> ControlOutput:
        """p, v: world [m], [m/s]; R: R_world_body; references in the world frame:
        position [m], velocity [m/s], acceleration [m/s**2], jerk [m/s**3], yaw [rad],
        yaw rate [rad/s]."""
        cfg = self.cfg
        a_fb = self.kp * (p_ref - p) + self.kv * (v_ref - v)
        a_fb = _clip_norm(a_fb, cfg.a_feedback_max_m_s2)
        drag = R @ (self.drag * (R.T @ v))
        a_des = a_ref + a_fb + self.g * E_Z + drag
        if a_integral is not None:     # the caller's integral of a_fb (unmodelled forces)
            a_des = a_des + a_integral
        # Never ask for thrust pointing down or for less than the configured minimum.
        if a_des[2] < cfg.thrust_min_m_s2:
            a_des[2] = cfg.thrust_min_m_s2
        R_des = desired_attitude(a_des, yaw_ref, R)
        e_R = attitude_error(R, R_des)
        e1, e2, e3 = R[:, 0], R[:, 1], R[:, 2]
        c_cmd = float(a_des @ e3 - cfg.k_h * float(v @ (e1 + e2)) ** 2)
        c_cmd = min(max(c_cmd, cfg.thrust_min_m_s2), cfg.thrust_max_m_s2)
        # Feed-forward rates from the reference jerk, in the desired body frame.
        c_des = float(np.linalg.norm(a_des))
        x_d, y_d, z_d = R_des[:, 0], R_des[:, 1], R_des[:, 2]
        h = (j_ref - (z_d @ j_ref) * z_d) / c_des
        omega_d = np.array([-h @ y_d, h @ x_d, yaw_rate_ref * z_d[2]])
        omega_ref = R.T @ R_des @ omega_d
        omega_fb = -self.kr * e_R
        # If the attitude is more than 90 deg off, e_R shrinks again (sin): keep turning
        # towards R_des at full gain along the shortest axis instead.
        if float(np.trace(R_des.T @ R)) < 1.0 - 1e-9:
            axis = vee(R.T @ R_des - R_des.T @ R)
            norm = np.linalg.norm(axis)
            if norm > 1e-9:
                omega_fb = self.kr * axis / norm
        omega = _clip_norm(omega_fb + omega_ref, cfg.body_rate_max_rad_s)
        return ControlOutput(c_cmd, omega, R_des, e_R, a_des, a_fb)


def touchdown_pitch(controller: GeometricController, v: np.ndarray, a: np.ndarray,
                    heading_rad: float) -> float:
    """[rad] FLU pitch the controller commands on the reference (v, a) with zero tracking
    error: the direction of a + g e_z + R D R^T v, so the rotor drag it compensates tilts
    the thrust (Eq. 2's phi_opt = atan2(a_x, a_z + g) leaves drag out). The drag term
    depends on R itself; three fixed-point steps settle it (the term is < 1 m/s**2)."""
    v, a = np.asarray(v, float), np.asarray(a, float)
    R = np.eye(3)
    for _ in range(3):
        a_des = a + controller.g * E_Z + R @ (controller.drag * (R.T @ v))
        R = desired_attitude(a_des, heading_rad, R)
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    z_plane = np.array([c, s, 0.0]) @ R[:, 2], R[2, 2]
    return math.atan2(z_plane[0], z_plane[1])


def _clip_norm(v: np.ndarray, limit: float) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v if n <= limit else v * (limit / n)
