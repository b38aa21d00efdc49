"""The paper's tables, reproduced with the in-process runner, next to the paper's figures.

Table I: the cooperative method at the paper's speeds and starts (extended with 2.5 and
3.0 m/s): desired pitch (phi_opt of the final plan), drone and deck pitch at touchdown,
landing time, the time-optimal bound of Eq. 2 for the start state, and their ratio.
Table II: landing time per method and speed (same starts), each failure named by its
outcome and reason, next to the paper's Table II; beside the paper's four methods the
cooperative method's ablations (guidance/ablations.py: without Eq. 24, without the platform
camera, on a level deck). With several seeds per cell: landings k/N with their Wilson
interval, the median time, the failures by mechanism.

Runs are independent processes' worth of work: `jobs` > 1 spreads them over a pool.
"""
from __future__ import annotations

from collections import Counter

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.experiments.montecarlo import wilson
from coop_landing.experiments.pool import run_many
from coop_landing.experiments.scenario import Scenario
from coop_landing.guidance.ablations import ABLATIONS, cooperative
from coop_landing.planning.planner import CooperativePlanner, DroneState, PlatformState
from coop_landing.sim.cameras import CameraMode

# speed [m/s], start [m], paper: desired pitch [deg], quadrotor pitch [deg], time [s]
TABLE1 = [
    (0.8, (-5.0, 0.0, 5.0), (19.75, 20.58, 2.439)),
    (1.0, (-5.0, 0.0, 5.0), (19.78, 21.11, 3.504)),
    (1.3, (-5.0, 0.0, 5.0), (20.90, 21.27, 3.801)),
    (1.5, (-5.0, 0.0, 5.0), (21.38, 22.70, 3.855)),
    (2.0, (-16.0, 0.0, 3.0), (24.27, 25.30, 4.564)),
    (2.5, (-5.0, 0.0, 5.0), None),
    (3.0, (-5.0, 0.0, 5.0), None),
]


# The paper's Table II [s] (None: mission not completed), per speed of TABLE1.
TABLE2_PAPER = {
    0.8: {"proposed": 2.439, "falanga": 2.443, "hover_descend": 25.361, "ibvs": 32.580},
    1.0: {"proposed": 3.504, "falanga": 3.520, "hover_descend": 67.385, "ibvs": None},
    1.3: {"proposed": 3.801, "falanga": 3.812, "hover_descend": None, "ibvs": None},
    1.5: {"proposed": 3.855, "falanga": None, "hover_descend": None, "ibvs": None},
    2.0: {"proposed": 4.564, "falanga": None, "hover_descend": None, "ibvs": None},
}
PAPER_METHODS = ("proposed", "falanga", "hover_descend", "ibvs")
TABLE2_METHODS = (*PAPER_METHODS, *ABLATIONS)
BASELINE_TIME_LIMIT_S = 120.0   # the slow baselines get time; the landing lane still ends


def time_optimal_bound(config: Config, speed: float, start) -> float | None:
    """Eq. 2's time-optimal T_f [s] from the scenario's start (drone at rest)."""
    planner = CooperativePlanner(config, contact_offset_m=config.quadrotor.gear_height_m)
    drone = DroneState(np.asarray(start, float), np.zeros(3))
    platform = PlatformState(np.zeros(3), np.array([speed, 0.0, 0.0]))
    solution = planner.bound_solver.solve(planner.problem(drone, platform), warm_start=False)
    return solution.t_f if solution.ok else None


