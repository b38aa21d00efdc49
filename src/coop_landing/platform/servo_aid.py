"""What the deck's visual servo (Eq. 24) needs of the drone, carried over the radio
(SERVO_AID) and carried forward on the platform to when its command takes effect.

Eq. 24 needs the drone camera's pose relative to the deck (X_c of Eq. 19), the relative
velocity dp_p - dp_b and the camera's angular velocity. The platform's upward camera sees
the drone's tag only near the end (the 0.16 m tag is 13 px at 7 m), so the drone shares
them, as the paper's "two-way state sharing" does: its camera's position from the deck
centre and its velocity relative to the deck, both from the EKF (the relative estimate the
landing flies on), and its camera attitude from odometry and the mount. All three are in
the AGV's yaw frame (x along the heading the AGV reports, z up), in which the platform knows
its deck's attitude from its joint encoders and IMU: no world frame is shared.

The platform predicts the image the drone will see when a command given now takes effect
(its actuation delay later): the camera carried at the relative velocity over the aid's age
plus the delay, the camera's attitude held, the deck at the attitude last commanded (where
it will be by then: the loop closes around the command, not around the delayed joints).
The tag's corners are those of `platform/tag_size_m` about the deck's surface centre
(the pivot sits a few cm below it; the servo's facing is insensitive to that).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.control.deck import ServoGeometry
from coop_landing.link.frames import quat_to_rot, rot_to_quat, rot_zyx


@dataclass(frozen=True)
class ServoAid:
    """One SERVO_AID: stamp t [s, drone clock]; in the AGV's yaw frame the camera's position
    from the deck centre p_cam [m], its velocity relative to the deck v_rel [m/s] and its
    attitude R_cam (optical axes); omega_cam [rad/s] in the camera's own frame."""

    t: float
    p_cam: np.ndarray
    v_rel: np.ndarray
    R_cam: np.ndarray
    omega_cam: np.ndarray

    def fields(self) -> dict:
        """The frame's payload (link/radio.py LAYOUTS[SERVO_AID])."""
        return {"p_cam": self.p_cam, "v_rel": self.v_rel, "q_cam": rot_to_quat(self.R_cam),
                "omega_cam": self.omega_cam}

    @classmethod
    def from_fields(cls, stamp_s: float, fields: dict) -> ServoAid:
        """From a received frame. Raises ValueError on a quaternion far from unit length
        (the packing keeps it within 1e-4)."""
        q = np.asarray(fields["q_cam"], float)
        norm = float(np.linalg.norm(q))
        if not 0.99 <= norm <= 1.01:
            raise ValueError(f"SERVO_AID: q_cam has norm {norm:.3f}, not a rotation")
        return cls(stamp_s, np.asarray(fields["p_cam"], float),
                   np.asarray(fields["v_rel"], float), quat_to_rot(q / norm),
                   np.asarray(fields["omega_cam"], float))

    def geometry(self, t: float, pitch: float, roll: float, K: np.ndarray,
                 tag_size_m: float) -> ServoGeometry:
        """Eq. 19-24's inputs at t [s] (platform clock, taken as the drone's) with the deck
        at (pitch, roll) [rad] in the yaw frame: the camera carried to t at v_rel."""
        ahead = t - self.t
        h = 0.5 * tag_size_m
        corners = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])
        return ServoGeometry(K, self.R_cam, self.p_cam + self.v_rel * ahead, self.omega_cam,
                             self.v_rel, rot_zyx(roll, pitch, 0.0), np.zeros(3),
                             np.zeros(3), corners)


class AidSchedule:
    """SERVO_AID at rate_hz: the first moment at or after each of the clock's multiples of
    the period (both hosts then send the same aids whenever they start)."""

    def __init__(self, rate_hz: float) -> None:
        self.period_s = 1.0 / rate_hz
        self.next_t = -math.inf

    def due(self, t: float) -> bool:
        if t + 1e-9 < self.next_t:
            return False
        self.next_t = (math.floor(t / self.period_s + 1e-6) + 1) * self.period_s
        return True


def servo_aid(t: float, deck_minus_drone: np.ndarray, v_deck_minus_drone: np.ndarray,
              R_world_body: np.ndarray, omega_body: np.ndarray, heading_rad: float,
              R_body_optical: np.ndarray, t_body_camera: np.ndarray) -> ServoAid:
    """The drone's aid at t [s] from its relative estimate (deck centre minus drone [m],
    and its rate [m/s], world), its attitude and body rates (odometry), the AGV's heading as
    reported [rad] and the camera mount (optical axes in the body, camera position in the
    body [m])."""
    R_yaw = rot_zyx(0.0, 0.0, heading_rad)
    p_cam_world = -np.asarray(deck_minus_drone, float) + R_world_body @ t_body_camera
    return ServoAid(t, R_yaw.T @ p_cam_world, R_yaw.T @ -np.asarray(v_deck_minus_drone, float),
                    R_yaw.T @ R_world_body @ R_body_optical,
                    R_body_optical.T @ np.asarray(omega_body, float))
