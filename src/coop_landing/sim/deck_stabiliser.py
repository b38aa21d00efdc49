"""The deck's servo controller holding the deck's attitude in the world on a chassis that
pitches and rolls (config/sim.yaml `deck_stabilised`): the joint setpoints are the deck's
commanded attitude (sim/deck_actuator.py's rate-limited, delayed setpoint, world frame)
less the chassis attitude its IMU measured `deck_stabiliser_delay_s` ago,

    joint = clip(setpoint - chassis_measured(t - delay), +-tilt_max),
    joint rate = setpoint rate - chassis rate measured(t - delay),

first order in the chassis angles (the roll joint sits on the pitch joint; at 20 deg of
deck pitch the roll it compensates is off by 1 - cos 20 deg = 6 % of the chassis roll).
The joints' own rate limit still holds (the world's joint motors). Unstabilised, the joints
take the setpoint as it is and the deck rides the chassis. The IMU's error (one draw per
axis per run, `chassis_tilt_error_rad`) goes into both the compensation and what the
platform reports of its deck (sim/harness.py): the deck ends off by it, and says it is not.
Pure numpy.
"""
from __future__ import annotations

import collections

import numpy as np


class DeckStabiliser:
    def __init__(self, enabled: bool, delay_s: float, tilt_max_rad: float,
                 tilt_error_rad: float, rng: np.random.Generator) -> None:
        self.enabled, self.delay, self.tilt_max = enabled, delay_s, tilt_max_rad
        self.tilt_error = rng.normal(0.0, tilt_error_rad, 2) if tilt_error_rad > 0 \
            else np.zeros(2)
        self._history: collections.deque = collections.deque()
        self.measured = np.zeros(4)     # [pitch, roll, pitch rate, roll rate] now (rad, rad/s)

    def measure(self, t: float, attitude: np.ndarray, rates: np.ndarray) -> None:
        """The chassis's true (pitch, roll) [rad] and their rates [rad/s] at t [s]."""
        self.measured = np.concatenate([np.asarray(attitude, float) + self.tilt_error,
                                        np.asarray(rates, float)])
        self._history.append((t, self.measured))
        while len(self._history) > 1 and self._history[1][0] <= t - self.delay + 1e-9:
            self._history.popleft()

    def joints(self, setpoint, rate) -> tuple[list[float], list[float]]:
        """Joint (pitch, roll) setpoints [rad] and rate targets [rad/s] for the deck's
        world-frame setpoint [rad] and its rate [rad/s]."""
        if not self.enabled or not self._history:
            return list(setpoint), list(rate)
        chassis = self._history[0][1]
        joints = [max(-self.tilt_max, min(self.tilt_max, setpoint[i] - chassis[i]))
                  for i in range(2)]
        rates = [rate[i] - chassis[2 + i] for i in range(2)]
        return joints, rates

