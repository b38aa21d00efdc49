"""Stage one: the terminal-state optimal control problem of Eq. 2 (CasADi + IPOPT).

The quadrotor is modelled in the platform's vertical plane of travel: x along the
platform's heading, z up (both [m], origin wherever the caller puts it, usually the drone's
start). State X = [p_x, p_z, v_x, v_z, a_x, a_z], input U = [j_x, j_z] (Eq. 2b, a triple
integrator). The problem is

    min_{U, T_f}  int_0^T_f w_a |a|^2 + w_j |j|^2 dt + w_T T_f                       (2a)
    X(0) = X_0                                                                     (2c)
    p(T_f) = p_target(T_f)   (the platform's *predicted* touchdown point)           (2d)
    v(T_f) = v_platform + s_td * (-n(phi_opt))   (touchdown speed along the normal)  (2e)
    |v|^2 <= v_max^2, |a|^2 <= a_max^2                         at every node        (2f, 2g)
    |a_x(T_f) / (a_z(T_f) + g)| <= tan(phi_max)                                      (2h)
    T_f >= |phi_opt - phi_deck| / omega_plat + tau_delay                             (2i)
    T_f <= T_window                            (optional landing window, not in the paper)
    |(a(T_f) - a_platform) . n(phi_opt)| <= b_max   (touchdown brake, not in the paper)

with phi_opt = atan2(a_x(T_f), a_z(T_f) + g), the pitch (FLU, positive = nose down, i.e.
thrust tilted forward) the quadrotor has at touchdown and the deck tilts to; the deck normal
at that tilt is n = (sin phi, cos phi). With phi_deck = 0 (level deck at the start), (2i) is
the paper's constraint; replanning passes the deck's current pitch.

The touchdown brake bound (`planner.touchdown_brake_max_m_s2`) limits the relative
acceleration along the deck normal at touchdown. Without it the minimum-time solution lands
while braking at a_max along the normal (|a| = a_max, mostly upward), closing at ~0.6 m/s
0.1 s before its 0.15 m/s touchdown: gear contact a few cm early (estimate error, the aim
below the deck) then meets the deck at 0.4-0.6 m/s. With the bound the closing speed near
the deck stays close to the planned touchdown speed; the drone still decelerates along the
deck, which is what tilts it (phi_opt is set by the tangential acceleration).

Transcription: N intervals of length T_f / N, piecewise-constant jerk, the triple integrator
integrated exactly over each interval (multiple shooting). The acceleration is linear on
each interval, so the acceleration cost is integrated exactly and |a| <= a_max at the nodes
implies it in between; the speed is quadratic in between and is bounded at the nodes only.

The NLP is built once per solver instance; every solve passes the scenario as parameters
and can warm-start from the previous solution (primal and dual).
"""
from __future__ import annotations

import dataclasses
import enum
import math
import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from coop_landing.config import PlannerConfig, PlatformConfig
from coop_landing.planning.primitives import coefficients_free_acceleration
from coop_landing.planning.rti import RtiSolver, condensed_multipliers
from coop_landing.planning.terminal_constraints import (  # noqa: F401 (re-exported)
    N_INPUT,
    N_PARAM,
    N_STATE,
    TERMINAL_GROUPS,
    terminal_bounds,
    terminal_expressions,
)

NO_WINDOW = math.inf
# A solution whose smallest constraint margin is below -MARGIN_TOL is not taken.
MARGIN_TOL = 1e-5


class TerminalStatus(enum.Enum):
    """Outcome of one stage-one solve."""

    OK = "ok"
    INFEASIBLE = "infeasible"
    WINDOW_MISSED = "window_missed"
    SOLVER_FAILED = "solver_failed"
    INVALID_INPUT = "invalid_input"


