"""Planner benchmark: stage-one solve times (cold, warm by real-time iteration and by IPOPT
alone, against a naive Opti solve of the same problem, all in one run), the whole warm
replan (stage one + two), the optimality gap of every RTI replan against a converged IPOPT
solve (along the bench's plans and on Table I's landings), and batch primitives generated
and feasibility-checked per second."""
from __future__ import annotations

import contextlib
import copy
import dataclasses
import math
import statistics
import time

import numpy as np

from coop_landing.bench.naive_opti import solve_naive
from coop_landing.config import Config, SimConfig
from coop_landing.planning.plan import Feasibility
from coop_landing.planning.planner import CooperativePlanner, DroneState, PlatformState
from coop_landing.planning.primitives import check_feasibility, generate
from coop_landing.planning.terminal import TerminalStateSolver

SCENARIOS = [(0.8, (-5.0, 0.0, 5.0)), (1.0, (-5.0, 0.0, 5.0)), (1.3, (-5.0, 0.0, 5.0)),
             (1.5, (-5.0, 0.0, 5.0)), (2.0, (-16.0, 0.0, 3.0)), (2.5, (-5.0, 0.0, 5.0)),
             (3.0, (-5.0, 0.0, 5.0))]


def stats_ms(samples: list[float]) -> dict:
    ordered = sorted(samples)
    p99 = ordered[min(len(ordered) - 1, int(round(0.99 * (len(ordered) - 1))))]
    return {"median_ms": 1e3 * statistics.median(ordered), "p99_ms": 1e3 * p99,
            "n": len(ordered)}


def _states(speed, start, gear):
    drone = DroneState(p_world=np.array(start), v_world=np.zeros(3))
    platform = PlatformState(p_deck_world=np.zeros(3), v_world=np.array([speed, 0.0, 0.0]))
    return drone, platform


def _gap(solution, reference) -> tuple[float, float]:
    """(|T_f - T_f ref| / T_f ref [-], |phi - phi ref| [deg]), inf if either failed."""
    if not (solution.ok and reference.ok):
        return math.inf, math.inf
    return (abs(solution.t_f - reference.t_f) / reference.t_f,
            math.degrees(abs(solution.phi_opt - reference.phi_opt)))


def bench_stage_one(config: Config, repeats: int) -> dict:
    """Cold solves and the naive Opti baseline; then, side by side along each plan, warm
    replans by the configured planner (real-time iteration, IPOPT behind it) and by IPOPT
    alone, each RTI replan compared with a converged IPOPT solve of the same problem from
    the same previous solution. Interleaved per scenario so that machine noise hits all
    alike."""
    gear = config.quadrotor.gear_height_m
    ipopt_only = dataclasses.replace(config, planner=dataclasses.replace(
        config.planner, rti_enabled=False))
    cold, naive_total, naive_solve, agree = [], [], [], []
    warm = {"rti": [], "ipopt": []}
    replan = {"rti": [], "ipopt": []}
    gaps, violations, fallbacks = [], [], []
    for speed, start in SCENARIOS:
        for _ in range(repeats):
            planners = {"rti": CooperativePlanner(config, contact_offset_m=gear),
                        "ipopt": CooperativePlanner(ipopt_only, contact_offset_m=gear)}
            reference = TerminalStateSolver(config.planner, config.platform)
            drone, platform = _states(speed, start, gear)
            problem = planners["rti"].problem(drone, platform)
            solver = TerminalStateSolver(config.planner, config.platform)
            sol = solver.solve(problem, warm_start=False)
            cold.append(sol.solve_time_s)
            naive = solve_naive(problem, config.planner, config.platform)
            naive_total.append(naive["build_s"] + naive["solve_s"])
            naive_solve.append(naive["solve_s"])
            agree.append(abs(naive["t_f"] - sol.t_f) if naive["success"] and sol.ok
                         else float("inf"))
            # Receding-horizon replans at the planner's period along the plan.
            first = planners["rti"].plan(0.0, drone, platform)
            planners["ipopt"].plan(0.0, drone, platform)
            period = config.planner.replan_period_s
            t = period
            while t < 0.8 * first.t_f:
                p, v, a, _ = first.sample(t)
                here = DroneState(p, v, a)
                moved = PlatformState(p_deck_world=platform.v_world * t,
                                      v_world=platform.v_world)
                rti = planners["rti"]
                reference._last = copy.deepcopy(rti.stage_one._last)
                ref = reference.solve(rti.problem(here, moved), warm_start=True,
                                      elapsed_s=t - rti._stage_one_t0, use_rti=False)
                for name, planner in planners.items():
                    started = time.perf_counter()
                    plan = planner.plan(t, here, moved)
                    replan[name].append(time.perf_counter() - started)
                    if plan.stage_one is not None:
                        warm[name].append(plan.stage_one.solve_time_s)
                    if name == "rti" and plan.stage_one is not None:
                        gaps.append(_gap(plan.stage_one, ref))
                        violations.append(max(0.0, -min(plan.stage_one.margins.values())))
                        fallbacks.append(plan.stage_one.method != "rti")
                t += period
    naive_median = statistics.median(naive_total)
    return {
        "stage_one_cold": stats_ms(cold),
        "stage_one_warm": stats_ms(warm["rti"]),
        "stage_one_warm_ipopt": stats_ms(warm["ipopt"]),
        "replan_warm_stage_one_and_two": stats_ms(replan["rti"]),
        "replan_warm_ipopt_stage_one_and_two": stats_ms(replan["ipopt"]),
        "naive_opti_build_and_solve": stats_ms(naive_total),
        "naive_opti_solve_only": stats_ms(naive_solve),
        "speedup_cold_vs_naive": naive_median / statistics.median(cold),
        "speedup_warm_vs_naive": naive_median / statistics.median(warm["rti"]),
        "speedup_replan_vs_naive": naive_median / statistics.median(replan["rti"]),
        "max_t_f_difference_vs_naive_s": max(agree),
        "rti_fallbacks": int(sum(fallbacks)), "rti_replans": len(fallbacks),
        "max_t_f_gap_vs_ipopt_pct": 100.0 * max(g[0] for g in gaps),
        "max_phi_gap_vs_ipopt_deg": max(g[1] for g in gaps),
        "max_violation": max(violations),
    }


