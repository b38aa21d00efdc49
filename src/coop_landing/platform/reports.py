"""What the platform tells the drone, in one place for the in-process runner and the
platform's nodes (radio_link, platform_observer): when a PLATFORM_STATE frame is due and
what it holds, and z^p of Eq. 12 from the upward camera.

z^p: the drone's tag seen by the upward camera (p_cam_tag, optical frame [m]) at the
camera's pose (world) and the deck centre carried to the image time give the deck centre
relative to the drone's tag, in the world frame, with its covariance R^p (range, focal
length, vibration term k_vib |a_p|: estimation/ekf.py).
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import EstimatorConfig
from coop_landing.control.deck import DeckMode
from coop_landing.estimation.ekf import observation_covariance
from coop_landing.link.radio import LANE_UNKNOWN_M, POSITION_UNKNOWN_SIGMA_M

VELOCITY_CHANGE_M_S = 0.2   # the platform's speed changed this much: send its state now


class StateSchedule:
    """PLATFORM_STATE frames at rate_hz, and one at once when the platform's velocity changed
    by more than VELOCITY_CHANGE_M_S since the last frame sent. The regular frames fall on
    the clock's multiples of the period (the first state at or after each), not on the
    first state heard: a node that starts later sends the same frames from then on."""

    def __init__(self, rate_hz: float) -> None:
        self.period_s = 1.0 / rate_hz
        self.next_t = -math.inf
        self.last_v: np.ndarray | None = None

    def due(self, t: float, v_platform: np.ndarray) -> bool:
        changed = self.last_v is not None and \
            float(np.linalg.norm(np.asarray(v_platform) - self.last_v)) > VELOCITY_CHANGE_M_S
        if t + 1e-9 < self.next_t and not changed:
            return False
        self.last_v = np.asarray(v_platform, float).copy()
        self.next_t = (math.floor(t / self.period_s + 1e-6) + 1) * self.period_s
        return True


def reported_target(mode, target: float | None) -> float:
    """The deck target PLATFORM_STATE carries [rad]: the last command's when it was TRACK,
    else 0 (level; the servo's attitude is no target: the drone's deck checks,
    guidance/supervisor.py DeckWatch, judge the tracking of phi_opt only)."""
    return float(target) if mode is DeckMode.TRACK and target is not None else 0.0


def platform_state_fields(p: np.ndarray, v: np.ndarray, heading: float, pitch: float,
                          roll: float, pitch_rate: float, roll_rate: float, accel_norm: float,
                          lane_remaining_m: float | None, pitch_target: float,
                          position_sigma_m: float | None, velocity_sigma_m_s: float) -> dict:
    """The fields of a PLATFORM_STATE frame (link/radio.py); no lane known: LANE_UNKNOWN_M;
    a position in the AGV's own odometry frame only (no absolute fix, position_sigma_m
    None): POSITION_UNKNOWN_SIGMA_M; the heading wrapped into [-pi, pi]."""
    return {"p": p, "v": v, "heading": math.remainder(heading, math.tau),
            "deck_pitch": pitch, "deck_roll": roll,
            "deck_pitch_rate": pitch_rate, "deck_roll_rate": roll_rate,
            "accel_norm": accel_norm,
            "lane_remaining_m": LANE_UNKNOWN_M if lane_remaining_m is None
            else lane_remaining_m, "deck_pitch_target": pitch_target,
            "position_sigma_m": POSITION_UNKNOWN_SIGMA_M if position_sigma_m is None
            else position_sigma_m, "velocity_sigma_m_s": velocity_sigma_m_s}


def relative_observation(config: EstimatorConfig, deck_centre: np.ndarray,
                         p_world_cam: np.ndarray, R_world_cam: np.ndarray,
                         p_cam_tag: np.ndarray, fx_px: float, accel_norm: float
                         ) -> tuple[np.ndarray, np.ndarray]:
    """(z^p [m, world], its covariance R^p [m**2]: the camera's and the vibration term). The
    AGV's heading error, which turns z^p about the vertical, is not in R^p: it is one error
    shared by every z^p, and the drone's EKF carries it as a state (psi_e, estimation/ekf.py)."""
    p_cam_tag = np.asarray(p_cam_tag, float)
    p_rel = (np.asarray(deck_centre) - p_world_cam) - R_world_cam @ p_cam_tag
    R = observation_covariance(config, "platform_camera", R_world_cam, float(p_cam_tag[2]),
                               fx_px, accel_platform_norm=accel_norm)
    return p_rel, R
