"""The platform's active tilt control: Eq. 17-24's visual servo, then phi_opt tracking.

Visual servo. The image measurement z is the four corners of the deck tag in the drone
camera (8 values). With X_c a corner in the camera frame, X_p the same corner in the deck
frame, R_c = R_world_cam, R_p = R_world_deck and the projection pi (Eq. 17-18):

    X_c   = R_c^T (R_p X_p + p_p - p_b)                                          (Eq. 19)
    dz/dt = d pi/d X_c [ R_c^T (dp_p - dp_b) + [X_c]x omega_c - R_c^T R_p [X_p]x omega_p ]
          = J_trans (dp_p - dp_b) + J_omega omega_c + J_p omega_p                (Eq. 20-23)

with omega_c the camera's angular velocity in its own frame and omega_p the deck's in its
own frame. (The paper writes the camera term with the opposite sign; that is a matter of
how omega_b is defined, the law cancels it either way.) The law of Eq. 24,

    omega_p = J_p^+ ( -K_p e - J_trans (dp_p - dp_b) - J_omega omega_c ),   e = z - z_d,

is solved for the deck's two joints (roll about its x, pitch about its y) with a damped
pseudo-inverse and saturated at the deck's rate limit. z_d is the tag as it would appear
facing the camera (its normal along the line of sight) with the same centre and in-plane
orientation: driving e to zero turns the tag towards the drone's camera, which is what
keeps it detectable at the large viewing angles of an aggressive approach. It turns it only
as far as `deck_control/servo_view_max_rad` asks (the tag seen within that angle of its
normal; 0: facing): where the level tag is already seen within it the deck stays level (a
fully facing servo cost landings where detection did not need it, docs/RESULTS.md
session 21).

In a landing (platform/deck_side.py) the law runs on the platform with the image predicted
from the drone's shared camera pose (platform/servo_aid.py) for when its command takes
effect, and its rates are integrated into the joints' attitude commands.

Tracking. Before touchdown the deck must sit at phi_opt: given the actuation delay and the
rate limit, `time_to_reach` says how long that takes, and the controller switches from the
servo to tracking when the touchdown is that close (plus a margin).

Settling. From the planned touchdown on (plus `level_after_touchdown_s`; the command goes
the actuation delay earlier, so the motion starts then) the deck goes back to level at its
rate limit: a drone resting on a deck tilted beyond atan(mu) of its skids slides off it,
and one that touched with some speed along the deck stops sooner on a levelling one.
The contact comes 0-0.13 s before the planned touchdown (the plan aims into the deck,
supervisor/aim_below_m), so the motion starts under a drone that is already down.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import DeckControlConfig, PlatformConfig


class DeckMode(enum.IntEnum):
    """As in msg/DeckCommand.msg."""

    LEVEL = 0
    SERVO = 1
    TRACK = 2


def skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def projection_jacobian(X_c: np.ndarray, fx: float, fy: float) -> np.ndarray:
    """d pi / d X_c for one point in the camera frame (2 x 3)."""
    X, Y, Z = X_c
    return np.array([[fx / Z, 0.0, -fx * X / Z**2], [0.0, fy / Z, -fy * Y / Z**2]])


def camera_matrix(camera) -> np.ndarray:
    """K of a camera's intrinsics (config.CameraConfig)."""
    return np.array([[camera.fx_px, 0.0, camera.cx_px], [0.0, camera.fy_px, camera.cy_px],
                     [0.0, 0.0, 1.0]])


def project(K: np.ndarray, X_c: np.ndarray) -> np.ndarray:
    uv = K @ X_c
    return uv[:2] / uv[2]


@dataclass(frozen=True)
class ServoGeometry:
    """Everything Eq. 19-24 needs at one instant (world frame ENU unless said)."""

    K: np.ndarray                 # camera matrix
    R_world_cam: np.ndarray
    p_world_cam: np.ndarray       # [m]
    omega_cam: np.ndarray         # camera angular velocity, camera frame [rad/s]
    v_drone: np.ndarray           # dp_b [m/s]
    R_world_deck: np.ndarray
    p_world_deck: np.ndarray      # deck frame origin (the joint pivot) [m]
    v_deck: np.ndarray            # dp_p [m/s]
    corners_deck: np.ndarray      # (4, 3) tag corners X_p in the deck frame [m]


@dataclass(frozen=True)
class ServoOutput:
    rates: np.ndarray             # (roll rate, pitch rate) [rad/s], saturated
    error_px: np.ndarray          # e = z - z_d, (8,)
    saturated: bool


def desired_normal(sight: np.ndarray, view_max_rad: float) -> np.ndarray:
    """The tag normal z_d asks for: the level normal (world up) turned towards the line of
    sight `sight` (tag to camera) just enough that the camera sees the tag within
    view_max_rad of its normal (0: facing the camera; level when it already does)."""
    s = sight / np.linalg.norm(sight)
    up = np.array([0.0, 0.0, 1.0])
    view = math.acos(float(np.clip(s @ up, -1.0, 1.0)))
    if view <= view_max_rad:
        return up
    side = s - (s @ up) * up
    if float(np.linalg.norm(side)) < 1e-12:
        return s
    side /= np.linalg.norm(side)
    turn = view - view_max_rad
    return math.cos(turn) * up + math.sin(turn) * side