@contextlib.contextmanager
def _recorded_stage_one(calls: list):
    """Every stage-one solve of the cooperative planners in this process, recorded into
    calls as (solver id, problem, warm start, elapsed) while the block runs."""
    solve = TerminalStateSolver.solve

    def recording(self, problem, warm_start=True, elapsed_s=0.0, use_rti=True):
        if not self.time_optimal:
            calls.append((id(self), problem, warm_start and self._last is not None,
                          elapsed_s))
        return solve(self, problem, warm_start, elapsed_s, use_rti)

    TerminalStateSolver.solve = recording
    try:
        yield
    finally:
        TerminalStateSolver.solve = solve


def bench_table_one_replans(config: Config, sim: SimConfig) -> dict:
    """Table I (fast camera) flown in this process with its stage-one solves recorded, then
    every landing's sequence of solves replayed: each warm solve by the configured solver
    against a converged IPOPT solve of the same problem from the same previous solution."""
    from coop_landing.experiments.tables import table1
    from coop_landing.sim.cameras import CameraMode

    calls: list = []
    with _recorded_stage_one(calls):
        rows = table1(config, sim, CameraMode.FAST)
    sequences: dict = {}
    for solver_id, problem, warm, elapsed in calls:
        sequences.setdefault(solver_id, []).append((problem, warm, elapsed))
    times, gaps, violations, fallbacks, reasons = [], [], [], [], {}
    for sequence in sequences.values():
        solver = TerminalStateSolver(config.planner, config.platform)
        reference = TerminalStateSolver(config.planner, config.platform)
        for problem, warm, elapsed in sequence:
            if not (warm and solver._last is not None):
                solver.solve(problem, warm_start=False)
                continue
            reference._last = copy.deepcopy(solver._last)
            ref = reference.solve(problem, warm_start=True, elapsed_s=elapsed, use_rti=False)
            sol = solver.solve(problem, warm_start=True, elapsed_s=elapsed)
            times.append(sol.solve_time_s)
            gaps.append(_gap(sol, ref))
            violations.append(max(0.0, -min(sol.margins.values())) if sol.ok else math.inf)
            fallbacks.append(sol.method != "rti")
            if sol.fallback_reason:
                key = sol.fallback_reason.split(" (")[0]
                reasons[key] = reasons.get(key, 0) + 1
    return {"landed": sum(r["outcome"] == "landed" for r in rows), "rows": len(rows),
            "replans": len(times), "stage_one_warm": stats_ms(times),
            "rti_fallbacks": int(sum(fallbacks)), "fallback_reasons": reasons,
            "max_t_f_gap_vs_ipopt_pct": 100.0 * max(g[0] for g in gaps),
            "max_phi_gap_vs_ipopt_deg": max(g[1] for g in gaps),
            "max_violation": max(violations)}


def bench_primitives(config: Config, batch: int, rounds: int) -> dict:
    """Primitives per second, generated alone and generated + feasibility-checked."""
    rng = np.random.default_rng(0)
    quad = config.quadrotor
    v0, a0 = rng.normal(0, 1.0, (batch, 3)), rng.normal(0, 1.0, (batch, 3))
    pf, vf = rng.normal(0, 3.0, (batch, 3)), rng.normal(0, 1.0, (batch, 3))
    T = rng.uniform(1.0, 4.0, batch)
    gen_times, check_times = [], []
    verdict = None
    for _ in range(rounds):
        started = time.perf_counter()
        prims = generate(np.zeros((batch, 3)), v0, a0, pf, vf, np.zeros((batch, 3)), T,
                         free_acceleration=[False, False, False])
        generated = time.perf_counter()
        verdict = check_feasibility(prims, quad.thrust_min_m_s2, quad.thrust_max_m_s2,
                                    quad.body_rate_max_rad_s)
        checked = time.perf_counter()
        gen_times.append(generated - started)
        check_times.append(checked - started)
    counts = {f.name: int(np.sum(verdict == f)) for f in Feasibility}
    return {
        "batch": batch,
        "generated_per_s": batch / statistics.median(gen_times),
        "generated_and_checked_per_s": batch / statistics.median(check_times),
        "verdicts": counts,
    }


def run(config: Config, sim: SimConfig, quick: bool = False) -> dict:
    results = {
        "planner": bench_stage_one(config, repeats=1 if quick else 3),
        "primitives": bench_primitives(config, batch=20000 if quick else 200000,
                                       rounds=3 if quick else 7),
    }
    if not quick:
        results["table1_replans"] = bench_table_one_replans(config, sim)
    return results
