"""|a_p| of the deck, as an IMU on the platform gives it (terrain jolts show up here): the
vibration term k_vib |a_p| of R^p (Eq. 12). Differences of the deck's velocity between the
updates (the world's harness calls it at its platform-state rate)."""
from __future__ import annotations

import numpy as np


class DeckAccelerometer:
    def __init__(self) -> None:
        self.norm_m_s2 = 0.0
        self._prev: tuple[float, np.ndarray] | None = None

    def update(self, t: float, velocity: np.ndarray) -> float:
        """[m/s**2] at t [s] from the deck's velocity [m/s, world]."""
        if self._prev is not None and t > self._prev[0]:
            self.norm_m_s2 = float(np.linalg.norm(np.asarray(velocity) - self._prev[1])
                                   / (t - self._prev[0]))
        self._prev = (t, np.asarray(velocity, float).copy())
        return self.norm_m_s2
