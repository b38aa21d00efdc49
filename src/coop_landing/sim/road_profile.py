"""The landing lane's unevenness as ISO 8608 classifies roads: two wheel tracks, each with
the class's displacement power spectral density, correlated at long wavelengths.

ISO 8608 (one track, spatial frequency n [cycles/m], n0 = 0.1 cycles/m, waviness w = 2):

    G_d(n) = G_d(n0) (n / n0)**-2,   G_d(n0) [m**3] per class (the class's geometric mean)
    A 16e-6, B 64e-6, C 256e-6, D 1024e-6, E 4096e-6

synthesised as a sum of cosines over N_BANDS logarithmic bands of [N_MIN, N_MAX]: band i
of edges [n_lo, n_hi] carries one cosine at a frequency drawn in the band, of amplitude
a_i with a_i**2 / 2 = the band's share of the spectrum, in closed form

    integral_{n_lo}^{n_hi} G_d(n) dn = G_d(n0) n0**2 (1/n_lo - 1/n_hi),

so a track's variance is exactly G_d(n0) n0**2 (1/N_MIN - 1/N_MAX). The two tracks
(y = +-half_track) are h_L = c + d, h_R = c - d with a common part c and a difference part
d of the band powers (1 + g_i)/2 and (1 - g_i)/2, g(n) = exp(-n / coherence_n) the tracks'
coherence: each track keeps the ISO spectrum, their cross-spectrum is g(n) G_d(n). Across
the lane the height is c + d y / half_track (y clipped to the tracks): what the AGV's
wheels ride on. Pure numpy, from its own seeded generator; `flat` is zero everywhere.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import LANES

N0 = 0.1                 # [cycles/m] ISO 8608's reference spatial frequency
N_MIN = 0.011            # [cycles/m] longest wavelength synthesised (about 90 m)
N_MAX = 2.83             # [cycles/m] shortest (0.35 m: a wheel's footprint filters less)
N_BANDS = 160
# [m**3] G_d(n0) of classes A-E, LANES' order after `flat`
ISO_CLASSES = dict(zip(LANES[1:], (16e-6, 64e-6, 256e-6, 1024e-6, 4096e-6), strict=True))


def band_power(g_n0: float, n_lo, n_hi):
    """[m**2] the ISO spectrum G_d(n0) (n/n0)**-2 integrated over [n_lo, n_hi] cycles/m."""
    return g_n0 * N0**2 * (1.0 / np.asarray(n_lo, float) - 1.0 / np.asarray(n_hi, float))


def track_variance(lane: str) -> float:
    """[m**2] one track's height variance over the synthesised band (closed form)."""
    return 0.0 if lane == "flat" else float(band_power(ISO_CLASSES[lane], N_MIN, N_MAX))


class RoadProfile:
    """h(x, y) [m] over the lane for one ISO 8608 class (or `flat`)."""

    def __init__(self, lane: str, half_track_m: float, coherence_n: float,
                 rng: np.random.Generator) -> None:
        if lane not in LANES:
            raise ValueError(f"lane {lane!r} is not one of {', '.join(LANES)}")
        self.lane, self.half_track = lane, half_track_m
        edges = np.geomspace(N_MIN, N_MAX, N_BANDS + 1)
        self.n = rng.uniform(edges[:-1], edges[1:])           # [cycles/m]
        power = (band_power(ISO_CLASSES[lane], edges[:-1], edges[1:]) if lane != "flat"
                 else np.zeros(N_BANDS))
        g = np.exp(-self.n / coherence_n)
        self.a_common = np.sqrt(power * (1.0 + g))           # a**2/2 = power (1 + g)/2
        self.a_diff = np.sqrt(power * (1.0 - g))
        self.phase_common = rng.uniform(0.0, 2.0 * math.pi, N_BANDS)
        self.phase_diff = rng.uniform(0.0, 2.0 * math.pi, N_BANDS)
        self.k = 2.0 * math.pi * self.n                        # [rad/m]

    def _parts(self, x: np.ndarray):
        # Once per distinct x: a heightfield's rows share their x.
        xs, inverse = np.unique(x, return_inverse=True)
        c = (np.cos(np.multiply.outer(xs, self.k) + self.phase_common) * self.a_common).sum(-1)
        d = (np.cos(np.multiply.outer(xs, self.k) + self.phase_diff) * self.a_diff).sum(-1)
        return c[inverse].reshape(x.shape), d[inverse].reshape(x.shape)

    def _across(self, y) -> np.ndarray:
        return np.clip(np.asarray(y, float) / self.half_track, -1.0, 1.0)

    def height(self, x, y) -> np.ndarray:
        """[m] at (x, y) [m]: c(x) + d(x) y / half_track, y clipped to the wheel tracks."""
        x = np.asarray(x, float)
        if self.lane == "flat":
            return np.zeros(np.broadcast(x, np.asarray(y)).shape)
        c, d = self._parts(x)
        return c + d * self._across(y)