@dataclass(frozen=True)
class TerminalProblem:
    """One instance of Eq. 2, in the plane of travel (x forward, z up).

    x0: [p_x, p_z, v_x, v_z, a_x, a_z] of the quadrotor now [m, m/s, m/s**2].
    target_p, target_v, target_a: touchdown point of the deck now, and its velocity and
        acceleration [m, m/s, m/s**2]; its prediction is p + v t + a t**2 / 2.
    deck_pitch_rad: the deck's pitch now [rad] (0 = level) for (2i).
    window_s: latest touchdown time from now [s], or inf for no landing window.
    contact_offset_m: height of the quadrotor's reference point above its gear [m]; at
        touchdown the reference point is there along the deck normal n(phi_opt).
    """

    x0: np.ndarray
    target_p: np.ndarray
    target_v: np.ndarray
    target_a: np.ndarray = field(default_factory=lambda: np.zeros(2))
    deck_pitch_rad: float = 0.0
    window_s: float = NO_WINDOW
    contact_offset_m: float = 0.0

    def check(self) -> str | None:
        """None if every field is finite and well-shaped, else what is wrong."""
        for name, size in (("x0", 6), ("target_p", 2), ("target_v", 2), ("target_a", 2)):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (size,):
                return f"{name} has shape {value.shape}, expected ({size},)"
            if not np.all(np.isfinite(value)):
                return f"{name} is not finite: {value.tolist()}"
        if not math.isfinite(self.deck_pitch_rad):
            return f"deck_pitch_rad is not finite: {self.deck_pitch_rad}"
        if not math.isfinite(self.contact_offset_m) or self.contact_offset_m < 0.0:
            return f"contact_offset_m must be finite and >= 0, got {self.contact_offset_m}"
        if math.isnan(self.window_s) or self.window_s <= 0.0:
            return f"window_s must be positive or inf, got {self.window_s}"
        return None


@dataclass(frozen=True)
class TerminalSolution:
    """Result of stage one. On any status but OK, only status, reason and timing are
    meaningful; the arrays are then empty and t_f / phi_opt are NaN-free zeros."""

    status: TerminalStatus
    reason: str
    t_f: float = 0.0                                      # [s]
    a_opt: np.ndarray = field(default_factory=lambda: np.zeros(2))   # [m/s**2] (x, z)
    phi_opt: float = 0.0                                  # [rad] FLU pitch at touchdown
    times: np.ndarray = field(default_factory=lambda: np.zeros(0))   # [s] node times
    states: np.ndarray = field(default_factory=lambda: np.zeros((0, N_STATE)))
    jerks: np.ndarray = field(default_factory=lambda: np.zeros((0, N_INPUT)))
    margins: dict = field(default_factory=dict)           # smallest margin per constraint
    iterations: int = 0
    solve_time_s: float = 0.0
    cost: float = 0.0
    method: str = "ipopt"                                 # "rti" or "ipopt"
    fallback_reason: str = ""                             # why the RTI was not taken

    @property
    def ok(self) -> bool:
        return self.status is TerminalStatus.OK


def step_function() -> ca.Function:
    """Exact discrete triple integrator: (X, U, dt) -> X after dt of constant jerk U."""
    x = ca.SX.sym("x", N_STATE)
    u = ca.SX.sym("u", N_INPUT)
    dt = ca.SX.sym("dt")
    p, v, a = x[0:2], x[2:4], x[4:6]
    p_next = p + v * dt + a * dt**2 / 2 + u * dt**3 / 6
    v_next = v + a * dt + u * dt**2 / 2
    a_next = a + u * dt
    return ca.Function("triple_integrator_step", [x, u, dt],
                       [ca.vertcat(p_next, v_next, a_next)], ["x", "u", "dt"], ["x_next"])


def step_numpy(states: np.ndarray, jerks: np.ndarray, dt: float) -> np.ndarray:
    """`step_function` over many nodes at once: rows of states (n, 6) and jerks (n, 2)."""
    p, v, a = states[:, 0:2], states[:, 2:4], states[:, 4:6]
    return np.hstack([p + v * dt + a * dt**2 / 2 + jerks * dt**3 / 6,
                      v + a * dt + jerks * dt**2 / 2,
                      a + jerks * dt])


