"""The drone-side control loop over MAVLink: read odometry, run the Eq. 8-10 controller on
a reference, send body rates + thrust, keep the heartbeat and the offboard handshake going.

Used as it is by the in-process runner and by the controller node; time is the caller's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.control.geometric import ControlOutput, GeometricController
from coop_landing.link.mavlink import (
    HandshakePhase,
    MavlinkClient,
    OffboardHandshake,
    RateRequest,
    TouchdownDisarm,
)


@dataclass(frozen=True)
class Reference:
    """Trajectory point in the world frame (ENU): [m], [m/s], [m/s**2], [m/s**3], [rad]."""

    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    yaw: float = 0.0

    @staticmethod
    def hold(p, yaw: float = 0.0) -> Reference:
        z = np.zeros(3)
        return Reference(np.asarray(p, float), z, z, z, yaw)


class OffboardLoop:
    """One `tick(t, reference)` per control period."""

    def __init__(self, client: MavlinkClient, controller: GeometricController,
                 odometry_timeout_s: float = 0.2, bias_time_constant_s: float = 0.5,
                 k_integral_1_s: float = 0.0, integral_max_m_s2: float = 0.0,
                 odometry_rate_hz: float | None = None,
                 disarm_at_touchdown: bool = False) -> None:
        self.client = client
        # The graph's controller passes False: its bridge disarms on the cut setpoints.
        self.disarm = TouchdownDisarm(client) if disarm_at_touchdown else None
        self.odometry_rate_hz = odometry_rate_hz
        self.rate_request: RateRequest | None = None
        self.controller = controller
        self.handshake: OffboardHandshake | None = None
        self.odometry_timeout = odometry_timeout_s
        self.last_output: ControlOutput | None = None
        # Low-passed feedback effort [m/s**2]: what the model leaves out (drag mismatch,
        # wind, mass error) as the drone has needed it; see `feedback_bias`.
        self.feedback_bias = np.zeros(3)
        # Integral action on the feedback (K_i, clamped): a mass or thrust error, wind,
        # drag mismatch; frozen while the motors are cut.
        self.integral = np.zeros(3)
        self.k_integral = k_integral_1_s
        self.integral_max = integral_max_m_s2
        self.bias_time_constant_s = bias_time_constant_s
        self._bias_t: float | None = None
        self.stale_odometry = 0

    def start(self, t: float) -> None:
        """Begin asking for the odometry rate (`odometry_rate_hz`) and arming / entering
        OFFBOARD (setpoints stream meanwhile)."""
        if self.odometry_rate_hz is not None:
            self.rate_request = RateRequest(self.client, self.odometry_rate_hz)
        self.handshake = OffboardHandshake(self.client, t)

    @property
    def in_offboard(self) -> bool:
        return self.handshake is not None and self.handshake.phase is HandshakePhase.DONE \
            and self.client.status.offboard

    def reset_integral(self) -> None:
        self.integral = np.zeros(3)

    def tick(self, t: float, reference: Reference, thrust_override_m_s2: float | None = None,
             integrate: bool = True) -> ControlOutput | None:
        """Poll, control, send. Without fresh odometry nothing is sent (PX4's own
        offboard failsafe then takes over): the controller never sees stale or NaN state.
        thrust_override_m_s2: send this thrust with zero rates instead (motor cut).
        integrate=False freezes the integral (the FC is not flying these setpoints)."""
        client = self.client
        client.heartbeat(t)
        client.poll(t)
        odom = client.odometry
        if odom is None or t - odom.t > self.odometry_timeout:
            self.stale_odometry += 1
            return None
        if thrust_override_m_s2 is not None:
            client.send_rates_thrust(t, np.zeros(3), thrust_override_m_s2, motors_cut=True)
            out = None
        else:
            # The odometry is a few ms old: carry it forward to now with the acceleration
            # last asked for (the vehicle is producing it).
            age = max(t - odom.t, 0.0)
            a = (self.last_output.a_des - [0.0, 0.0, self.controller.g]
                 if self.last_output is not None else np.zeros(3))
            p = odom.p + odom.v * age + 0.5 * a * age**2
            v = odom.v + a * age
            out = self.controller.compute(p, v, odom.R, reference.p, reference.v,
                                          reference.a, reference.j, reference.yaw,
                                          a_integral=self.integral)
            client.send_rates_thrust(t, out.body_rates, out.thrust_m_s2, motors_cut=False)
        if self.disarm is not None:
            self.disarm.tick(t, thrust_override_m_s2 is not None)
        if self.handshake is not None:
            self.handshake.tick(t)
        if self.rate_request is not None:
            self.rate_request.tick(t)
        if out is not None:
            self.last_output = out
            self._update_bias(t, out.a_feedback, integrate)
        return out

    def _update_bias(self, t: float, a_feedback: np.ndarray, integrate: bool = True) -> None:
        if self._bias_t is not None and t > self._bias_t:
            dt = t - self._bias_t
            k = 1.0 - math.exp(-dt / self.bias_time_constant_s)
            if integrate:
                self.integral = self.integral + self.k_integral * a_feedback * dt
            n = float(np.linalg.norm(self.integral))
            if n > self.integral_max:
                self.integral *= self.integral_max / n
            # What the model leaves out: the integral plus the low-passed proportional part.
            self.feedback_bias = self.feedback_bias + k * (a_feedback + self.integral
                                                           - self.feedback_bias)
        self._bias_t = t