def desired_corners(g: ServoGeometry, view_max_rad: float = 0.0) -> np.ndarray:
    """z_d: the tag turned about its centre towards the camera (desired_normal), (4, 2)
    pixels."""
    corners_w = g.p_world_deck + g.corners_deck @ g.R_world_deck.T
    centre = corners_w.mean(axis=0)
    n_d = desired_normal(g.p_world_cam - centre, view_max_rad)
    x_tag = g.R_world_deck[:, 0]
    x_d = x_tag - (x_tag @ n_d) * n_d
    x_d /= np.linalg.norm(x_d)
    R_d = np.column_stack([x_d, np.cross(n_d, x_d), n_d])
    local = (corners_w - centre) @ g.R_world_deck      # corners in the deck axes
    faced = centre + local @ R_d.T
    cam = (faced - g.p_world_cam) @ g.R_world_cam
    return np.array([project(g.K, c) for c in cam])


class DeckTiltController:
    """The servo law and the switch to phi_opt tracking."""

    def __init__(self, cfg: DeckControlConfig, platform: PlatformConfig) -> None:
        self.cfg = cfg
        self.platform = platform

    def servo(self, g: ServoGeometry, corners_px: np.ndarray | None = None) -> ServoOutput:
        """Eq. 24. corners_px: the measured corners (4, 2) in the order of corners_deck;
        without a measurement they are predicted from the geometry."""
        fx, fy = g.K[0, 0], g.K[1, 1]
        corners_w = g.p_world_deck + g.corners_deck @ g.R_world_deck.T
        X_c = (corners_w - g.p_world_cam) @ g.R_world_cam       # rows: R_c^T (.)
        if np.any(X_c[:, 2] <= 1e-3):
            return ServoOutput(np.zeros(2), np.zeros(8), False)  # tag behind the camera
        z = (np.array([project(g.K, x) for x in X_c]) if corners_px is None
             else np.asarray(corners_px, float))
        e = (z - desired_corners(g, self.cfg.servo_view_max_rad)).ravel()
        J_trans, J_omega, J_p = [], [], []
        for x_c, x_p in zip(X_c, g.corners_deck, strict=True):
            d_pi = projection_jacobian(x_c, fx, fy)
            J_trans.append(d_pi @ g.R_world_cam.T)
            J_omega.append(d_pi @ skew(x_c))
            J_p.append(-d_pi @ g.R_world_cam.T @ g.R_world_deck @ skew(x_p))
        J_trans, J_omega, J_p = np.vstack(J_trans), np.vstack(J_omega), np.vstack(J_p)
        J = J_p[:, :2]                                          # roll (x), pitch (y)
        rhs = (-self.cfg.servo_gain_1_s * e - J_trans @ (g.v_deck - g.v_drone)
               - J_omega @ g.omega_cam)
        lam = self.cfg.servo_damping * float(np.linalg.norm(J)) / math.sqrt(J.shape[1])
        rates = np.linalg.solve(J.T @ J + lam**2 * np.eye(2), J.T @ rhs)
        limit = self.platform.tilt_rate_max_rad_s
        saturated = bool(np.max(np.abs(rates)) > limit)
        if saturated:
            rates = rates * (limit / np.max(np.abs(rates)))
        return ServoOutput(rates, e, saturated)

    def time_to_reach(self, pitch_now: float, pitch_target: float,
                      roll_now: float = 0.0) -> float:
        """[s] delay plus the rate-limited travel (Eq. 2i's bound for this deck) to the
        target pitch with the roll back at level: the joints move together, each at the
        rate limit."""
        travel = max(abs(pitch_target - pitch_now), abs(roll_now))
        return self.platform.actuation_delay_s + travel / self.platform.tilt_rate_max_rad_s

    def mode_for(self, t: float, touchdown_time: float | None, pitch_now: float,
                 phi_opt: float | None, landing: bool = True,
                 roll_now: float = 0.0) -> DeckMode:
        """SERVO while there is time, TRACK once the deck must start moving to phi_opt
        (with its roll back to level: the servo's excursion counts), LEVEL without a plan
        and, for a landing plan with level_after_touchdown, from the actuation delay before
        touchdown_time + level_after_touchdown_s on (so that the deck starts to move then).
        A hold's touchdown_time (landing False) is only the end of the hold: the deck keeps
        tracking its target after it."""
        if touchdown_time is None or phi_opt is None:
            return DeckMode.LEVEL
        if landing and self.cfg.level_after_touchdown and t >= touchdown_time + \
                self.cfg.level_after_touchdown_s - self.platform.actuation_delay_s:
            return DeckMode.LEVEL
        needed = self.time_to_reach(pitch_now, phi_opt, roll_now) + self.cfg.track_margin_s
        return DeckMode.TRACK if touchdown_time - t <= needed else DeckMode.SERVO


def link_lost_before_touchdown(t: float, touchdown_time: float | None, plan_arrival_t: float,
                               config) -> bool:
    """The platform's rule for levelling on radio silence (deck_control/level_on_link_loss):
    no plan for radio/link_timeout_s, that timeout running out before the planned touchdown.
    A silence that only runs out after it (the drone stops replanning commit_s before the
    touchdown) is no sign of trouble: the drone may be sitting on the deck with its motors
    off; what the deck does then is the planned touchdown's rule (DeckTiltController.
    mode_for: level at the rate limit, or hold with level_after_touchdown off)."""
    if touchdown_time is None or not config.deck_control.level_on_link_loss:
        return False
    timeout = config.radio.link_timeout_s
    return t - plan_arrival_t > timeout and plan_arrival_t + timeout < touchdown_time
