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


# [s] how far the simulation may fall behind the wall clock and still catch up (beyond it
# the lag is forgiven, counted on ~diagnostics). This machine's virtual CPUs stall for
# 20-100 ms now and then with nothing else running (a 1.3 ms loop of arithmetic took up to
# 117 ms): forgiving every lag above 10 ms had cost 4-14 % of real time over a landing,
# even with the synchronous publishers (docs/RESULTS.md).
MAX_LAG_S = 0.1
# How fast sim time may run while catching up (x real time): steps are spaced, not run back
# to back, so that the drone's nodes get wall time to answer. Unbounded bursts had the
# simulated FC flying setpoints 0.2 s old (a real FC runs on its own hardware in real time);
# at 2x the oldest was 0.012-0.063 s over 35 landings (0.2 s: PX4 COM_OF_LOSS_T).
CATCH_UP_SPEED = 2.0
# In lockstep nothing runs ahead of its answers, so a lag may be caught up at any speed the
# answers allow (a bound is needed only for the arithmetic).
LOCKSTEP_CATCH_UP_SPEED = 100.0


def pacer_for(dt: float, real_time_factor: float, lockstep: bool, wall_start: float
              ) -> RealTimePacer:
    """The pacer of sim_world's physics loop. In lockstep the factor is a ceiling on the
    average only: waits for answers are caught up (up to MAX_LAG_S, as fast as the answers
    come), what is beyond is forgiven."""
    return RealTimePacer(dt, real_time_factor, MAX_LAG_S,
                         LOCKSTEP_CATCH_UP_SPEED if lockstep else CATCH_UP_SPEED, wall_start)
