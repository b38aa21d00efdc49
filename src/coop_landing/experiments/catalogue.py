"""The fault catalogue: every fault of faults.EXPECTED injected into the cooperative
landing at 1.0 m/s from [-5, 0, 5] (fast camera), each checked against its documented
safe behaviour (docs/FAULTS.md)."""
from __future__ import annotations

from coop_landing.config import Config, SimConfig
from coop_landing.experiments.montecarlo import classify
from coop_landing.experiments.pool import run_many
from coop_landing.experiments.scenario import Scenario
from coop_landing.faults.spec import EXPECTED
from coop_landing.sim.camera_mode import CameraMode

SPEED_M_S = 1.0
START = (-5.0, 0.0, 5.0)


def run(config: Config, sim: SimConfig, jobs: int = 2, seed: int = 0,
        scheduler: str | None = None, progress=None) -> list[dict]:
    specs = list(EXPECTED)
    scenarios = [Scenario(SPEED_M_S, START, CameraMode.FAST, seed, 30.0, faults=(spec,))
                 for spec in specs]
    results = run_many(config, sim, scenarios, jobs, progress, scheduler=scheduler)
    rows = []
    for spec, result in zip(specs, results, strict=True):
        kind = classify(result)
        expected = EXPECTED[spec]
        matched = (kind == "success" if expected == "land" else
                   kind == "safe_abort" if expected == "abort" else kind != "unsafe")
        rows.append({"fault": spec, "expected": expected, "class": kind,
                     "outcome": result.outcome.value, "reason": result.reason,
                     "landing_time_s": result.landing_time_s,
                     "pitch_error_deg": result.pitch_error_deg,
                     "touchdown_normal_speed_mps": result.touchdown_normal_speed_mps,
                     "touchdown_offset_m": result.touchdown_offset_m, "matched": matched})
    return rows


def format_rows(rows: list[dict]) -> str:
    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    lines = ["fault                 expected  outcome        time [s]  pitch err  v_n [m/s]  "
             "offset [m]  matched  reason"]
    for r in rows:
        lines.append(f"{r['fault']:<21s} {r['expected']:<9s} {r['outcome']:<14s} "
                     f"{f(r['landing_time_s'], '8.2f')}  {f(r['pitch_error_deg'], '9.2f')}  "
                     f"{f(r['touchdown_normal_speed_mps'], '9.2f')}  "
                     f"{f(r['touchdown_offset_m'], '10.3f')}  "
                     f"{'yes' if r['matched'] else 'NO':<7s}  {r['reason']}")
    unsafe = sum(r["class"] == "unsafe" for r in rows)
    lines.append(f"{sum(r['matched'] for r in rows)}/{len(rows)} as documented, "
                 f"{unsafe} unsafe")
    return "\n".join(lines)
