"""Planner benchmark: stage-one solve times (cold, warm, against a naive Opti solve of
the same problem, all in one run), the whole warm replan (stage one + two), and batch
primitives generated and feasibility-checked per second."""
from __future__ import annotations

import statistics
import time

import numpy as np

from coop_landing.bench.naive_opti import solve_naive
from coop_landing.config import Config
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


def bench_stage_one(config: Config, repeats: int) -> dict:
    """Cold and warm stage-one solves, and the naive Opti baseline, interleaved per
    scenario so that machine noise hits all three alike."""
    gear = config.quadrotor.gear_height_m
    cold, warm, replan, naive_total, naive_solve = [], [], [], [], []
    agree = []
    for speed, start in SCENARIOS:
        for _ in range(repeats):
            planner = CooperativePlanner(config, contact_offset_m=gear)
            drone, platform = _states(speed, start, gear)
            problem = planner.problem(drone, platform)
            solver = TerminalStateSolver(config.planner, config.platform)
            sol = solver.solve(problem, warm_start=False)
            cold.append(sol.solve_time_s)
            naive = solve_naive(problem, config.planner, config.platform)
            naive_total.append(naive["build_s"] + naive["solve_s"])
            naive_solve.append(naive["solve_s"])
            agree.append(abs(naive["t_f"] - sol.t_f) if naive["success"] and sol.ok
                         else float("inf"))
            # Receding-horizon replans at the planner's period along the plan.
            first = planner.plan(0.0, drone, platform)
            period = config.planner.replan_period_s
            t = period
            while t < 0.8 * first.t_f:
                p, v, a, _ = first.sample(t)
                moved = PlatformState(p_deck_world=platform.v_world * t,
                                      v_world=platform.v_world)
                started = time.perf_counter()
                plan = planner.plan(t, DroneState(p, v, a), moved)
                replan.append(time.perf_counter() - started)
                if plan.stage_one is not None:
                    warm.append(plan.stage_one.solve_time_s)
                t += period
    return {
        "stage_one_cold": stats_ms(cold),
        "stage_one_warm": stats_ms(warm),
        "replan_warm_stage_one_and_two": stats_ms(replan),
        "naive_opti_build_and_solve": stats_ms(naive_total),
        "naive_opti_solve_only": stats_ms(naive_solve),
        "speedup_cold_vs_naive": statistics.median(naive_total) / statistics.median(cold),
        "speedup_warm_vs_naive": statistics.median(naive_total) / statistics.median(warm),
        "max_t_f_difference_vs_naive_s": max(agree),
    }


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


def run(config: Config, quick: bool = False) -> dict:
    return {
        "planner": bench_stage_one(config, repeats=1 if quick else 3),
        "primitives": bench_primitives(config, batch=20000 if quick else 200000,
                                       rounds=3 if quick else 7),
    }
