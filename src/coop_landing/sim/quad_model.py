"""Rotor and airframe forces of the simulated quadrotor (pure numpy, body FLU).

X configuration, rotors numbered as PX4's quad-X: 1 front-right (CCW), 2 rear-left (CCW),
3 front-left (CW), 4 rear-right (CW). Each rotor's thrust follows its command through a
first-order lag; a CCW-spinning rotor's drag torque yaws the body clockwise (negative z).
Rotor drag is linear in the air-relative body velocity; the induced-thrust term makes the
thrust grow with horizontal body speed, the effect Eq. 9's k_h compensates.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import AirframeConfig

# (x sign, y sign, yaw torque sign per unit thrust) for rotors 1..4 (FLU).
ROTOR_LAYOUT = np.array([[1.0, -1.0, -1.0], [-1.0, 1.0, -1.0], [1.0, 1.0, 1.0],
                         [-1.0, -1.0, 1.0]])


@dataclass
class RotorState:
    thrust_n: np.ndarray        # (4,) [N] current rotor thrusts


class QuadModel:
    """Forces and torques on the body from rotor commands, mass m [kg]."""

    def __init__(self, airframe: AirframeConfig, mass_kg: float, g: float = 9.81) -> None:
        self.cfg = airframe
        self.mass = mass_kg
        self.g = g
        self.max_thrust_per_rotor_n = airframe.thrust_to_weight * mass_kg * g / 4.0
        d = airframe.arm_length_m / math.sqrt(2.0)
        self.rotor_positions = np.column_stack([ROTOR_LAYOUT[:, 0] * d, ROTOR_LAYOUT[:, 1] * d,
                                                np.zeros(4)])
        self.yaw_signs = ROTOR_LAYOUT[:, 2]
        self.state = RotorState(np.zeros(4))

    def allocation(self) -> np.ndarray:
        """A with [T, tau_x, tau_y, tau_z] = A @ f for rotor thrusts f [N] (FLU)."""
        x, y = self.rotor_positions[:, 0], self.rotor_positions[:, 1]
        return np.vstack([np.ones(4), y, -x, self.yaw_signs * self.cfg.yaw_torque_ratio_m])

    def step_motors(self, command_n: np.ndarray, dt: float) -> np.ndarray:
        """Advance the motor lag by dt [s] towards command_n [N] (clipped to the rotor's
        range); returns the new thrusts [N]."""
        cmd = np.clip(np.asarray(command_n, float), 0.0, self.max_thrust_per_rotor_n)
        alpha = 1.0 - math.exp(-dt / self.cfg.motor_time_constant_s)
        self.state.thrust_n = self.state.thrust_n + alpha * (cmd - self.state.thrust_n)
        return self.state.thrust_n

    def body_wrench(self, R_world_body: np.ndarray, v_world: np.ndarray,
                    wind_world: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rotor thrusts [N] along body z at the rotor positions, extra body-frame force
        [N] at the centre of mass, body-frame torque [N m]) for the current rotors."""
        f = self.state.thrust_n
        v_body = R_world_body.T @ (np.asarray(v_world, float) - np.asarray(wind_world, float))
        drag = -np.asarray(self.cfg.rotor_drag_kg_s) * v_body
        horizontal = v_body[0] + v_body[1]
        induced = self.mass * self.cfg.induced_thrust_1_m * horizontal**2 * (f.sum() > 0.0)
        force = drag + np.array([0.0, 0.0, induced])
        tau_z = float(self.yaw_signs @ f) * self.cfg.yaw_torque_ratio_m
        return f.copy(), force, np.array([0.0, 0.0, tau_z])