class TerminalStateSolver:
    """Eq. 2 built once; `solve(problem)` re-solves it with new parameters.

    time_optimal=True builds the same constraints with w_a = w_j = 0 and w_T = 1: its T_f
    is the physical lower bound that landing times are reported against.
    """

    def __init__(self, planner: PlannerConfig, platform: PlatformConfig,
                 time_optimal: bool = False) -> None:
        self.cfg = planner
        self.platform = platform
        self.time_optimal = time_optimal
        self.n = planner.n_intervals
        self._last: dict | None = None
        self._build()
        # Warm replans by real-time iteration (rti.py), IPOPT behind it; the time-optimal
        # bound is always solved cold, by IPOPT.
        self._rti = (RtiSolver(planner, platform)
                     if planner.rti_enabled and not time_optimal else None)
        self._weights = (0.0, 0.0, 1.0) if time_optimal else (planner.w_a, planner.w_j,
                                                              planner.w_T)

    # -- construction -------------------------------------------------------------------
    def _build(self) -> None:
        cfg, n = self.cfg, self.n
        w_a, w_j, w_T = (0.0, 0.0, 1.0) if self.time_optimal else (cfg.w_a, cfg.w_j, cfg.w_T)
        step = step_function()

        T = ca.SX.sym("T_f")
        X = ca.SX.sym("X", N_STATE, n)      # nodes 1..N; node 0 is the parameter x0
        U = ca.SX.sym("U", N_INPUT, n)
        P = ca.SX.sym("P", N_PARAM)
        x0 = P[0:6]
        dt = T / n

        g_dyn, g_vel, g_acc = [], [], []
        cost = w_T * T
        prev = x0
        for k in range(n):
            xk = X[:, k]
            g_dyn.append(xk - step(prev, U[:, k], dt))
            a0, a1 = prev[4:6], xk[4:6]
            cost += dt * (w_a * ca.sum1(a0 * a0 + a0 * a1 + a1 * a1) / 3
                          + w_j * ca.sumsqr(U[:, k]))
            g_vel.append(ca.sumsqr(xk[2:4]))
            g_acc.append(ca.sumsqr(xk[4:6]))
            prev = xk

        xf = X[:, n - 1]
        term = terminal_expressions(T, xf, P, cfg, self.platform)
        self._groups = {}   # name -> (start, stop) in the constraint vector
        parts, lbg, ubg = [], [], []

        def add(name, expr, lo, hi):
            start = sum(int(p.numel()) for p in parts)
            parts.append(expr)
            self._groups[name] = (start, start + int(expr.numel()))
            lbg.append(np.full(int(expr.numel()), lo))
            ubg.append(np.full(int(expr.numel()), hi))

        add("dynamics", ca.vertcat(*g_dyn), 0.0, 0.0)
        add("terminal_position", term["terminal_position"], 0.0, 0.0)
        add("terminal_velocity", term["terminal_velocity"], 0.0, 0.0)
        add("speed", ca.vertcat(*g_vel), -ca.inf, cfg.v_max_m_s**2)
        add("acceleration", ca.vertcat(*g_acc), -ca.inf, cfg.a_max_m_s2**2)
        for name in TERMINAL_GROUPS[2:]:
            lo, hi = terminal_bounds(cfg)[name]
            add(name, term[name], lo, hi)

        w = ca.vertcat(T, ca.vec(X), ca.vec(U))
        self._nw = int(w.numel())
        self._lbg = np.concatenate(lbg)
        self._ubg = np.concatenate(ubg)
        self._lbw = np.full(self._nw, -np.inf)
        self._ubw = np.full(self._nw, np.inf)
        self._lbw[0], self._ubw[0] = cfg.t_f_min_s, cfg.t_f_max_s
        self._first_u = 1 + N_STATE * n
        nlp = {"x": w, "p": P, "f": cost, "g": ca.vertcat(*parts)}
        opts = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": cfg.solver_max_iter,
            "ipopt.tol": cfg.solver_tol,
            "ipopt.acceptable_tol": 1e-6,
            "ipopt.constr_viol_tol": 1e-8,
            "ipopt.mu_strategy": "adaptive",
        }
        self._solver = ca.nlpsol("eq2_terminal_state", "ipopt", nlp, opts)
        self._warm_opts = dict(opts, **{"ipopt.warm_start_init_point": "yes",
                                        "ipopt.warm_start_bound_push": 1e-9,
                                        "ipopt.warm_start_mult_bound_push": 1e-9,
                                        "ipopt.mu_init": 1e-4})
        self._warm_solver = ca.nlpsol("eq2_terminal_state_warm", "ipopt", nlp,
                                      self._warm_opts)

    # -- solving ------------------------------------------------------------------------
    def _unpack(self, w: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        n = self.n
        T = float(w[0])
        X = w[1:1 + N_STATE * n].reshape(n, N_STATE)
        U = w[1 + N_STATE * n:].reshape(n, N_INPUT)
        return T, X, U

    def _initial_guess(self, problem: TerminalProblem) -> np.ndarray:
        """Cold-start guess: T from the gap and the limits, then the closed-form min-jerk
        primitive (free end acceleration) to the predicted target, sampled at the nodes,
        so that the guess satisfies the dynamics and the end conditions."""
        cfg = self.cfg
        x0 = np.asarray(problem.x0, float)
        tp, tv, ta = (np.asarray(v, float) for v in
                      (problem.target_p, problem.target_v, problem.target_a))
        dist = float(np.linalg.norm(tp - x0[:2]))
        closing = max(cfg.v_max_m_s - abs(float(tv[0])), 0.5)
        T = max(2.0 * math.sqrt(dist / cfg.a_max_m_s2), dist / closing, cfg.t_f_min_s)
        T = min(T, 0.9 * cfg.t_f_max_s, 0.95 * problem.window_s)
        p_end = tp + tv * T + ta * T**2 / 2 + np.array([0.0, problem.contact_offset_m])
        v_end = tv + ta * T - np.array([0.0, cfg.touchdown_speed_m_s])
        alpha, beta, gamma = coefficients_free_acceleration(
            p_end - x0[:2] - x0[2:4] * T - x0[4:6] * T**2 / 2,
            v_end - x0[2:4] - x0[4:6] * T, T)
        t = np.linspace(0.0, T, self.n + 1)[1:, None]
        p0, v0, a0 = x0[0:2], x0[2:4], x0[4:6]
        X = np.hstack([
            p0 + v0 * t + a0 * t**2 / 2 + gamma * t**3 / 6 + beta * t**4 / 24
            + alpha * t**5 / 120,
            v0 + a0 * t + gamma * t**2 / 2 + beta * t**3 / 6 + alpha * t**4 / 24,
            a0 + gamma * t + beta * t**2 / 2 + alpha * t**3 / 6])
        t_mid = (np.arange(self.n)[:, None] + 0.5) * T / self.n
        U = gamma + beta * t_mid + alpha * t_mid**2 / 2
        return np.concatenate([[T], X.ravel(), U.ravel()])

    def _shifted_guess(self, problem: TerminalProblem, elapsed_s: float) -> np.ndarray:
        """Previous solution resampled on the remaining horizon (receding start)."""
        last = self._last
        T_prev, X_prev, U_prev = self._unpack(last["w"])
        T = min(max(T_prev - elapsed_s, self.cfg.t_f_min_s), 0.95 * problem.window_s)
        t_prev = np.linspace(0.0, T_prev, self.n + 1)
        full = np.vstack([last["x0"], X_prev])
        t_new = elapsed_s + np.linspace(0.0, T, self.n + 1)[1:]
        X = np.column_stack([np.interp(t_new, t_prev, full[:, i]) for i in range(N_STATE)])
        t_mid = t_prev[:-1] + 0.5 * T_prev / self.n
        t_new_mid = elapsed_s + (np.arange(self.n) + 0.5) * T / self.n
        U = np.column_stack([np.interp(t_new_mid, t_mid, U_prev[:, i])
                             for i in range(N_INPUT)])
        return np.concatenate([[T], X.ravel(), U.ravel()])

    def _hold_bounds(self, T_guess: float) -> tuple[np.ndarray, np.ndarray]:
        """Variable bounds with zero jerk over the intervals covering the last
        `terminal_hold_s` before touchdown (beyond Eq. 2: the touchdown attitude is reached
        early and held while the attitude loop settles). The count of intervals follows the
        expected T_f, so the hold keeps its length as replanning shortens the horizon; at
        most half the intervals."""
        m = self._hold_count(T_guess)
        if m == 0:
            return self._lbw, self._ubw
        lbw, ubw = self._lbw.copy(), self._ubw.copy()
        first = self._first_u + N_INPUT * (self.n - m)
        lbw[first:] = 0.0
        ubw[first:] = 0.0
        return lbw, ubw

    def _hold_count(self, T_guess: float) -> int:
        """Intervals of the terminal hold for an expected T_f of T_guess [s]."""
        hold = self.cfg.terminal_hold_s
        if hold <= 0.0:
            return 0
        return min(math.ceil(hold / max(T_guess / self.n, 1e-6)), self.n // 2)

    def parameters(self, problem: TerminalProblem) -> np.ndarray:
        window = problem.window_s if math.isfinite(problem.window_s) else 1e3 * self.cfg.t_f_max_s
        return np.concatenate([
            np.asarray(problem.x0, float), np.asarray(problem.target_p, float),
            np.asarray(problem.target_v, float), np.asarray(problem.target_a, float),
            [self.cfg.touchdown_speed_m_s, problem.deck_pitch_rad, window,
             problem.contact_offset_m]])

    def solve(self, problem: TerminalProblem, warm_start: bool = True,
              elapsed_s: float = 0.0, use_rti: bool = True) -> TerminalSolution:
        """Solve Eq. 2 for `problem`.

        warm_start: start from the previous solution of this instance (resampled
            `elapsed_s` [s] later along it) with its multipliers; a cold start otherwise.
        use_rti: warm solves try the real-time iteration first (if configured); False:
            IPOPT only (the reference the benchmark compares against).
        Never raises on bad numbers: the status says what went wrong.
        """
        started = time.perf_counter()
        problem_error = problem.check()
        if problem_error is not None:
            return TerminalSolution(TerminalStatus.INVALID_INPUT, problem_error)
        params = self.parameters(problem)
        use_warm = warm_start and self._last is not None
        fallback = ""
        if use_warm:
            guess = self._shifted_guess(problem, elapsed_s)
            if self._rti is not None and use_rti:
                solution = self._solve_rti(problem, params, guess, elapsed_s, started)
                if solution.ok:
                    return solution
                fallback = solution.reason
            solver = self._warm_solver
            lam_g, lam_x = self._ipopt_multipliers()
            args = {"lam_g0": lam_g, "lam_x0": lam_x}
        else:
            guess, solver, args = self._initial_guess(problem), self._solver, {}
        lbw, ubw = self._hold_bounds(float(guess[0]))
        result = solver(x0=guess, p=params, lbx=lbw, ubx=ubw, lbg=self._lbg, ubg=self._ubg,
                        **args)
        stats = solver.stats()
        if use_warm and not stats["success"]:
            # A warm start that fails is retried cold before giving up.
            solver = self._solver
            guess = self._initial_guess(problem)
            lbw, ubw = self._hold_bounds(float(guess[0]))
            result = solver(x0=guess, p=params, lbx=lbw, ubx=ubw, lbg=self._lbg,
                            ubg=self._ubg)
            stats = solver.stats()
        elapsed = time.perf_counter() - started
        w = np.asarray(result["x"]).ravel()
        solution = self._interpret(problem, params, w, result, stats, elapsed)
        return dataclasses.replace(solution, fallback_reason=fallback)

    def _solve_rti(self, problem, params, guess, elapsed_s, started) -> TerminalSolution:
        """A few SQP steps from the shifted previous solution (rti.py); status
        SOLVER_FAILED with the reason when they do not reach a KKT point."""
        cfg = self.cfg
        T_guess, _, U_guess = self._unpack(guess)
        nf = self.n - self._hold_count(T_guess)
        result = self._rti.solve(params, T_guess, U_guess,
                                 self._shifted_multipliers(T_guess, elapsed_s), nf,
                                 self._weights, cfg.rti_max_sqp_steps,
                                 cfg.rti_max_qp_iterations, cfg.rti_stationarity_tol,
                                 cfg.rti_violation_tol)
        if not result.converged:
            return TerminalSolution(TerminalStatus.SOLVER_FAILED, f"rti: {result.reason}",
                                    iterations=result.sqp_steps,
                                    solve_time_s=time.perf_counter() - started)
        T, states, U = result.t_f, result.states, result.jerks
        margins = self.margins(problem, T, states, U)
        if min(margins.values()) < -MARGIN_TOL:
            worst = min(margins, key=margins.get)
            return TerminalSolution(TerminalStatus.SOLVER_FAILED,
                                    f"rti: {worst} violated by {-margins[worst]:.3g}",
                                    iterations=result.sqp_steps,
                                    solve_time_s=time.perf_counter() - started)
        self._last = {"w": np.concatenate([[T], states[1:].ravel(), U.ravel()]),
                      "x0": states[0].copy(), "lam": result.lam,
                      "rti": (result, params, nf), "lam_g": None, "lam_x": None}
        return self._solution(T, states, U, margins, result.sqp_steps,
                              time.perf_counter() - started, result.cost, "rti")

    def _ipopt_multipliers(self) -> tuple[np.ndarray, np.ndarray]:
        """IPOPT's (lam_g, lam_x) at the last solution; after an RTI solve they are
        recovered (rti.py's adjoint) on first use."""
        last = self._last
        if last["lam_g"] is None:
            result, params, nf = last["rti"]
            last["lam_g"], last["lam_x"] = self._rti.ipopt_multipliers(
                result, params, nf, self._weights, self._groups, self._lbg.size)
        return last["lam_g"], last["lam_x"]

    def _shifted_multipliers(self, T_new: float, elapsed_s: float) -> np.ndarray:
        """The last condensed multipliers (rti.GROUPS order) for the new horizon: those of
        the per-node constraints from the old node nearest in time."""
        last = self._last
        lam = last.get("lam")
        if lam is None:
            lam_g, lam_x = self._ipopt_multipliers()
            lam = condensed_multipliers(lam_g, float(lam_x[0]), self._groups, self.n)
        lam = lam.copy()
        n = self.n
        T_prev = float(last["w"][0])
        k = np.arange(1, n + 1)
        old = np.clip(np.rint((elapsed_s + k * T_new / n) / (T_prev / n)).astype(int), 1, n)
        first = len(lam) - 1 - 2 * n
        for start in (first, first + n):
            lam[start:start + n] = lam[start + old - 1]
        return lam

    def _interpret(self, problem, params, w, result, stats, elapsed) -> TerminalSolution:
        iterations = int(stats.get("iter_count", 0))
        status_text = str(stats.get("return_status", "unknown"))
        if not np.all(np.isfinite(w)):
            return TerminalSolution(TerminalStatus.SOLVER_FAILED,
                                    f"IPOPT returned non-finite values ({status_text})",
                                    iterations=iterations, solve_time_s=elapsed)
        T, X, U = self._unpack(w)
        states = np.vstack([np.asarray(problem.x0, float), X])
        margins = self.margins(problem, T, states, U, np.asarray(result["g"]).ravel())
        feasible = min(margins.values()) >= -MARGIN_TOL
        if not stats["success"] or not feasible:
            if status_text == "Infeasible_Problem_Detected" or not feasible:
                status, reason = self._classify_infeasible(problem, margins, status_text)
            else:
                status = TerminalStatus.SOLVER_FAILED
                reason = f"IPOPT: {status_text} after {iterations} iterations"
            return TerminalSolution(status, reason, iterations=iterations,
                                    solve_time_s=elapsed, margins=margins)
        self._last = {"w": w, "x0": np.asarray(problem.x0, float), "lam": None,
                      "lam_g": np.asarray(result["lam_g"]).ravel(),
                      "lam_x": np.asarray(result["lam_x"]).ravel()}
        return self._solution(T, states, U, margins, iterations, elapsed, float(result["f"]),
                              "ipopt")

    def _solution(self, T, states, U, margins, iterations, elapsed, cost,
                  method) -> TerminalSolution:
        """An OK solution from the nodes (N + 1, 6) and jerks (N, 2) of either solver."""
        a_opt = states[-1, 4:6].copy()
        return TerminalSolution(
            TerminalStatus.OK, "ok", t_f=T, a_opt=a_opt,
            phi_opt=math.atan2(a_opt[0], a_opt[1] + self.cfg.gravity_m_s2),
            times=np.linspace(0.0, T, self.n + 1), states=states, jerks=U.copy(),
            margins=margins, iterations=iterations, solve_time_s=elapsed, cost=cost,
            method=method)

    def _classify_infeasible(self, problem, margins, status_text):
        """Name the cause. With a landing window, the same problem is solved once more
        without it: if that succeeds with a touchdown after the window's end, the window
        is what made it infeasible; if its touchdown fits the window, the windowed problem
        was feasible and the solver failed on it (a platform nearly standing has a window
        of minutes, which never binds)."""
        worst = min(margins, key=margins.get)
        if math.isfinite(problem.window_s):
            free = dataclasses.replace(problem, window_s=NO_WINDOW)
            guess = self._initial_guess(free)
            lbw, ubw = self._hold_bounds(float(guess[0]))
            result = self._solver(x0=guess, p=self.parameters(free), lbx=lbw, ubx=ubw,
                                  lbg=self._lbg, ubg=self._ubg)
            if self._solver.stats()["success"]:
                t_free = float(np.asarray(result["x"]).ravel()[0])
                if t_free <= problem.window_s:
                    return (TerminalStatus.SOLVER_FAILED,
                            f"IPOPT: {status_text} with the landing window of "
                            f"{problem.window_s:.3f} s, which T_f = {t_free:.3f} s without "
                            f"it fits")
                return (TerminalStatus.WINDOW_MISSED,
                        f"no feasible touchdown within the landing window of "
                        f"{problem.window_s:.3f} s (without it: T_f = {t_free:.3f} s)")
        return (TerminalStatus.INFEASIBLE,
                f"constraint {worst} violated by {-margins[worst]:.3g} (IPOPT: {status_text})")

    def margins(self, problem: TerminalProblem, T: float, states: np.ndarray,
                jerks: np.ndarray, g_values: np.ndarray | None = None) -> dict[str, float]:
        """Smallest margin of every constraint of Eq. 2 over all nodes (>= 0: satisfied).

        Inequalities in their own units ([m/s], [m/s**2], [rad], [s]); equalities as minus
        the largest residual ([m], [m/s], and [m, m/s, m/s**2] for the dynamics).
        """
        cfg, g = self.cfg, self.cfg.gravity_m_s2
        dyn = float(np.max(np.abs(step_numpy(states[:-1], jerks, T / self.n) - states[1:])))
        speed = np.linalg.norm(states[1:, 2:4], axis=1)
        accel = np.linalg.norm(states[1:, 4:6], axis=1)
        ax, az = states[-1, 4], states[-1, 5]
        phi = math.atan2(ax, az + g)
        normal = np.array([math.sin(phi), math.cos(phi)])
        tp, tv, ta = (np.asarray(v, float) for v in
                      (problem.target_p, problem.target_v, problem.target_a))
        p_goal = tp + tv * T + ta * T**2 / 2 + problem.contact_offset_m * normal
        v_goal = tv + ta * T - cfg.touchdown_speed_m_s * normal
        actuation = (abs(phi - problem.deck_pitch_rad) / self.platform.tilt_rate_max_rad_s
                     + self.platform.actuation_delay_s)
        window = problem.window_s if math.isfinite(problem.window_s) else math.inf
        return {
            "dynamics": -dyn,
            "terminal_position": -float(np.max(np.abs(states[-1, 0:2] - p_goal))),
            "terminal_velocity": -float(np.max(np.abs(states[-1, 2:4] - v_goal))),
            "speed": float(cfg.v_max_m_s - np.max(speed)),
            "acceleration": float(cfg.a_max_m_s2 - np.max(accel)),
            "tilt": float(self.platform.tilt_max_rad - abs(phi)) if az + g > 0 else -1.0,
            "actuation_time": float(T - actuation),
            "window": float(window - T) if math.isfinite(window) else 1e9,
            "touchdown_brake": float(cfg.touchdown_brake_max_m_s2
                                     - abs(float((states[-1, 4:6] - ta) @ normal))),
            "t_f_bounds": float(min(T - cfg.t_f_min_s, cfg.t_f_max_s - T)),
        }
