"""What the drone knows of the platform, as plain values: the platform's last radio report
(`PlatformReport`: its state and its deck's, stamped by the platform's clock) and the
estimate built from it and the cameras (`Estimate`: the EKF's platform position and velocity
with their worst-axis standard deviations, and the latest deck report). One type each for the
in-process runner, the nodes and the tools; frames: world ENU, angles FLU [rad]."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from coop_landing.link.frames import rot_zyx
from coop_landing.link.radio import LANE_UNKNOWN_M, POSITION_UNKNOWN_SIGMA_M
from coop_landing.planning.plan import PlatformState


@dataclass(frozen=True)
class PlatformReport:
    """One PLATFORM_STATE frame of the radio: stamp t [s], deck centre p [m] and velocity v
    [m/s] (world), heading [rad], deck pitch [rad], its rate [rad/s] and the target it is
    driving to [rad], how much landing lane is left ahead [m] (None: not known), the
    standard deviations the AGV gives its position [m] (None: no absolute fix, p is in the
    AGV's own odometry frame and says nothing of where it is) and its velocity [m/s]."""

    t: float
    p: np.ndarray
    v: np.ndarray
    heading: float
    pitch: float
    pitch_rate: float
    pitch_target: float
    lane_remaining_m: float | None
    position_sigma_m: float | None
    velocity_sigma_m_s: float

    @classmethod
    def from_radio(cls, stamp_s: float, fields: dict) -> PlatformReport:
        """From the decoded fields of a radio PLATFORM_STATE frame (link/radio.py; a lane of
        LANE_UNKNOWN_M or more: not known; a position sigma of POSITION_UNKNOWN_SIGMA_M or
        more: no fix). Raises ValueError on a sigma that is not positive."""
        lane = float(fields["lane_remaining_m"])
        sigma_p, sigma_v = float(fields["position_sigma_m"]), float(fields["velocity_sigma_m_s"])
        if not (sigma_p > 0.0 and sigma_v > 0.0):
            raise ValueError(f"PLATFORM_STATE: position_sigma_m {sigma_p} and "
                             f"velocity_sigma_m_s {sigma_v} must be > 0")
        return cls(stamp_s, np.asarray(fields["p"], float), np.asarray(fields["v"], float),
                   float(fields["heading"]), float(fields["deck_pitch"]),
                   float(fields["deck_pitch_rate"]), float(fields["deck_pitch_target"]),
                   lane if lane < LANE_UNKNOWN_M else None,
                   sigma_p if sigma_p < POSITION_UNKNOWN_SIGMA_M else None, sigma_v)


@dataclass(frozen=True)
class Estimate:
    """The platform as the drone knows it, valid at t [s]: position p [m], velocity v
    [m/s] and acceleration a [m/s^2] (world). report_t: stamp of the radio report the deck
    figures come from (None: no radio, the unilateral baselines, whose deck is level)."""

    t: float
    p: np.ndarray
    v: np.ndarray
    heading: float
    sigma_relative: float
    sigma_velocity: float
    report_t: float | None
    deck_pitch: float = 0.0
    deck_pitch_rate: float = 0.0
    deck_pitch_target: float = 0.0
    lane_remaining_m: float | None = None
    # [m] how far the latest odometry is off the EKF's drone position, the part the
    # estimate does not carry (estimator.anchor_to_odometry off): what a consumer's
    # "estimate minus odometry" misses of the EKF's relative position
    odometry_offset_m: float = 0.0
    a: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def platform_at(self, t: float) -> PlatformState:
        """Carried to t at its acceleration (the estimate is valid at self.t)."""
        ahead = max(t - self.t, 0.0)
        return PlatformState(self.p + self.v * ahead + self.a * ahead**2 / 2,
                             self.v + self.a * ahead, self.a.copy(), heading_rad=self.heading,
                             deck_pitch_rad=self.deck_pitch)

    @property
    def deck_normal(self) -> np.ndarray:
        """The deck's unit normal (world) from the reported pitch and heading."""
        return deck_normal(self.deck_pitch, self.heading)


def deck_normal(pitch_rad: float, heading_rad: float) -> np.ndarray:
    return rot_zyx(0.0, pitch_rad, heading_rad)[:, 2]


def largest_sigma(P: np.ndarray) -> float:
    """Worst-axis standard deviation of a covariance block [its units]."""
    return math.sqrt(max(float(np.max(np.linalg.eigvalsh(0.5 * (P + P.T)))), 0.0))