def table1(config: Config, sim: SimConfig, camera: CameraMode, seed: int = 0,
           jobs: int = 1, scheduler: str | None = None, progress=None) -> list[dict]:
    scenarios = [Scenario(speed, start, camera, seed) for speed, start, _ in TABLE1]
    results = run_many(config, sim, scenarios, jobs, progress, scheduler=scheduler)
    rows = []
    for (speed, start, paper), result in zip(TABLE1, results, strict=True):
        bound = time_optimal_bound(config, speed, start)
        time = result.landing_time_s if result.success else None
        rows.append({
            "platform_speed_mps": speed, "start": list(start),
            "outcome": result.outcome.value, "reason": result.reason,
            "desired_pitch_deg": result.desired_pitch_deg,
            "quad_pitch_deg": result.quad_pitch_deg, "deck_pitch_deg": result.deck_pitch_deg,
            "pitch_error_deg": result.pitch_error_deg,
            "phi_opt_error_deg": (abs(result.quad_pitch_deg - result.desired_pitch_deg)
                                  if result.quad_pitch_deg is not None
                                  and result.desired_pitch_deg is not None else None),
            "estimate_error_m": result.estimate_error_m,
            "estimate_sigma_m": result.estimate_sigma_m, "nees_mean": result.nees_mean,
            "nees_within_95": result.nees_within_95,
            "touchdown_normal_speed_mps": result.touchdown_normal_speed_mps,
            "touchdown_tangential_speed_mps": result.touchdown_tangential_speed_mps,
            "landing_time_s": time, "time_optimal_bound_s": bound,
            "ratio_to_bound": time / bound if (time is not None and bound) else None,
            "paper_desired_pitch_deg": paper[0] if paper else None,
            "paper_quad_pitch_deg": paper[1] if paper else None,
            "paper_landing_time_s": paper[2] if paper else None,
        })
    return rows


def format_table1(rows: list[dict]) -> str:
    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    lines = ["speed  start          outcome   des.pitch  quad.pitch  deck.pitch  error  "
             "vs.phi  est.err  time     bound    ratio | paper: des.  quad.  time",
             "[m/s]  [m]                      [deg]      [deg]       [deg]       [deg]  "
             "[deg]   [m]      [s]      [s]            |        [deg]  [deg]  [s]"]
    for r in rows:
        start = ",".join(f"{c:g}" for c in r["start"])
        lines.append(
            f"{r['platform_speed_mps']:<5.1f}  {start:<13s}  {r['outcome']:<8s}  "
            f"{f(r['desired_pitch_deg'], '9.2f')}  {f(r['quad_pitch_deg'], '10.2f')}  "
            f"{f(r['deck_pitch_deg'], '10.2f')}  {f(r['pitch_error_deg'], '5.2f')}  "
            f"{f(r.get('phi_opt_error_deg'), '6.2f')}  {f(r.get('estimate_error_m'), '7.3f')}  "
            f"{f(r['landing_time_s'], '7.3f')}  {f(r['time_optimal_bound_s'], '7.3f')}  "
            f"{f(r['ratio_to_bound'], '5.2f')} |        {f(r['paper_desired_pitch_deg'], '5.2f')}"
            f"  {f(r['paper_quad_pitch_deg'], '5.2f')}  {f(r['paper_landing_time_s'], '5.3f')}")
    lines.append("pitch: FLU sign (negative = nose up, braking); the paper gives magnitudes. "
                 "error: drone vs deck; vs.phi: drone vs phi_opt; est.err: the relative "
                 "position estimate's error at touchdown.")
    return "\n".join(lines)


def table2(config: Config, sim: SimConfig, camera: CameraMode, seed: int = 0,
           jobs: int = 1, scheduler: str | None = None, progress=None,
           seeds: int = 1) -> list[dict]:
    """One row per speed, method and seed (seed, seed + 1, ... seed + seeds - 1)."""
    scenarios = [Scenario(speed, start, camera, s,
                          time_limit_s=20.0 if cooperative(method) else BASELINE_TIME_LIMIT_S,
                          method=method)
                 for speed, start, _ in TABLE1 for method in TABLE2_METHODS
                 for s in range(seed, seed + seeds)]
    results = run_many(config, sim, scenarios, jobs, progress, scheduler=scheduler)
    rows = []
    for scenario, result in zip(scenarios, results, strict=True):
        paper = TABLE2_PAPER.get(scenario.platform_speed_mps)
        rows.append({
            "platform_speed_mps": scenario.platform_speed_mps, "start": list(scenario.start),
            "method": scenario.method, "seed": scenario.seed,
            "outcome": result.outcome.value, "reason": result.reason,
            "mechanism": mechanism(result.outcome.value, result.reason),
            "landing_time_s": result.landing_time_s if result.success else None,
            "pitch_error_deg": result.pitch_error_deg,
            "touchdown_normal_speed_mps": result.touchdown_normal_speed_mps,
            "touchdown_tangential_speed_mps": result.touchdown_tangential_speed_mps,
            "detections": result.detections,
            "paper_landing_time_s": paper.get(scenario.method) if paper else None,
            "paper_row": paper is not None and scenario.method in paper,
        })
    return rows


