"""`coop-landing plan`: one cooperative plan for a scenario, with its time-optimal bound.

The platform starts at the origin heading along +x at the given speed; --start is the
drone's reference point relative to the deck centre (DESIGN.md: [-5, 0, 5] = 5 m behind,
5 m above). Prints a summary, or everything as JSON with --json.
"""
from __future__ import annotations

import argparse
import dataclasses
import math

import numpy as np

from coop_landing.commands.common import UsageError, parse_vector, write_json
from coop_landing.config import load_config
from coop_landing.planning.planner import CooperativePlanner, DroneState, PlatformState
from coop_landing.planning.terminal import TerminalStateSolver


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--platform-speed", type=float, required=True, metavar="V",
                        help="platform speed [m/s]")
    parser.add_argument("--start", required=True, metavar="X,Y,Z",
                        help="drone start relative to the deck centre [m]")
    parser.add_argument("--window", type=float, metavar="S",
                        help="landing window: latest touchdown [s from now]")
    parser.add_argument("--samples", type=int, default=51, metavar="N",
                        help="trajectory samples in the JSON output (default 51)")
    parser.add_argument("--vmax-for", type=float, metavar="S",
                        help="also report the smallest v_max whose time-optimal bound "
                             "reaches touchdown within S seconds")
    parser.add_argument("--json", metavar="FILE|-", help="write the plan as JSON")


def _check_args(args) -> tuple[float, ...]:
    if not math.isfinite(args.platform_speed) or not 0.0 <= args.platform_speed <= 20.0:
        raise UsageError(f"--platform-speed: {args.platform_speed} is outside [0, 20] m/s")
    if args.window is not None and not (math.isfinite(args.window) and args.window > 0):
        raise UsageError(f"--window: {args.window} must be a positive number of seconds")
    if args.vmax_for is not None and not (math.isfinite(args.vmax_for) and args.vmax_for > 0):
        raise UsageError(f"--vmax-for: {args.vmax_for} must be a positive number of seconds")
    if not 2 <= args.samples <= 10000:
        raise UsageError(f"--samples: {args.samples} is outside [2, 10000]")
    start = parse_vector(args.start, 3, "--start")
    if start[2] <= 0.0:
        raise UsageError(f"--start: Z = {start[2]} must be above the deck (> 0)")
    return start


def run(args: argparse.Namespace) -> int:
    start = _check_args(args)
    config = load_config(args.config_dir)
    gear = config.quadrotor.gear_height_m
    planner = CooperativePlanner(config, contact_offset_m=gear)
    drone = DroneState(p_world=np.array(start), v_world=np.zeros(3))
    platform = PlatformState(p_deck_world=np.zeros(3),
                             v_world=np.array([args.platform_speed, 0.0, 0.0]))
    plan = planner.plan(0.0, drone, platform, window_end_s=args.window, with_bound=True)
    report = plan_report(plan, args.samples)
    report.update(platform_speed_mps=args.platform_speed, start=list(start),
                  window_s=args.window)
    if args.vmax_for is not None:
        report["vmax_for"] = {"time_s": args.vmax_for,
                              "v_max_mps": implied_v_max(config, planner.problem(drone, platform),
                                                         args.vmax_for)}
    if args.json != "-":
        print(summary(report))
        if "vmax_for" in report:
            vmax = report["vmax_for"]["v_max_mps"]
            print(f"touchdown within {args.vmax_for:.3f} s needs v_max >= "
                  f"{vmax:.2f} m/s" if vmax is not None else
                  f"touchdown within {args.vmax_for:.3f} s: not reachable with v_max <= 50")
    write_json(report, args.json)
    return 0 if report["status"] == "ok" else 3


def implied_v_max(config, problem, time_s: float, hi: float = 50.0) -> float | None:
    """Smallest speed limit [m/s] (0.01 m/s resolution) whose time-optimal bound is within
    time_s, all other limits as configured; None if even `hi` is not enough."""
    def bound(v_max: float) -> float:
        planner = dataclasses.replace(config.planner, v_max_m_s=v_max)
        solution = TerminalStateSolver(planner, config.platform, time_optimal=True).solve(
            problem, warm_start=False)
        return solution.t_f if solution.ok else math.inf

    lo = max(abs(float(problem.target_v[0])), 0.1)
    if bound(hi) > time_s:
        return None
    while hi - lo > 0.01:
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if bound(mid) <= time_s else (mid, hi)
    return hi


def plan_report(plan, samples: int) -> dict:
    """Everything a user tunes against: the terminal state, the bound, the margins."""
    s1 = plan.stage_one
    ok = plan.kind.value == "cooperative"
    t = np.linspace(plan.t0, plan.touchdown_time, samples)
    p, v, a, _ = plan.sample(t)
    bound = plan.t_f_time_optimal
    return {
        "status": "ok" if ok else plan.kind.value,
        "reason": plan.reason,
        "t_f_s": plan.t_f,
        "phi_opt_deg": math.degrees(plan.phi_opt),
        "a_opt_mps2": [float(x) for x in s1.a_opt] if s1 is not None else None,
        "time_optimal_bound_s": bound,
        "ratio_to_bound": plan.t_f / bound if (ok and bound) else None,
        "touchdown_point_m": plan.touchdown_point.tolist(),
        "terminal_velocity_mps": plan.terminal_velocity.tolist(),
        "stage_one_margins": dict(s1.margins) if s1 is not None else {},
        "stage_two_margins": dict(plan.stage_two_margins),
        "feasibility": plan.feasibility.name, "cause": plan.status.value,
        "stage_one_iterations": s1.iterations if s1 is not None else 0,
        "stage_one_solve_ms": 1e3 * s1.solve_time_s if s1 is not None else 0.0,
        "trajectory": {"t": (t - plan.t0).tolist(), "p": p.tolist(), "v": v.tolist(),
                       "a": a.tolist()},
    }


def summary(report: dict) -> str:
    if report["status"] != "ok":
        return f"no cooperative plan: {report['reason']}"
    worst = min(report["stage_one_margins"].items(), key=lambda kv: kv[1])
    return (f"T_f {report['t_f_s']:.3f} s  phi_opt {report['phi_opt_deg']:.2f} deg  "
            f"a_opt ({report['a_opt_mps2'][0]:.2f}, {report['a_opt_mps2'][1]:.2f}) m/s^2\n"
            f"time-optimal bound {report['time_optimal_bound_s']:.3f} s  "
            f"(ratio {report['ratio_to_bound']:.3f})  feasibility {report['feasibility']}\n"
            f"smallest stage-one margin: {worst[0]} {worst[1]:.2e}  "
            f"solve {report['stage_one_solve_ms']:.1f} ms "
            f"({report['stage_one_iterations']} iterations)")
