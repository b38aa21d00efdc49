"""Ground height of the world: the landing lane along +x from the AGV's start, an ISO 8608
road of the configured class (sim/road_profile.py; `flat`: level), flanked and followed by
rough ground (the no-landing zones) whose bumps jolt a vehicle crossing it.

Pure numpy; the world turns it into a PyBullet heightfield and drives the AGV over it.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import WorldConfig
from coop_landing.sim.road_profile import RoadProfile


class Terrain:
    """h(x, y) [m] over the world's ground plane (ENU, x along the AGV path)."""

    def __init__(self, cfg: WorldConfig, half_track_m: float, seed: int = 0) -> None:
        self.cfg = cfg
        rng = np.random.default_rng(seed)
        self._phase = rng.uniform(0.0, 2.0 * math.pi, 4)
        # The road from its own generator of the seed (the bumps' draws stay what they were).
        self.road = RoadProfile(cfg.lane, half_track_m, cfg.lane_coherence_cycles_m,
                                np.random.default_rng([seed, 29]))

    def is_rough(self, x, y) -> np.ndarray:
        """True where the ground is a no-landing zone."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        return (x > self.cfg.flat_length_m) | (np.abs(y) > self.cfg.flat_half_width_m)

    def height(self, x, y) -> np.ndarray:
        """Ground height [m]: the lane's road everywhere, and off the lane smooth bumps of the
        configured amplitude and wavelength on top, blended in over half a wavelength."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        lam, amp, p = self.cfg.rough_bump_length_m, self.cfg.rough_bump_height_m, self._phase
        k = 2.0 * math.pi / lam
        bumps = amp * 0.5 * (np.sin(k * x + p[0]) * np.sin(0.8 * k * y + p[1])
                             + np.sin(1.7 * k * x + p[2]) * np.cos(1.3 * k * y + p[3]))
        dx = x - self.cfg.flat_length_m
        dy = np.abs(y) - self.cfg.flat_half_width_m
        into = np.maximum(dx, dy)
        blend = np.clip(into / (0.5 * lam), 0.0, 1.0)
        return self.road.height(x, y) + blend * (bumps + amp)
