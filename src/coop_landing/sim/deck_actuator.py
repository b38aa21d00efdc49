"""The deck's servos as the platform sees them: a command takes effect tau_delay after it
is given and the deck angle then moves towards it no faster than omega_plat (Eq. 2i's
physical limits). Pure; the world feeds its output to the joint position controllers.
"""
from __future__ import annotations

import collections
import math


class DeckActuator:
    """Rate-limited, delayed position servo for the deck's pitch and roll [rad]."""

    def __init__(self, rate_limit_rad_s: float, delay_s: float, tilt_max_rad: float) -> None:
        self.rate_limit = rate_limit_rad_s
        self.delay = delay_s
        self.tilt_max = tilt_max_rad
        self._queue: collections.deque = collections.deque()
        self._target = (0.0, 0.0)       # the command in effect now (after the delay)
        self.setpoint = [0.0, 0.0]      # the rate-limited joint setpoint [pitch, roll]
        self.rate = [0.0, 0.0]          # its rate of change [rad/s]

    def command(self, t: float, pitch_rad: float, roll_rad: float) -> None:
        """A new target at time t [s]; NaN or infinite values are refused (kept level)."""
        if not (math.isfinite(pitch_rad) and math.isfinite(roll_rad)):
            raise ValueError(f"deck command must be finite, got ({pitch_rad}, {roll_rad})")
        clip = self.tilt_max
        self._queue.append((t + self.delay, max(-clip, min(clip, pitch_rad)),
                            max(-clip, min(clip, roll_rad))))

    def step(self, t: float, dt: float) -> tuple[float, float]:
        """Setpoint (pitch, roll) [rad] at time t after a step of dt [s]."""
        while self._queue and self._queue[0][0] <= t:
            _, pitch, roll = self._queue.popleft()
            self._target = (pitch, roll)
        for i in range(2):
            error = self._target[i] - self.setpoint[i]
            step = max(-self.rate_limit * dt, min(self.rate_limit * dt, error))
            self.setpoint[i] += step
            self.rate[i] = step / dt if dt > 0 else 0.0
        return self.setpoint[0], self.setpoint[1]

    def reset(self, pitch_rad: float, roll_rad: float) -> None:
        """Put the deck at an angle at once, no command pending (scripted tests)."""
        self._queue.clear()
        self._target = (pitch_rad, roll_rad)
        self.setpoint = [pitch_rad, roll_rad]
        self.rate = [0.0, 0.0]
