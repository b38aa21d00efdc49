"""What the flight controller's estimator reports instead of the truth: the error of the
simulated FC's ODOMETRY (config/flight_controller.yaml `odometry: rtk | gps | truth`).

PX4 fuses its IMU with GNSS (RTK or plain) in EKF2: what leaves it is propagated on the
IMU, so its error is mostly slow (the GNSS error it has absorbed), with little white noise
on top. Per axis, at each ODOMETRY sample (dt since the previous one):

    reported p = p + b + e_p + w_p      w_p ~ N(0, position_noise_m^2)         white
    reported v = v + e_v + w_v          w_v ~ N(0, velocity_noise_m_s^2)       white
    e(t + dt)  = a e(t) + sqrt(1 - a^2) N(0, sigma^2),  a = exp(-dt / error_time_constant_s)
                 (first-order Gauss-Markov, sigma = position_error_m, velocity_error_m_s)
    b(t + dt)  = b(t) + N(0, drift_m_sqrt_s^2 dt)                              random walk

and, in a mode with `reset_interval_s` > 0, an estimator reset about that often (each
interval drawn uniformly in [0.5, 1.5] x it): the bias jumps by up to `reset_jump_m` per
horizontal axis and ODOMETRY's reset_counter counts it, as PX4's does on a GNSS glitch or a
position reset. The attitude and the body rates are the truth (EKF2's attitude is good to
a fraction of a degree; not modelled); so are the FC's own HOLD and LAND (they fly the
truth). `truth` reports the state as it is. Pure numpy, from its own seeded generator.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import OdometryQualityConfig


class OdometryError:
    def __init__(self, quality: OdometryQualityConfig | None, rng: np.random.Generator) -> None:
        self.q = quality
        self.rng = rng
        self.bias = np.zeros(3)
        q = quality
        self.e_p = np.zeros(3) if q is None else rng.normal(0.0, q.position_error_m, 3)
        self.e_v = np.zeros(3) if q is None else rng.normal(0.0, q.velocity_error_m_s, 3)
        self.resets = 0
        self._t: float | None = None
        self._next_reset = self._draw_reset(0.0)

    def _draw_reset(self, t: float) -> float:
        if self.q is None or self.q.reset_interval_s <= 0.0:
            return math.inf
        return t + self.q.reset_interval_s * float(self.rng.uniform(0.5, 1.5))

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(position error [m], velocity error [m/s]) of the ODOMETRY sample at t [s]."""
        q = self.q
        if q is None:
            return np.zeros(3), np.zeros(3)
        if self._t is not None and t > self._t:
            dt = t - self._t
            a = math.exp(-dt / q.error_time_constant_s)
            k = math.sqrt(1.0 - a * a)
            self.e_p = a * self.e_p + k * self.rng.normal(0.0, q.position_error_m, 3)
            self.e_v = a * self.e_v + k * self.rng.normal(0.0, q.velocity_error_m_s, 3)
            self.bias = self.bias + self.rng.normal(0.0, q.drift_m_sqrt_s * math.sqrt(dt), 3)
        self._t = t
        if t >= self._next_reset:
            jump = self.rng.uniform(-q.reset_jump_m, q.reset_jump_m, 3)
            jump[2] = 0.0
            self.bias = self.bias + jump
            self.resets += 1
            self._next_reset = self._draw_reset(t)
        return (self.bias + self.e_p + self.rng.normal(0.0, q.position_noise_m, 3),
                self.e_v + self.rng.normal(0.0, q.velocity_noise_m_s, 3))
