"""Stage two: minimum-jerk motion primitives in closed form (Mueller, Hehn, D'Andrea 2015).

Each axis is an independent fifth-order polynomial minimising the integral of squared jerk
(Eq. 5-6). With Delta_p = p_f - p_0 - v_0 T - a_0 T**2 / 2, Delta_v = v_f - v_0 - a_0 T and
Delta_a = a_f - a_0, the trajectory is

    p(t) = alpha/120 t^5 + beta/24 t^4 + gamma/6 t^3 + a_0/2 t^2 + v_0 t + p_0

with (alpha, beta, gamma) a linear map of (Delta_p, Delta_v, Delta_a) for fixed end
acceleration, and of (Delta_p, Delta_v) when the end acceleration is free (then the jerk
vanishes at T). Everything here is vectorised over a leading batch axis B: arrays are
(B, 3) per primitive, T is (B,). World frame ENU, z up; units [m], [s].

The input-feasibility test is Mueller's recursive bisection: on a time section, analytic
bounds on the mass-normalised thrust f = |a + g e_z| and on the roll/pitch rate
|omega_xy| <= |j| / f decide feasibility; sections that the bounds cannot decide are halved
until they are shorter than `min_section_s`. The test runs compiled (numba) over the
batch, one primitive at a time with an explicit stack of sections.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

GRAVITY = 9.81


def coefficients_fixed(dp, dv, da, T):
    """(alpha, beta, gamma) for fixed end position, velocity and acceleration.

    dp [m], dv [m/s], da [m/s**2] of any broadcastable shape; T [s] broadcastable to them.
    """
    T = np.asarray(T, dtype=float)
    T2, T3, T5 = T * T, T**3, T**5
    alpha = (720.0 * dp - 360.0 * T * dv + 60.0 * T2 * da) / T5
    beta = (-360.0 * T * dp + 168.0 * T2 * dv - 24.0 * T3 * da) / T5
    gamma = (60.0 * T2 * dp - 24.0 * T3 * dv + 3.0 * T**4 * da) / T5
    return alpha, beta, gamma


def coefficients_free_acceleration(dp, dv, T):
    """(alpha, beta, gamma) for fixed end position and velocity, free end acceleration."""
    T = np.asarray(T, dtype=float)
    T2, T3, T5 = T * T, T**3, T**5
    alpha = (320.0 * dp - 120.0 * T * dv) / T5
    beta = (-200.0 * T * dp + 72.0 * T2 * dv) / T5
    gamma = (40.0 * T2 * dp - 12.0 * T3 * dv) / T5
    return alpha, beta, gamma


@dataclass(frozen=True)
class Primitives:
    """A batch of B three-axis primitives. Arrays (B, 3) except T (B,)."""

    p0: np.ndarray
    v0: np.ndarray
    a0: np.ndarray
    alpha: np.ndarray
    beta: np.ndarray
    gamma: np.ndarray
    T: np.ndarray

    @property
    def size(self) -> int:
        return int(self.T.shape[0])

    def _t(self, t) -> np.ndarray:
        """Times as (B, M, 1): a scalar or (M,) is shared by all primitives, (B, M) is
        per primitive [s]."""
        t = np.asarray(t, dtype=float)
        if t.ndim < 2:
            t = np.broadcast_to(np.atleast_1d(t)[None, :], (self.size, np.atleast_1d(t).size))
        return t[..., None]

    def _coeffs(self):
        return tuple(c[:, None, :] for c in (self.p0, self.v0, self.a0, self.alpha,
                                            self.beta, self.gamma))

    def position(self, t) -> np.ndarray:
        """[m], shape (B, M, 3)."""
        t = self._t(t)
        p0, v0, a0, al, be, ga = self._coeffs()
        return p0 + t * (v0 + t * (a0 / 2 + t * (ga / 6 + t * (be / 24 + t * al / 120))))

    def velocity(self, t) -> np.ndarray:
        """[m/s], shape (B, M, 3)."""
        t = self._t(t)
        _, v0, a0, al, be, ga = self._coeffs()
        return v0 + t * (a0 + t * (ga / 2 + t * (be / 6 + t * al / 24)))

    def acceleration(self, t) -> np.ndarray:
        """[m/s**2], shape (B, M, 3)."""
        t = self._t(t)
        _, _, a0, al, be, ga = self._coeffs()
        return a0 + t * (ga + t * (be / 2 + t * al / 6))

    def jerk(self, t) -> np.ndarray:
        """[m/s**3], shape (B, M, 3)."""
        t = self._t(t)
        _, _, _, al, be, ga = self._coeffs()
        return ga + t * (be + t * al / 2)

    def snap(self, t) -> np.ndarray:
        """[m/s**4], shape (B, M, 3)."""
        t = self._t(t)
        _, _, _, al, be, _ = self._coeffs()
        return be + t * al

    def thrust(self, t, g: float = GRAVITY) -> np.ndarray:
        """Mass-normalised collective thrust |a + g e_z| [m/s**2], shape (B, M)."""
        acc = self.acceleration(t)
        acc[..., 2] += g
        return np.linalg.norm(acc, axis=-1)

    def body_rates(self, t, g: float = GRAVITY) -> np.ndarray:
        """Roll/pitch body rate omega = z_b x dz_b/dt [rad/s] in the world frame, (B, M, 3).

        Yaw rate is zero by choice (the heading is free in the primitive); |omega| equals
        |dz_b/dt| = |j - (j . z_b) z_b| / f.
        """
        acc = self.acceleration(t)
        acc[..., 2] += g
        f = np.linalg.norm(acc, axis=-1, keepdims=True)
        z_b = acc / f
        j = self.jerk(t)
        z_dot = (j - np.sum(j * z_b, axis=-1, keepdims=True) * z_b) / f
        return np.cross(z_b, z_dot)

    def coefficients(self) -> np.ndarray:
        """Power-basis coefficients c[i] of p(t) = sum_i c[i] t^i, shape (B, 6, 3)."""
        return np.stack([self.p0, self.v0, self.a0 / 2, self.gamma / 6, self.beta / 24,
                         self.alpha / 120], axis=1)


def generate(p0, v0, a0, pf, vf, af, T, free_acceleration=None) -> Primitives:
    """Batch of primitives from start and end states.

    p0, v0, a0, pf, vf: (B, 3) or (3,) [m, m/s, m/s**2]; af: same, ignored on free axes;
    T: (B,) or scalar [s]; free_acceleration: bool (3,) or (B, 3), True where the end
    acceleration is left free (default: all fixed).
    """
    p0, v0, a0, pf, vf, af = (np.atleast_2d(np.asarray(x, dtype=float))
                              for x in (p0, v0, a0, pf, vf, af))
    T = np.atleast_1d(np.asarray(T, dtype=float))
    B = max(x.shape[0] for x in (p0, v0, a0, pf, vf, af, T[:, None]))
    p0, v0, a0, pf, vf, af = (np.broadcast_to(x, (B, 3)) for x in (p0, v0, a0, pf, vf, af))
    T = np.broadcast_to(T, (B,))
    Tc = T[:, None]
    dp = pf - p0 - v0 * Tc - a0 * Tc**2 / 2
    dv = vf - v0 - a0 * Tc
    da = af - a0
    alpha, beta, gamma = coefficients_fixed(dp, dv, da, Tc)
    if free_acceleration is not None:
        free = np.broadcast_to(np.asarray(free_acceleration, dtype=bool), (B, 3))
        if free.any():
            fa, fb, fg = coefficients_free_acceleration(dp, dv, Tc)
            alpha, beta, gamma = (np.where(free, f, x) for f, x in
                                  ((fa, alpha), (fb, beta), (fg, gamma)))
    return Primitives(p0.copy(), v0.copy(), a0.copy(), alpha, beta, gamma, T.copy())


@numba.njit(cache=True)
def _cubic_range_axis(c0, c1, c2, c3, t1, t2):
    """Min and max of c0 + c1 t + c2 t^2 + c3 t^3 on [t1, t2]."""
    v1 = c0 + t1 * (c1 + t1 * (c2 + t1 * c3))
    v2 = c0 + t2 * (c1 + t2 * (c2 + t2 * c3))
    lo, hi = min(v1, v2), max(v1, v2)
    # Stationary points: c1 + 2 c2 t + 3 c3 t^2 = 0.
    qa, qb, qc = 3.0 * c3, 2.0 * c2, c1
    if abs(qa) > 1e-12:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            sq = math.sqrt(disc)
            for r in ((-qb + sq) / (2.0 * qa), (-qb - sq) / (2.0 * qa)):
                if t1 < r < t2:
                    v = c0 + r * (c1 + r * (c2 + r * c3))
                    lo, hi = min(lo, v), max(hi, v)
    elif abs(qb) > 1e-12:
        r = -qc / qb
        if t1 < r < t2:
            v = c0 + r * (c1 + r * (c2 + r * c3))
            lo, hi = min(lo, v), max(hi, v)
    return lo, hi


@numba.njit(cache=True)
def _quadratic_abs_max_axis(c0, c1, c2, t1, t2):
    """Max of |c0 + c1 t + c2 t^2| on [t1, t2]."""
    best = max(abs(c0 + t1 * (c1 + t1 * c2)), abs(c0 + t2 * (c1 + t2 * c2)))
    if abs(c2) > 1e-12:
        r = -c1 / (2.0 * c2)
        if t1 < r < t2:
            best = max(best, abs(c0 + r * (c1 + r * c2)))
    return best


@numba.njit(cache=True)
def _thrust_and_rate(c, j, t):
    """Exact mass-normalised thrust [m/s**2] and roll/pitch rate [rad/s] at time t."""
    ax = c[0, 0] + t * (c[1, 0] + t * (c[2, 0] + t * c[3, 0]))
    ay = c[0, 1] + t * (c[1, 1] + t * (c[2, 1] + t * c[3, 1]))
    az = c[0, 2] + t * (c[1, 2] + t * (c[2, 2] + t * c[3, 2]))
    f = math.sqrt(ax * ax + ay * ay + az * az)
    jx = j[0, 0] + t * (j[1, 0] + t * j[2, 0])
    jy = j[0, 1] + t * (j[1, 1] + t * j[2, 1])
    jz = j[0, 2] + t * (j[1, 2] + t * j[2, 2])
    if f <= 0.0:
        return f, math.inf
    along = (jx * ax + jy * ay + jz * az) / f
    px, py, pz = jx - along * ax / f, jy - along * ay / f, jz - along * az / f
    return f, math.sqrt(px * px + py * py + pz * pz) / f


@numba.njit(cache=True)
def _verdict_one(c, j, T, f_min, f_max, omega_max, min_section):
    """Mueller's recursive test for one primitive (explicit stack instead of recursion).

    c: (4, 3) thrust polynomial coefficients per axis, j: (3, 3) jerk coefficients."""
    for t in (0.0, T):
        f, _ = _thrust_and_rate(c, j, t)
        if f > f_max:
            return 2
        if f < f_min:
            return 3
    stack = np.empty((64, 2))
    stack[0, 0], stack[0, 1] = 0.0, T
    top = 1
    unsure = False
    while top > 0:
        top -= 1
        t1, t2 = stack[top, 0], stack[top, 1]
        f_upper2 = 0.0
        f_lower2 = 0.0
        j_upper2 = 0.0
        for k in range(3):
            lo, hi = _cubic_range_axis(c[0, k], c[1, k], c[2, k], c[3, k], t1, t2)
            f_upper2 += max(lo * lo, hi * hi)
            if not (lo <= 0.0 <= hi):
                f_lower2 += min(lo * lo, hi * hi)
            jm = _quadratic_abs_max_axis(j[0, k], j[1, k], j[2, k], t1, t2)
            j_upper2 += jm * jm
        f_upper, f_lower = math.sqrt(f_upper2), math.sqrt(f_lower2)
        f_mid, omega_mid = _thrust_and_rate(c, j, 0.5 * (t1 + t2))
        if f_lower > f_max or f_mid > f_max:
            return 2
        if f_upper < f_min or f_mid < f_min:
            return 3
        if omega_mid > omega_max:
            return 4
        omega_upper = math.sqrt(j_upper2) / f_lower if f_lower > 0.0 else math.inf
        if f_upper <= f_max and f_lower >= f_min and omega_upper <= omega_max:
            continue
        if t2 - t1 < min_section or top + 2 > stack.shape[0]:
            unsure = True
            continue
        mid = 0.5 * (t1 + t2)
        stack[top, 0], stack[top, 1] = t1, mid
        stack[top + 1, 0], stack[top + 1, 1] = mid, t2
        top += 2
    return 1 if unsure else 0


@numba.njit(cache=True)
def _verdicts(c, j, T, f_min, f_max, omega_max, min_section):
    out = np.empty(T.shape[0], dtype=np.int8)
    for i in range(T.shape[0]):
        out[i] = _verdict_one(c[i], j[i], T[i], f_min, f_max, omega_max, min_section)
    return out


def check_feasibility(prims: Primitives, f_min: float, f_max: float, omega_max: float,
                      min_section_s: float = 0.02, g: float = GRAVITY) -> np.ndarray:
    """Mueller's input-feasibility test for every primitive of the batch.

    f_min, f_max: mass-normalised thrust limits [m/s**2]; omega_max: roll/pitch rate limit
    [rad/s]; min_section_s: shortest section bisected further [s].
    Returns planning.plan.Feasibility values (ints), shape (B,).
    """
    c0 = prims.a0.copy()
    c0[:, 2] += g
    c = np.ascontiguousarray(np.stack([c0, prims.gamma, prims.beta / 2.0,
                                       prims.alpha / 6.0], axis=1))
    j = np.ascontiguousarray(np.stack([prims.gamma, prims.beta, prims.alpha / 2.0], axis=1))
    return _verdicts(c, j, np.ascontiguousarray(prims.T, dtype=float), float(f_min),
                     float(f_max), float(omega_max), float(min_section_s))
