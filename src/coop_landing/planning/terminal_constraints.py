"""The terminal constraints of Eq. 2 as CasADi expressions, shared by both stage-one solvers.

terminal.py (IPOPT on the full transcription) and rti.py (SQP on the condensed problem)
read the same expressions, so they solve the same problem: (2d) touchdown position, (2e)
touchdown velocity, (2h) the tilt limit, (2i) the deck's actuation time, the landing window
and the touchdown brake, all functions of T_f, the terminal state X(T_f) = [p_x, p_z, v_x,
v_z, a_x, a_z] (plane of travel, x forward, z up [m, m/s, m/s**2]) and the parameter vector.
"""
from __future__ import annotations

import math

import casadi as ca

from coop_landing.config import PlannerConfig, PlatformConfig

N_STATE = 6
N_INPUT = 2
# Parameter vector layout: x0(6), target p(2), target v(2), target a(2), touchdown speed,
# deck pitch now, window end, contact offset.
N_PARAM = 16

# The constraints of Eq. 2 that act on the terminal state only, in the order both solvers
# use; `terminal_bounds` gives their (lower, upper) bounds.
TERMINAL_GROUPS = ("terminal_position", "terminal_velocity", "tilt", "actuation_time",
                   "window", "touchdown_brake")


def terminal_expressions(T, xf, P, cfg: PlannerConfig, platform: PlatformConfig) -> dict:
    """(2d), (2e), (2h), (2i), the window and the touchdown brake as CasADi expressions of
    T_f, the terminal state xf = X(T_f) and the parameter vector P (layout: N_PARAM)."""
    g = cfg.gravity_m_s2
    tp, tv, ta = P[6:8], P[8:10], P[10:12]
    s_td, deck_pitch, window, offset = P[12], P[13], P[14], P[15]
    ax, az = xf[4], xf[5]
    phi = ca.atan2(ax, az + g)
    normal = ca.vertcat(ca.sin(phi), ca.cos(phi))
    p_goal = tp + tv * T + ta * T**2 / 2 + offset * normal
    v_goal = tv + ta * T - s_td * normal
    tan_max = math.tan(platform.tilt_max_rad)
    omega, tau = platform.tilt_rate_max_rad_s, platform.actuation_delay_s
    return {
        "terminal_position": xf[0:2] - p_goal,
        "terminal_velocity": xf[2:4] - v_goal,
        # (2h) as two smooth inequalities, with a_z + g kept positive (thrust upward).
        "tilt": ca.vertcat(tan_max * (az + g) - ax, tan_max * (az + g) + ax, az + g),
        # (2i) with |.| split into two smooth inequalities.
        "actuation_time": ca.vertcat(T - (phi - deck_pitch) / omega - tau,
                                     T - (deck_pitch - phi) / omega - tau),
        "window": window - T,
        "touchdown_brake": ca.dot(xf[4:6] - ta, normal),
    }


def terminal_bounds(cfg: PlannerConfig) -> dict[str, tuple[float, float]]:
    brake = cfg.touchdown_brake_max_m_s2
    return {"terminal_position": (0.0, 0.0), "terminal_velocity": (0.0, 0.0),
            "tilt": (0.0, math.inf), "actuation_time": (0.0, math.inf),
            "window": (0.0, math.inf), "touchdown_brake": (-brake, brake)}

