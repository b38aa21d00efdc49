"""Stage one by real-time iteration (planning/rti.py): the condensed problem's derivatives
against finite differences, IPOPT's solution as its KKT point, the recovered IPOPT
multipliers, and warm replans against converged IPOPT solves of the same problems."""
import copy
import dataclasses

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.planning.rti import RtiSolver, condensed_multipliers
from coop_landing.planning.terminal import TerminalProblem, TerminalStateSolver

CONFIG = load_config()
N = CONFIG.planner.n_intervals
WEIGHTS = (CONFIG.planner.w_a, CONFIG.planner.w_j, CONFIG.planner.w_T)


def scenario(speed, start, v0=(0.0, 0.0)):
    return TerminalProblem(x0=np.array([start[0], start[1], v0[0], v0[1], 0.0, 0.0]),
                           target_p=np.zeros(2), target_v=np.array([speed, 0.0]),
                           contact_offset_m=0.15)


@pytest.fixture(scope="module")
def converged():
    """IPOPT's cold solution of a paper scenario (1.3 m/s, from 5 m up and 5 m behind),
    in the condensed variables."""
    solver = TerminalStateSolver(CONFIG.planner, CONFIG.platform)
    problem = scenario(1.3, (-5.0, 5.0))
    sol = solver.solve(problem, warm_start=False)
    assert sol.ok
    last = solver._last
    # The held jerks are those IPOPT kept at zero (the hold follows the guess's T_f).
    nf = int(np.flatnonzero(np.any(sol.jerks != 0.0, axis=1))[-1]) + 1
    z = np.concatenate([[sol.t_f], sol.jerks[:nf, 0], sol.jerks[:nf, 1]])
    lam = condensed_multipliers(last["lam_g"], float(last["lam_x"][0]), solver._groups, N)
    rti = RtiSolver(CONFIG.planner, CONFIG.platform)
    return {"solver": solver, "sol": sol, "problem": problem, "params":
            solver.parameters(problem), "nf": nf, "z": z, "lam": lam, "rti": rti}


def test_nodes_are_the_exact_triple_integrator(converged):
    c = converged
    ev = c["rti"].evaluate(c["z"], c["params"], c["nf"], WEIGHTS, c["lam"])
    X = c["sol"].states[1:]
    for axis in range(2):
        np.testing.assert_allclose(ev["nodes"][axis]["p"], X[:, axis], atol=1e-9)
        np.testing.assert_allclose(ev["nodes"][axis]["v"], X[:, 2 + axis], atol=1e-9)
        np.testing.assert_allclose(ev["nodes"][axis]["a"], X[:, 4 + axis], atol=1e-9)
    assert ev["f"] == pytest.approx(c["sol"].cost, rel=1e-9)


def test_ipopt_solution_is_a_kkt_point_of_the_condensed_problem(converged):
    c = converged
    ev = c["rti"].evaluate(c["z"], c["params"], c["nf"], WEIGHTS, c["lam"])
    assert np.max(np.abs(ev["grad"] + ev["G"].T @ c["lam"])) < 1e-7
    assert c["rti"].violation(ev["g"]) < 1e-7


def test_derivatives_match_central_differences(converged):
    c = converged
    rti, z, lam = c["rti"], c["z"], c["lam"]

    def ev_at(point):
        return rti.evaluate(point, c["params"], c["nf"], WEIGHTS, lam)

    ev = ev_at(z)
    H = rti.hessian(ev)
    eps = 1e-6
    for i in range(z.size):
        dz = np.zeros(z.size)
        dz[i] = eps
        plus, minus = ev_at(z + dz), ev_at(z - dz)
        assert (plus["f"] - minus["f"]) / (2 * eps) == pytest.approx(ev["grad"][i],
                                                                     abs=1e-7)
        # rtol: the window row's difference of (3e4 - T) values loses ~1e-6 to rounding.
        np.testing.assert_allclose((plus["g"] - minus["g"]) / (2 * eps), ev["G"][:, i],
                                   rtol=1e-5, atol=1e-6)
        grad_l = [e["grad"] + e["G"].T @ lam for e in (plus, minus)]
        np.testing.assert_allclose((grad_l[0] - grad_l[1]) / (2 * eps), H[:, i], atol=1e-7)


