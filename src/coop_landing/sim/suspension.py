"""The AGV's chassis on its four wheel springs: heave z, pitch theta and roll phi of the
sprung mass about its static ride, driven by the road under the wheels (the tyres follow
the road; config/sim.yaml `suspension`).

Small angles, FLU (theta > 0 nose down, phi > 0 left side up), wheel i at (x_i, y_i)
from the chassis centre; the chassis point above it is at

    z_i = z - x_i theta + y_i phi

and its spring-damper pushes with F_i = -k (z_i - r_i) - c (dz_i/dt - dr_i/dt), r_i the
road under wheel i. Gravity is balanced by the static deflection, so the state is the
deviation from riding the road's mean plane at rest:

    m z''       = sum F_i
    I_yy theta'' = -sum x_i F_i
    I_xx phi''   =  sum y_i F_i

stepped by semi-implicit (symplectic) Euler at the physics rate. Heave, pitch and roll
natural frequencies sqrt(4k/m), sqrt(4k a**2/I_yy), sqrt(4k b**2/I_xx) for half wheelbase
a, half track b. On a flat road at rest it stays exactly at rest. Pure numpy.
"""
from __future__ import annotations

import numpy as np

from coop_landing.config import SuspensionConfig

WHEEL_X_M, WHEEL_Y_M = 0.35, 0.38     # urdf/agv.urdf, half wheelbase and half track


class Suspension:
    def __init__(self, cfg: SuspensionConfig, half_wheelbase_m: float,
                 half_track_m: float) -> None:
        self.cfg = cfg
        a, b = half_wheelbase_m, half_track_m
        # Wheels: front-left, front-right, rear-left, rear-right.
        self.wheel_x = np.array([a, a, -a, -a])
        self.wheel_y = np.array([b, -b, b, -b])
        # dz_i = G q for q = (z, theta, phi); forces map back by G.T.
        self.G = np.stack([np.ones(4), -self.wheel_x, self.wheel_y], axis=1)
        self.inertia = np.array([cfg.sprung_mass_kg, cfg.pitch_inertia_kg_m2,
                                 cfg.roll_inertia_kg_m2])
        self.q = np.zeros(3)            # [m, rad, rad]
        self.q_dot = np.zeros(3)        # [m/s, rad/s, rad/s]
        self.q_ddot = np.zeros(3)       # [m/s**2, rad/s**2, rad/s**2] of the last step

    def settle(self, road: np.ndarray) -> None:
        """At rest on the road heights road [m] under the four wheels (the static pose: the
        least-squares plane through them)."""
        self.q = np.linalg.lstsq(self.G, np.asarray(road, float), rcond=None)[0]
        self.q_dot[:] = 0.0
        self.q_ddot[:] = 0.0

    def step(self, dt: float, road: np.ndarray, road_rate: np.ndarray) -> np.ndarray:
        """One step of dt [s] with the road heights [m] and their rates [m/s] under the
        wheels; returns q = (heave [m], pitch [rad], roll [rad])."""
        cfg = self.cfg
        deflection = self.G @ self.q - road
        rate = self.G @ self.q_dot - road_rate
        force = -cfg.corner_stiffness_n_m * deflection - cfg.corner_damping_n_s_m * rate
        self.q_ddot = (self.G.T @ force) / self.inertia
        self.q_dot = self.q_dot + self.q_ddot * dt
        self.q = self.q + self.q_dot * dt
        return self.q

    def natural_frequencies_hz(self) -> np.ndarray:
        """Undamped heave, pitch and roll frequencies [Hz] (the modes decouple: the wheels
        sit symmetrically)."""
        k_modal = self.cfg.corner_stiffness_n_m * np.sum(self.G**2, axis=0)
        return np.sqrt(k_modal / self.inertia) / (2.0 * np.pi)
