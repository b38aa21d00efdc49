"""The baseline the planner's solve times are compared with: Eq. 2 written the way a first
CasADi user would, with `casadi.Opti` (MX), built anew for every solve, IPOPT's default
options, a straight-line initial guess and no warm start. Same constraints (the
touchdown brake bound included), same transcription (N intervals, exact triple-integrator
steps), so the same optimum.
"""
from __future__ import annotations

import math
import time

import casadi as ca
import numpy as np

from coop_landing.config import PlannerConfig, PlatformConfig
from coop_landing.planning.terminal import TerminalProblem


def solve_naive(problem: TerminalProblem, planner: PlannerConfig,
                platform: PlatformConfig) -> dict:
    """Build and solve once. Returns t_f [s], success, build_s and solve_s [s]."""
    started = time.perf_counter()
    n, g = planner.n_intervals, planner.gravity_m_s2
    opti = ca.Opti()
    T = opti.variable()
    X = opti.variable(6, n + 1)
    U = opti.variable(2, n)
    dt = T / n
    cost = planner.w_T * T
    for k in range(n):
        p, v, a, j = X[0:2, k], X[2:4, k], X[4:6, k], U[:, k]
        opti.subject_to(X[0:2, k + 1] == p + v * dt + a * dt**2 / 2 + j * dt**3 / 6)
        opti.subject_to(X[2:4, k + 1] == v + a * dt + j * dt**2 / 2)
        opti.subject_to(X[4:6, k + 1] == a + j * dt)
        a1 = X[4:6, k + 1]
        cost += dt * (planner.w_a * ca.sum1(a * a + a * a1 + a1 * a1) / 3
                      + planner.w_j * ca.sumsqr(j))
        opti.subject_to(ca.sumsqr(X[2:4, k + 1]) <= planner.v_max_m_s**2)
        opti.subject_to(ca.sumsqr(X[4:6, k + 1]) <= planner.a_max_m_s2**2)
    opti.subject_to(X[:, 0] == np.asarray(problem.x0, float))
    ax, az = X[4, n], X[5, n]
    phi = ca.atan2(ax, az + g)
    normal = ca.vertcat(ca.sin(phi), ca.cos(phi))
    tp, tv, ta = (np.asarray(x, float) for x in
                  (problem.target_p, problem.target_v, problem.target_a))
    opti.subject_to(X[0:2, n] == tp + tv * T + ta * T**2 / 2
                    + problem.contact_offset_m * normal)
    opti.subject_to(X[2:4, n] == tv + ta * T - planner.touchdown_speed_m_s * normal)
    tan_max = math.tan(platform.tilt_max_rad)
    opti.subject_to(az + g >= 0)
    opti.subject_to(ax <= tan_max * (az + g))
    opti.subject_to(-ax <= tan_max * (az + g))
    omega, tau = platform.tilt_rate_max_rad_s, platform.actuation_delay_s
    opti.subject_to((phi - problem.deck_pitch_rad) / omega + tau <= T)
    opti.subject_to((problem.deck_pitch_rad - phi) / omega + tau <= T)
    opti.subject_to(opti.bounded(planner.t_f_min_s, T, planner.t_f_max_s))
    if math.isfinite(problem.window_s):
        opti.subject_to(problem.window_s >= T)
    brake = ca.dot(X[4:6, n] - ta, normal)
    opti.subject_to(opti.bounded(-planner.touchdown_brake_max_m_s2, brake,
                                 planner.touchdown_brake_max_m_s2))
    opti.minimize(cost)
    dist = float(np.linalg.norm(tp - np.asarray(problem.x0[:2], float)))
    T0 = max(dist / max(planner.v_max_m_s - abs(float(tv[0])), 0.5), planner.t_f_min_s)
    opti.set_initial(T, T0)
    s = np.linspace(0, 1, n + 1)
    x0 = np.asarray(problem.x0, float)
    opti.set_initial(X[0, :], x0[0] + s * (tp[0] + tv[0] * T0 - x0[0]))
    opti.set_initial(X[1, :], x0[1] + s * (tp[1] - x0[1]))
    opti.solver("ipopt", {"print_time": False}, {"print_level": 0, "sb": "yes",
                                                 "max_iter": planner.solver_max_iter})
    built = time.perf_counter()
    try:
        sol = opti.solve()
        t_f, success = float(sol.value(T)), True
    except RuntimeError:
        t_f, success = float(opti.debug.value(T)), False
    done = time.perf_counter()
    return {"t_f": t_f, "success": success, "build_s": built - started,
            "solve_s": done - built}