def mechanism(outcome: str, reason: str) -> str:
    """A failure's mechanism in a few words: the violated part of the touchdown standard
    for a contact outside it ("tangential speed", "pitch mismatch", "gear ... over the
    deck's edge"), else the outcome."""
    head = "outside the touchdown standard: "
    if outcome == "unsafe" and head in reason:
        first = reason.split(head, 1)[1].split(";")[0]
        return "unsafe: " + " ".join(w for w in first.split() if not any(
            c.isdigit() for c in w) and w not in (">", "<", "m/s", "deg", "cm"))
    return outcome


def format_table2(rows: list[dict]) -> str:
    if len({r["seed"] for r in rows}) > 1:
        return format_table2_seeds(rows)
    speeds = sorted({r["platform_speed_mps"] for r in rows})
    cell = {(r["platform_speed_mps"], r["method"]): r for r in rows}
    head = "speed  start      " + "".join(f"{m:<24s}" for m in TABLE2_METHODS)
    lines = [head, "[m/s]  [m]        ours [s] / paper [s]  (failures: outcome)"]
    notes = []
    for speed in speeds:
        first = cell[(speed, TABLE2_METHODS[0])]
        start = ",".join(f"{c:g}" for c in first["start"])
        text = f"{speed:<5.1f}  {start:<9s}  "
        for m in TABLE2_METHODS:
            r = cell[(speed, m)]
            ours = f"{r['landing_time_s']:.2f}" if r["landing_time_s"] is not None \
                else r["outcome"]
            if r["paper_row"]:
                paper = "x" if r["paper_landing_time_s"] is None \
                    else f"{r['paper_landing_time_s']:.2f}"
            else:
                paper = "-"
            text += f"{ours + ' / ' + paper:<24s}"
            if r["landing_time_s"] is None:
                notes.append(f"  {speed:.1f} m/s {m}: {r['outcome']}: {r['reason']}")
        lines.append(text)
    lines.append("paper: x = mission not completed, - = speed or method not in the paper's "
                 "table")
    if notes:
        lines.append("failures:")
        lines.extend(notes)
    return "\n".join(lines)


def format_table2_seeds(rows: list[dict]) -> str:
    """Several seeds per cell: per speed and method the landings within the standard k/N
    with the 95 % Wilson interval, the median landing time of those, the failures by
    mechanism; then each method's total over the speeds."""
    speeds = sorted({r["platform_speed_mps"] for r in rows})
    cells: dict = {}
    for r in rows:
        cells.setdefault((r["platform_speed_mps"], r["method"]), []).append(r)
    lines = ["speed  method              landed  95 % interval  median time [s]  failures"]
    totals: dict = {}
    for speed in speeds:
        for m in TABLE2_METHODS:
            cell = cells.get((speed, m), [])
            if not cell:
                continue
            landed = [r for r in cell if r["landing_time_s"] is not None]
            lo, hi = wilson(len(landed), len(cell))
            k, n = totals.get(m, (0, 0))
            totals[m] = (k + len(landed), n + len(cell))
            failures = Counter(r["mechanism"] for r in cell if r["landing_time_s"] is None)
            time = f"{np.median([r['landing_time_s'] for r in landed]):.2f}" if landed else "-"
            lines.append(f"{speed:<5.1f}  {m:<18s}  {len(landed)}/{len(cell):<4d}  "
                         f"{100 * lo:4.0f}-{100 * hi:3.0f} %      {time:>6s}           "
                         + ", ".join(f"{why} {c}" for why, c in failures.most_common()))
    lines.append("all speeds: " + "; ".join(
        f"{m} {k}/{n} ({100 * wilson(k, n)[0]:.0f}-{100 * wilson(k, n)[1]:.0f} %)"
        for m, (k, n) in totals.items()))
    return "\n".join(lines)