def test_adjoint_recovers_ipopt_multipliers(converged):
    c = converged
    rti, sol = c["rti"], c["sol"]
    result = rti.solve(c["params"], sol.t_f, sol.jerks, c["lam"], c["nf"], WEIGHTS, 4, 20,
                       1e-6, 1e-6)
    assert result.converged, result.reason
    last = c["solver"]._last
    lam_g, lam_x = rti.ipopt_multipliers(result, c["params"], c["nf"], WEIGHTS,
                                         c["solver"]._groups, last["lam_g"].size)
    scale = np.max(np.abs(last["lam_g"]))
    np.testing.assert_allclose(lam_g, last["lam_g"], atol=1e-5 * scale)
    np.testing.assert_allclose(lam_x, last["lam_x"], atol=1e-5 * scale)


def replans(config, speed, start, noise_m_s=0.05, seed=0):
    """Replans every 0.1 s along the first plan, the start state off the plan by noise in
    velocity: (solution, converged IPOPT reference from the same previous solution)."""
    rng = np.random.default_rng(seed)
    solver = TerminalStateSolver(config.planner, config.platform)
    reference = TerminalStateSolver(config.planner, config.platform)
    first = solver.solve(scenario(speed, start), warm_start=False)
    out = []
    t = 0.1
    while t < 0.8 * first.t_f:
        x = np.array([np.interp(t, first.times, first.states[:, i]) for i in range(6)])
        x[2:4] += rng.normal(0.0, noise_m_s, 2)
        problem = TerminalProblem(x0=x - np.array([speed * t, 0, 0, 0, 0, 0]),
                                  target_p=np.zeros(2), target_v=np.array([speed, 0.0]),
                                  contact_offset_m=0.15)
        reference._last = copy.deepcopy(solver._last)
        ref = reference.solve(problem, warm_start=True, elapsed_s=0.1, use_rti=False)
        out.append((solver.solve(problem, warm_start=True, elapsed_s=0.1), ref))
        t += 0.1
    return out


@pytest.mark.parametrize("speed, start", [(0.8, (-5.0, 5.0)), (2.0, (-16.0, 3.0)),
                                          (3.0, (-5.0, 5.0))])
def test_warm_replans_match_converged_ipopt(speed, start):
    pairs = replans(CONFIG, speed, start)
    assert all(sol.ok and ref.ok and ref.method == "ipopt" for sol, ref in pairs)
    by_rti = [sol for sol, _ in pairs if sol.method == "rti"]
    assert len(by_rti) >= 0.9 * len(pairs), [sol.fallback_reason for sol, _ in pairs
                                             if sol.method != "rti"]
    for sol, ref in pairs:
        assert sol.t_f == pytest.approx(ref.t_f, rel=1e-4)
        assert sol.phi_opt == pytest.approx(ref.phi_opt, abs=1e-4)
        assert min(sol.margins.values()) >= -1e-6, sol.margins


def test_rti_that_cannot_converge_falls_back_to_ipopt():
    strict = dataclasses.replace(CONFIG, planner=dataclasses.replace(
        CONFIG.planner, rti_max_sqp_steps=1, rti_stationarity_tol=1e-14,
        rti_violation_tol=1e-14))
    pairs = replans(strict, 1.0, (-5.0, 5.0))
    for sol, ref in pairs:
        assert sol.ok and sol.method == "ipopt"
        assert sol.fallback_reason.startswith("rti: not converged after 1 steps")
        assert sol.t_f == pytest.approx(ref.t_f, rel=1e-6)


def test_rti_off_by_config_is_ipopt_alone():
    off = dataclasses.replace(CONFIG, planner=dataclasses.replace(CONFIG.planner,
                                                                   rti_enabled=False))
    pairs = replans(off, 1.0, (-5.0, 5.0))
    assert all(sol.ok and sol.method == "ipopt" and not sol.fallback_reason
               for sol, _ in pairs)
