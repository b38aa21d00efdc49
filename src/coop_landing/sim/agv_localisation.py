"""What the AGV knows of its own motion (config/agv.yaml): the platform's nodes and its
radio get this, never the simulator's truth.

Advanced on its own clock from the world's t = 0 in steps of STEP_S (whoever asks, when
first and however often, the draws are the same: the runner asks from the landing command
on, the graph's sim_world from t = 0), per step dt, at the speed and heading of the call
that brings the clock there:

    wheel speed  s_w = (1 + k) |v| + w_s        k ~ U(wheel_slip_min, wheel_slip_max) per run
                                                w_s ~ N(0, wheel_speed_noise_m_s^2)
    IMU heading  psi_m = psi + e_psi,  e_psi(0) ~ N(0, heading_error_rad^2),
                 e_psi(t + dt) = e_psi(t) + N(0, heading_drift_rad_sqrt_s^2 dt)
    velocity     v_m = s_w [cos psi_m, sin psi_m, 0]          (the AGV drives on the ground)
    own frame    q(t + dt) = q(t) + v_m dt, q(0) = 0: dead reckoning from where it started,
                 axes along the IMU's (north-referenced) heading; it drifts with slip,
                 noise and heading error
    GNSS (gps, rtk)  p_m = p + e, e per axis first-order Gauss-Markov (horizontal_error_m,
                 vertical_error_m, error_time_constant_s), exact discretisation

The fix: the deck centre p_m with the GNSS's reported sigma, or - platform_localisation
`none` - the dead-reckoned q with no absolute sigma (position_sigma_m None: the drone cannot
place it); the velocity v_m with sigma hypot(reported_velocity_sigma_m_s,
reported_speed_fraction s_w); the heading psi_m with sigma sqrt(heading_error_rad^2 +
heading_drift_rad_sqrt_s^2 t). `known_pose` maps any true pose on the AGV
(its upward camera) into the AGV's belief: the same position error at the deck centre and
the heading error as a yaw rotation, so z^p (platform/reports.py) carries the IMU's heading
error as the field's would. Pure numpy, from its own seeded generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import AgvConfig

STEP_S = 0.01            # [s] the model's own step


@dataclass(frozen=True)
class AgvFix:
    """What the AGV knows at t [s]: deck centre p [m] (world, or its own odometry frame when
    position_sigma_m is None), velocity v [m/s] (world), heading [rad] and the standard
    deviations it reports [m, m/s, rad]."""

    t: float
    p: np.ndarray
    v: np.ndarray
    heading: float
    position_sigma_m: float | None
    velocity_sigma_m_s: float
    heading_sigma_rad: float


def _rot_z(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


class AgvLocalisation:
    def __init__(self, cfg: AgvConfig, rng: np.random.Generator) -> None:
        self.cfg, self.rng = cfg, rng
        self.slip = float(rng.uniform(cfg.wheel_slip_min, cfg.wheel_slip_max))
        self.heading_error = float(rng.normal(0.0, cfg.heading_error_rad))
        g = cfg.gnss
        self._gnss_sigma = None if g is None else np.array(
            [g.horizontal_error_m, g.horizontal_error_m, g.vertical_error_m])
        self.gnss_error = np.zeros(3) if g is None else rng.normal(0.0, self._gnss_sigma)
        self.own_position = np.zeros(3)
        self.wheel_speed = 0.0
        self._t = 0.0            # the model's clock starts with the world's
        self._centre = np.zeros(3)

    def _step(self, dt: float, speed: float) -> None:
        cfg, rng = self.cfg, self.rng
        self.wheel_speed = (1.0 + self.slip) * speed + float(
            rng.normal(0.0, cfg.wheel_speed_noise_m_s))
        self.heading_error += float(rng.normal(0.0, cfg.heading_drift_rad_sqrt_s
                                               * math.sqrt(dt)))
        g = self.cfg.gnss
        if g is not None:
            a = math.exp(-dt / g.error_time_constant_s)
            self.gnss_error = a * self.gnss_error + math.sqrt(1.0 - a * a) * rng.normal(
                0.0, self._gnss_sigma)

    def update(self, t: float, centre: np.ndarray, platform_velocity: np.ndarray,
               heading: float) -> AgvFix:
        """The fix at t [s] from the true deck centre [m], the platform's true velocity
        [m/s] and heading [rad] (held since the previous call)."""
        centre = np.asarray(centre, float)
        speed = float(np.linalg.norm(np.asarray(platform_velocity, float)[:2]))
        while self._t + STEP_S <= t + 1e-9:
            self._t += STEP_S
            self._step(STEP_S, speed)
            self.own_position = self.own_position + self._velocity(heading) * STEP_S
        self._centre = centre
        cfg = self.cfg
        sigma_v = math.hypot(cfg.reported_velocity_sigma_m_s,
                             cfg.reported_speed_fraction * abs(self.wheel_speed))
        psi = heading + self.heading_error
        sigma_psi = math.sqrt(cfg.heading_error_rad**2
                              + cfg.heading_drift_rad_sqrt_s**2 * max(t, 0.0))
        if cfg.gnss is None:
            return AgvFix(t, self.own_position.copy(), self._velocity(heading), psi, None,
                          sigma_v, sigma_psi)
        return AgvFix(t, centre + self.gnss_error, self._velocity(heading), psi,
                      cfg.gnss.reported_sigma_m, sigma_v, sigma_psi)

    def _velocity(self, heading: float) -> np.ndarray:
        psi = heading + self.heading_error
        return self.wheel_speed * np.array([math.cos(psi), math.sin(psi), 0.0])

    def known_pose(self, fix: AgvFix, p: np.ndarray, R: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
        """A true pose on the AGV (position [m], R_world_x) as the AGV believes it, given its
        fix of the same instant (update's): the deck centre's error and the heading's."""
        Rz = _rot_z(self.heading_error)
        return fix.p + Rz @ (np.asarray(p, float) - self._centre), Rz @ np.asarray(R, float)
