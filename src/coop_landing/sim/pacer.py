"""Keeping simulated time on the wall clock: how long the physics loop pauses after a step.

Ahead of the wall clock the loop waits for it. Behind it, the loop catches up, but at no
more than `catch_up_speed` times the real-time factor, so that nodes answering in wall time
are not left behind by a burst of steps. A lag beyond `max_lag_s` is forgiven: sim time
slips by the excess, which is counted.
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class RealTimePacer:
    dt: float                     # [s] sim time per step
    real_time_factor: float = 1.0
    max_lag_s: float = 0.1        # [s] wall time behind that is still caught up
    catch_up_speed: float = 2.0   # sim time at most this many times the factor while behind
    wall_start: float = 0.0       # [s] the wall clock at sim time zero
    lag_events: int = field(default=0, init=False)   # steps that found the lag too large
    forgiven_s: float = field(default=0.0, init=False)   # [s] wall time given up in total

    def __post_init__(self) -> None:
        for name in ("dt", "real_time_factor", "max_lag_s"):
            if not getattr(self, name) > 0:
                raise ValueError(f"RealTimePacer.{name} must be > 0, got {getattr(self, name)}")
        if not self.catch_up_speed >= 1:
            raise ValueError(f"RealTimePacer.catch_up_speed must be >= 1, got "
                             f"{self.catch_up_speed}")
        self._wall0 = self.wall_start

    @property
    def min_step_wall_s(self) -> float:
        """[s] the shortest wall time a step may take (while catching up)."""
        return self.dt / self.real_time_factor / self.catch_up_speed

    def pause(self, sim_elapsed: float, step_start: float, now: float) -> float:
        """[s] how long to sleep after a step that began at wall time `step_start` and
        ended at `now`, with `sim_elapsed` [s] of sim time run since the start."""
        ahead = sim_elapsed / self.real_time_factor - (now - self._wall0)
        if ahead < -self.max_lag_s:
            excess = -ahead - self.max_lag_s
            self.lag_events += 1
            self.forgiven_s += excess
            self._wall0 += excess
            ahead = -self.max_lag_s
        return max(0.0, ahead, step_start + self.min_step_wall_s - now)
