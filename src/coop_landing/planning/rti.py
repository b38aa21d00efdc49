"""Stage one by real-time iteration: Eq. 2 condensed, re-solved by a few exact SQP steps.

Replanning solves nearly the problem it solved 0.1 s before, so the previous solution,
shifted, is close to the new one and its active set is nearly the new active set. An
interior point method cannot use that (it restarts from the interior every call: 7-8 IPOPT
iterations per replan, each a sparse factorisation). Here each replan takes a few SQP
steps from the shifted previous primal-dual solution, each a small dense QP solved by a
primal-dual active-set method (Hintermueller, Ito and Kunisch 2003) started from the
previous active set; when the steps do not reach a KKT point within the tolerances, the
caller falls back to IPOPT (terminal.py), which stays the reference and the cold path.

Condensing. With piecewise-constant jerk u_j on N intervals of dt = T_f / N (terminal.py's
exact triple integrator), node k = 1..N of each axis is, with m = k - 1 - j,

    a_k = a_0 + dt sum_{j<k} u_j
    v_k = v_0 + a_0 k dt + dt^2 sum_{j<k} (1/2 + m) u_j
    p_k = p_0 + v_0 k dt + a_0 (k dt)^2 / 2 + dt^3 sum_{j<k} (1/6 + m/2 + m^2/2) u_j

so the variables are z = (T_f, u_x, u_z), the jerks of terminal.py's terminal hold left out
(fixed at zero), and every node quantity is a polynomial in dt with coefficients linear in
u: its first and second derivatives are closed form. The exact Hessian of the Lagrangian is
then J' W J (W the Hessian of each constraint or cost term in the node quantities it reads)
plus the curvature of the node quantities themselves, sum_i dL/dq_i d2q_i/dz2, which only
has T-T and T-u entries. The terminal constraints (terminal.py's `terminal_expressions`,
the same expressions IPOPT sees) are differentiated by CasADi in their 7 arguments
(T_f and the terminal state).

Multipliers follow CasADi's convention (L = f + lam' g; lam > 0 at an active upper bound,
< 0 at an active lower bound), so they map one to one onto IPOPT's, and the dynamics
multipliers IPOPT needs for its own warm start are recovered by the adjoint recursion.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from coop_landing.config import PlannerConfig, PlatformConfig
from coop_landing.planning.terminal_constraints import (
    N_PARAM,
    N_STATE,
    TERMINAL_GROUPS,
    terminal_bounds,
    terminal_expressions,
)

# Constraint groups in the order of the condensed constraint vector; "t_f" is the bound
# t_f_min <= T_f <= t_f_max (a variable bound in IPOPT's problem).
GROUPS = TERMINAL_GROUPS + ("speed", "acceleration", "t_f")
N_TERMINAL = 11
# A warm multiplier below this (relative to the largest) starts its constraint inactive.
ACTIVE_MULTIPLIER = 1e-7


def group_sizes(n: int) -> tuple[int, ...]:
    """Rows of each of GROUPS for N = n intervals."""
    return (2, 2, 3, 2, 1, 1, n, n, 1)


def condensed_multipliers(lam_g: np.ndarray, lam_x_t: float, groups: dict,
                          n: int) -> np.ndarray:
    """IPOPT's multipliers (terminal.py's constraint groups, and T_f's bound) in GROUPS
    order."""
    parts = [lam_g[groups[name][0]:groups[name][1]] for name in GROUPS[:-1]]
    return np.concatenate(parts + [[lam_x_t]])


@dataclass(frozen=True)
class RtiResult:
    """Outcome of one real-time-iteration solve.

    converged: a KKT point within the tolerances was reached (else the caller falls back).
    z: (T_f, u_x free, u_z free); jerks: (N, 2) with the held ones zero; states: (N + 1, 6)
    including node 0; lam: condensed multipliers (GROUPS order); sqp_steps, qp_iterations:
    work done; violation [constraint units], stationarity: at the returned point.
    """

    converged: bool
    reason: str
    t_f: float
    jerks: np.ndarray
    states: np.ndarray
    lam: np.ndarray
    cost: float
    sqp_steps: int
    qp_iterations: int
    violation: float
    stationarity: float


class RtiSolver:
    """The condensed Eq. 2 of one TerminalStateSolver (same configuration, same N)."""

    def __init__(self, planner: PlannerConfig, platform: PlatformConfig) -> None:
        self.cfg = planner
        self.n = n = planner.n_intervals
        k = np.arange(1, n + 1, dtype=float)[:, None]
        j = np.arange(n, dtype=float)[None, :]
        m = k - 1.0 - j
        below = m >= 0.0
        self._k = k.ravel()
        self._L1 = np.where(below, 1.0, 0.0)
        self._L2 = np.where(below, 0.5 + m, 0.0)
        self._L3 = np.where(below, 1.0 / 6.0 + m / 2.0 + m * m / 2.0, 0.0)
        # The acceleration cost sum_k (a_k^2 + a_k a_{k+1} + a_{k+1}^2) = A' K A over the
        # nodes 0..N (terminal.py integrates it exactly on each interval).
        K = (np.diag(np.full(n + 1, 2.0)) + np.diag(np.full(n, 0.5), 1)
             + np.diag(np.full(n, 0.5), -1))
        K[0, 0] = K[n, n] = 1.0
        self._K = K
        bounds = terminal_bounds(planner)
        lo, hi = [], []
        for name, size in zip(TERMINAL_GROUPS, group_sizes(n), strict=False):
            lo += [bounds[name][0]] * size
            hi += [bounds[name][1]] * size
        lo += [-math.inf] * n + [-math.inf] * n + [planner.t_f_min_s]
        hi += [planner.v_max_m_s**2] * n + [planner.a_max_m_s2**2] * n + [planner.t_f_max_s]
        self.lo, self.hi = np.array(lo), np.array(hi)
        self.equality = self.lo == self.hi
        # Terminal block: (T_f, xf) -> values, Jacobian, Hessian of lam' h.
        y = ca.SX.sym("y", 1 + N_STATE)
        P = ca.SX.sym("P", N_PARAM)
        lam = ca.SX.sym("lam", N_TERMINAL)
        term = terminal_expressions(y[0], y[1:], P, planner, platform)
        h = ca.vertcat(*(term[name] for name in TERMINAL_GROUPS))
        hess, grad = ca.hessian(ca.dot(lam, h), y)
        self._terminal = ca.Function("eq2_terminal_block", [y, P, lam],
                                     [h, ca.jacobian(h, y), hess, grad])

    # -- the condensed problem ----------------------------------------------------------
    def _nodes(self, z: np.ndarray, x0: np.ndarray, nf: int) -> dict:
        """Node quantities of both axes and their Jacobians in z (N x nz each)."""
        n, k = self.n, self._k
        T = z[0]
        dt = T / n
        nz = 1 + 2 * nf
        out = {}
        for c in range(2):
            u = z[1 + c * nf:1 + (c + 1) * nf]
            L1, L2, L3 = self._L1[:, :nf], self._L2[:, :nf], self._L3[:, :nf]
            p0, v0, a0 = x0[c], x0[2 + c], x0[4 + c]
            L1u, L2u, L3u = L1 @ u, L2 @ u, L3 @ u
            cols = slice(1 + c * nf, 1 + (c + 1) * nf)
            Ja, Jv, Jp = (np.zeros((n, nz)) for _ in range(3))
            Ja[:, 0] = L1u / n
            Jv[:, 0] = (a0 * k + 2.0 * dt * L2u) / n
            Jp[:, 0] = (v0 * k + a0 * k * k * dt + 3.0 * dt * dt * L3u) / n
            Ja[:, cols], Jv[:, cols], Jp[:, cols] = dt * L1, dt * dt * L2, dt**3 * L3
            out[c] = {
                "u": u, "cols": cols, "L": (L1, L2, L3), "Lu": (L1u, L2u, L3u),
                "a": a0 + dt * L1u, "v": v0 + a0 * k * dt + dt * dt * L2u,
                "p": p0 + v0 * k * dt + a0 * (k * dt) ** 2 / 2 + dt**3 * L3u,
                "Ja": Ja, "Jv": Jv, "Jp": Jp, "a0": a0}
        return out

    def _curvature(self, H: np.ndarray, axis: dict, mu: dict, T: float) -> None:
        """H += sum_k mu_q,k d2q_k/dz2 over the node quantities q = a, v, p of one axis
        (weights mu[q], length N; only T-T and T-u entries are nonzero)."""
        n, k = self.n, self._k
        dt = T / n
        L1, L2, L3 = axis["L"]
        _, L2u, L3u = axis["Lu"]
        mu_a, mu_v, mu_p = mu["a"], mu["v"], mu["p"]
        tt = (2.0 * (mu_v @ L2u) + mu_p @ (axis["a0"] * k * k + 6.0 * dt * L3u)) / n**2
        tu = (mu_a @ L1 + 2.0 * dt * (mu_v @ L2) + 3.0 * dt * dt * (mu_p @ L3)) / n
        cols = axis["cols"]
        H[0, 0] += tt
        H[0, cols] += tu
        H[cols, 0] += tu

    def evaluate(self, z: np.ndarray, params: np.ndarray, nf: int, weights,
                 lam: np.ndarray) -> dict:
        """Cost, constraints and first derivatives at z (GROUPS order), and the terminal
        block's second derivatives for the multipliers lam."""
        n = self.n
        w_a, w_j, w_T = weights
        T = z[0]
        x0 = params[0:6]
        nodes = self._nodes(z, x0, nf)
        nz = 1 + 2 * nf
        c_a = w_a / (3.0 * n)
        F, gradF, KA = 0.0, np.zeros(nz), {}
        for c in range(2):
            A = np.concatenate([[nodes[c]["a0"]], nodes[c]["a"]])
            KA[c] = (self._K @ A)
            F += A @ KA[c]
            gradF += 2.0 * nodes[c]["Ja"].T @ KA[c][1:]
        uu = sum(nodes[c]["u"] @ nodes[c]["u"] for c in range(2))
        f = w_T * T + c_a * T * F + w_j * T / n * uu
        grad = c_a * T * gradF
        grad[0] += w_T + c_a * F + w_j * uu / n
        for c in range(2):
            grad[nodes[c]["cols"]] += 2.0 * w_j * T / n * nodes[c]["u"]
        y = np.array([T, nodes[0]["p"][-1], nodes[1]["p"][-1], nodes[0]["v"][-1],
                      nodes[1]["v"][-1], nodes[0]["a"][-1], nodes[1]["a"][-1]])
        Jy = np.vstack([np.eye(1, nz, 0), nodes[0]["Jp"][-1], nodes[1]["Jp"][-1],
                        nodes[0]["Jv"][-1], nodes[1]["Jv"][-1], nodes[0]["Ja"][-1],
                        nodes[1]["Ja"][-1]])
        h, Jh, Hy, gy = (np.asarray(v) for v in self._terminal(y, params, lam[:N_TERMINAL]))
        speed = nodes[0]["v"] ** 2 + nodes[1]["v"] ** 2
        accel = nodes[0]["a"] ** 2 + nodes[1]["a"] ** 2
        g = np.concatenate([h.ravel(), speed, accel, [T]])
        G = np.vstack([Jh @ Jy,
                       2.0 * (nodes[0]["v"][:, None] * nodes[0]["Jv"]
                              + nodes[1]["v"][:, None] * nodes[1]["Jv"]),
                       2.0 * (nodes[0]["a"][:, None] * nodes[0]["Ja"]
                              + nodes[1]["a"][:, None] * nodes[1]["Ja"]),
                       np.eye(1, nz, 0)])
        return {"z": z, "params": params, "nf": nf, "weights": weights, "nodes": nodes,
                "KA": KA, "gradF": gradF, "F": F, "y": y, "Jy": Jy, "f": f, "grad": grad,
                "g": g, "G": G, "lam": lam, "Hy": Hy, "gy": gy.ravel()}

    def hessian(self, ev: dict) -> np.ndarray:
        """Exact Hessian of the Lagrangian f + lam' g in z at the point and multipliers of
        `ev`."""
        n, nf = self.n, ev["nf"]
        w_a, w_j, _ = ev["weights"]
        z, nodes, lam = ev["z"], ev["nodes"], ev["lam"]
        T = z[0]
        nz = 1 + 2 * nf
        c_a = w_a / (3.0 * n)
        K11 = self._K[1:, 1:]
        H = np.zeros((nz, nz))
        lam_s = lam[N_TERMINAL:N_TERMINAL + n]
        lam_a = lam[N_TERMINAL + n:N_TERMINAL + 2 * n]
        on_s, on_a = np.flatnonzero(lam_s), np.flatnonzero(lam_a)
        gy = ev["gy"]
        for c in range(2):
            axis = nodes[c]
            cols = axis["cols"]
            Ja = axis["Ja"]
            # Cost: c_a T F(z) + w_j T / n u'u.
            H += (2.0 * c_a * T) * (Ja.T @ K11 @ Ja)
            H[cols, cols] += 2.0 * w_j * T / n * np.eye(nf)
            H[0, cols] += 2.0 * w_j * axis["u"] / n
            H[cols, 0] += 2.0 * w_j * axis["u"] / n
            # Speed and acceleration norms at the nodes where they are active.
            Jv_s, Ja_a = axis["Jv"][on_s], Ja[on_a]
            H += 2.0 * (Jv_s.T @ (lam_s[on_s, None] * Jv_s) + Ja_a.T @ (lam_a[on_a, None] * Ja_a))
            mu = {"a": 2.0 * c_a * T * ev["KA"][c][1:] + 2.0 * lam_a * axis["a"],
                  "v": 2.0 * lam_s * axis["v"], "p": np.zeros(n)}
            # Terminal block: the curvature of the terminal state's quantities.
            mu["p"][-1] += gy[1 + c]
            mu["v"][-1] += gy[3 + c]
            mu["a"][-1] += gy[5 + c]
            self._curvature(H, axis, mu, T)
        H[0, :] += c_a * ev["gradF"]
        H[:, 0] += c_a * ev["gradF"]
        Jy = ev["Jy"]
        H += Jy.T @ ev["Hy"] @ Jy
        return H

    # -- solving ------------------------------------------------------------------------
    def violation(self, g: np.ndarray) -> float:
        return float(np.max(np.maximum(np.maximum(self.lo - g, g - self.hi), 0.0)))

    def _residuals(self, ev: dict) -> tuple[float, float]:
        """(largest constraint violation, |grad L|_inf) at the point of `ev`."""
        return (self.violation(ev["g"]),
                float(np.max(np.abs(ev["grad"] + ev["G"].T @ ev["lam"]))))

    def solve(self, params: np.ndarray, t_guess: float, jerks_guess: np.ndarray,
              lam_guess: np.ndarray, nf: int, weights, max_steps: int, max_qp: int,
              tol: float, violation_tol: float) -> RtiResult:
        """SQP from (t_guess, jerks_guess (N, 2)) and multipliers lam_guess, nf free jerks
        per axis; at most max_steps QP steps of at most max_qp active-set iterations."""
        z = np.concatenate([[t_guess], jerks_guess[:nf, 0], jerks_guess[:nf, 1]])
        lam = np.asarray(lam_guess, float).copy()
        # IPOPT's multipliers of inactive constraints are tiny, not zero.
        significant = np.abs(lam) > ACTIVE_MULTIPLIER * max(1.0, float(np.max(np.abs(lam))))
        active = np.where(self.equality, 2, np.where(significant, np.sign(lam), 0)).astype(int)
        ev = self.evaluate(z, params, nf, weights, lam)
        qp_total, steps = 0, 0
        reason = "no step taken"
        converged = False
        violation, stationarity = self._residuals(ev)
        for steps in range(1, max_steps + 1):
            H = self.hessian(ev)
            step = self._qp(H, ev["grad"], ev["G"], ev["g"], active, max_qp)
            qp_total += step[3]
            if step[0] is None:
                reason = step[4]
                break
            d, lam_step, active = step[0], step[1], step[2]
            if not (self.cfg.t_f_min_s * 0.5 < z[0] + d[0] < 2.0 * self.cfg.t_f_max_s):
                reason = f"step left the T_f range (T_f = {z[0] + d[0]:.3g} s)"
                break
            z, lam = z + d, lam_step
            ev = self.evaluate(z, params, nf, weights, lam)
            violation, stationarity = self._residuals(ev)
            scale = max(1.0, float(np.max(np.abs(lam))))
            if violation <= violation_tol and stationarity <= tol * scale:
                converged, reason = True, "ok"
                break
            reason = (f"not converged after {steps} steps (violation {violation:.2g}, "
                      f"stationarity {stationarity:.2g})")
        jerks = np.zeros((self.n, 2))
        jerks[:nf, 0], jerks[:nf, 1] = z[1:1 + nf], z[1 + nf:]
        nodes = ev["nodes"]
        states = np.vstack([params[0:6], np.column_stack(
            [nodes[0]["p"], nodes[1]["p"], nodes[0]["v"], nodes[1]["v"], nodes[0]["a"],
             nodes[1]["a"]])])
        return RtiResult(converged, reason, float(z[0]), jerks, states, lam, float(ev["f"]),
                         steps, qp_total, violation, stationarity)

    def _qp(self, H, c, G, g, active, max_iter):
        """min 1/2 d'H d + c'd  s.t. lo <= g + G d <= hi by a primal-dual active-set method
        from the working set `active` (2 equality, +1 upper, -1 lower, 0 free).
        Returns (d, lam, active, iterations, reason); d is None on failure."""
        nz = H.shape[0]
        active = active.copy()
        for it in range(1, max_iter + 1):
            idx = np.flatnonzero(active)
            bound = np.where(active[idx] == -1, self.lo[idx], self.hi[idx])
            m = idx.size
            kkt = np.zeros((nz + m, nz + m))
            kkt[:nz, :nz] = H
            kkt[:nz, nz:] = G[idx].T
            kkt[nz:, :nz] = G[idx]
            rhs = np.concatenate([-c, bound - g[idx]])
            try:
                sol = np.linalg.solve(kkt, rhs)
            except np.linalg.LinAlgError:
                return None, None, active, it, "singular KKT matrix in the QP"
            if not np.all(np.isfinite(sol)):
                return None, None, active, it, "non-finite QP step"
            d = sol[:nz]
            lam = np.zeros(g.size)
            lam[idx] = sol[nz:]
            r = g + G @ d
            new = active.copy()
            ineq = active != 2
            new[ineq & (active == 1) & (lam < 0.0)] = 0
            new[ineq & (active == -1) & (lam > 0.0)] = 0
            free = active == 0
            new[free & (r > self.hi + 1e-10)] = 1
            new[free & (r < self.lo - 1e-10)] = -1
            if np.array_equal(new, active):
                return d, lam, active, it, "ok"
            active = new
        return None, None, active, max_iter, f"QP active set not settled in {max_iter} iterations"

    # -- multipliers in IPOPT's layout ------------------------------------------------------
    def ipopt_multipliers(self, result: RtiResult, params: np.ndarray, nf: int, weights,
                          groups: dict, n_g: int) -> tuple[np.ndarray, np.ndarray]:
        """(lam_g, lam_x) of terminal.py's NLP at this solution: the condensed multipliers
        per group, the dynamics ones by the adjoint recursion, and the bound multipliers of
        T_f and of the held jerks."""
        n = self.n
        w_a, w_j, _ = weights
        z = np.concatenate([[result.t_f], result.jerks[:nf, 0], result.jerks[:nf, 1]])
        lam = result.lam
        ev = self.evaluate(z, params, nf, weights, lam)
        T = result.t_f
        dt = T / n
        nodes = ev["nodes"]
        lam_g = np.zeros(n_g)
        offset = 0
        for name, size in zip(GROUPS[:-1], group_sizes(n)[:-1], strict=True):
            start, stop = groups[name]
            lam_g[start:stop] = lam[offset:offset + size]
            offset += size
        # d(f + lam_o' g_o)/dX_k for every node, uncondensed (X independent of z).
        c_a = w_a / (3.0 * n)
        r = np.zeros((n, N_STATE))
        lam_s, lam_a = lam[N_TERMINAL:N_TERMINAL + n], lam[N_TERMINAL + n:N_TERMINAL + 2 * n]
        for c in range(2):
            r[:, 2 + c] = 2.0 * lam_s * nodes[c]["v"]
            r[:, 4 + c] = 2.0 * lam_a * nodes[c]["a"] + 2.0 * c_a * T * ev["KA"][c][1:]
        r[-1] += ev["gy"][1:]
        # g_dyn_k = X_k - step(X_{k-1}, U_k): lam_k = A' lam_{k+1} - r_k.
        lam_dyn = np.zeros((n, N_STATE))
        nxt = np.zeros(N_STATE)
        for k in range(n - 1, -1, -1):
            carried = np.zeros(N_STATE)
            if k < n - 1:
                carried[0:2] = nxt[0:2]
                carried[2:4] = dt * nxt[0:2] + nxt[2:4]
                carried[4:6] = dt * dt / 2 * nxt[0:2] + dt * nxt[2:4] + nxt[4:6]
            lam_dyn[k] = carried - r[k]
            nxt = lam_dyn[k]
        start, stop = groups["dynamics"]
        lam_g[start:stop] = lam_dyn.ravel()
        # dL/dU_k = 2 w_j dt U_k - B' lam_k + lam_x = 0.
        B_lam = (dt**3 / 6 * lam_dyn[:, 0:2] + dt * dt / 2 * lam_dyn[:, 2:4]
                 + dt * lam_dyn[:, 4:6])
        lam_u = B_lam - 2.0 * w_j * dt * result.jerks
        lam_u[:nf] = 0.0
        lam_x = np.concatenate([[lam[-1]], np.zeros(N_STATE * n), lam_u.ravel()])
        return lam_g, lam_x
