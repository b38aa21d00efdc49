"""Monte Carlo over randomised landings: starts +-1 m around [-5, 0, 5], platform speeds
0.5-3.0 m/s, camera noise, radio latency 50-300 ms and loss 0-30 %, gusts, skid friction
0.35-0.7 on the deck, and (unless `sensing` is off) the drone's odometry quality (truth, rtk,
gps: flight_controller.odometry) and the AGV's own fix (none, gps, rtk:
agv.platform_localisation), each of the three with the same chance.

Each trial draws its own values from seeded generators (trial i of seed S is the same on
every machine and for any --jobs; the conditions added since session 13 come from a second
generator and the sensing from a third, so that the earlier draws of a seed stay what they
were), runs the cooperative method with the fast camera and is classified:

- success: landed within the touchdown standard (config/touchdown.yaml, standard.py);
- safe abort: a named abort without any deck or ground contact (target lost, aborted,
  landing window closed) - the drone is still flying;
- failed: neither landed nor a named abort, and no contact (the time limit ran out, the
  run raised);
- unsafe: any contact that was not a landing within the standard (unsafe, bounced, slid,
  tipped, missed, crashed).

The success rate comes with a 95 % Wilson score interval.
"""
from __future__ import annotations

import dataclasses
import math
from collections import Counter
from collections.abc import Callable

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.experiments.provenance import code_digest
from coop_landing.experiments.results_file import ResultsFile, digest
from coop_landing.experiments.scenario import Result, Scenario
from coop_landing.experiments.trial_rows import run_rows
from coop_landing.faults.spec import EXPECTED, with_conditions
from coop_landing.sim.camera_mode import CameraMode
from coop_landing.sim.touchdown import Outcome

START = np.array([-5.0, 0.0, 5.0])
START_SPREAD_M = 1.0
SPEEDS_M_S = (0.5, 3.0)
CAMERA_NOISE = (1.0, 8.0)           # [grey levels]
LATENCY_S = (0.05, 0.30)
LOSS = (0.0, 0.30)
GUST_STD_M_S = (0.0, 1.5)
SKID_FRICTION = (0.35, 0.7)
ODOMETRY_DRAWS = ("truth", "rtk", "gps")            # flight_controller.odometry
LOCALISATION_DRAWS = ("none", "gps", "rtk")         # agv.platform_localisation
SAFE_ABORTS = {Outcome.TARGET_LOST, Outcome.ABORTED, Outcome.WINDOW_MISSED}
NO_CONTACT_FAILURES = {Outcome.TIMEOUT, Outcome.ERROR}
CLASSES = ("success", "safe_abort", "failed", "unsafe")


@dataclasses.dataclass(frozen=True)
class Trial:
    index: int
    scenario: Scenario
    camera_noise: float
    latency_s: float
    loss: float
    gust_std_m_s: float
    skid_friction: float
    odometry: str | None = None                 # None: as configured
    platform_localisation: str | None = None    # None: as configured


def draw(seed: int, trials: int, faults: tuple[str, ...] = (),
         random_faults: bool = False, sensing: bool = True) -> list[Trial]:
    """Trial i depends on (seed, i) only. faults: injected in every trial; random_faults:
    one more fault per trial drawn from the catalogue (faults.EXPECTED); sensing: draw the
    drone's odometry quality and the AGV's fix (off: as configured)."""
    rng = np.random.default_rng(seed)
    later = np.random.default_rng([seed, 1])      # the conditions added later
    newest = np.random.default_rng([seed, 2])     # the sensing (session 17)
    catalogue = sorted(EXPECTED)
    out = []
    for i in range(trials):
        start = START + rng.uniform(-START_SPREAD_M, START_SPREAD_M, 3)
        speed = float(rng.uniform(*SPEEDS_M_S))
        drawn = (catalogue[int(rng.integers(len(catalogue)))],) if random_faults else ()
        out.append(Trial(
            i, Scenario(round(speed, 3), tuple(round(float(c), 3) for c in start),
                        CameraMode.FAST, seed=seed * 100003 + i, faults=faults + drawn),
            float(rng.uniform(*CAMERA_NOISE)), float(rng.uniform(*LATENCY_S)),
            float(rng.uniform(*LOSS)), float(rng.uniform(*GUST_STD_M_S)),
            float(later.uniform(*SKID_FRICTION)),
            *sensing_draw(newest, sensing)))
    return out


def sensing_draw(rng: np.random.Generator, sensing: bool) -> tuple[str | None, str | None]:
    """(odometry, platform_localisation) of one trial; drawn even when not used, so that a
    trial's draw does not depend on whether the ones before it used theirs."""
    odometry = ODOMETRY_DRAWS[int(rng.integers(len(ODOMETRY_DRAWS)))]
    fix = LOCALISATION_DRAWS[int(rng.integers(len(LOCALISATION_DRAWS)))]
    return (odometry, fix) if sensing else (None, None)


def trial_configs(config: Config, sim: SimConfig, trial: Trial) -> tuple[Config, SimConfig]:
    return with_conditions(config, sim, radio_loss=trial.loss, radio_latency_s=trial.latency_s,
                           camera_noise=trial.camera_noise, gust_std_m_s=trial.gust_std_m_s,
                           skid_friction=trial.skid_friction, odometry=trial.odometry,
                           platform_localisation=trial.platform_localisation)


def classify(result: Result) -> str:
    """One of CLASSES (module docstring): the touchdown monitor has judged the contact
    against the standard already; a first contact leaves its figures in the result."""
    if result.outcome is Outcome.LANDED:
        return "success"
    contact = result.touchdown_normal_speed_mps is not None
    if not contact and result.outcome in SAFE_ABORTS:
        return "safe_abort"
    if not contact and result.outcome in NO_CONTACT_FAILURES:
        return "failed"
    return "unsafe"


def wilson(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a binomial proportion."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def trial_inputs(trial: Trial) -> dict:
    """What trial `trial.index` is, in full (its row's inputs; what --resume compares)."""
    sc = trial.scenario
    return {"trial": trial.index, "platform_speed_mps": sc.platform_speed_mps,
            "start": list(sc.start), "camera": sc.camera.value, "scenario_seed": sc.seed,
            "camera_noise": trial.camera_noise, "radio_latency_s": trial.latency_s,
            "radio_loss": trial.loss, "gust_std_mps": trial.gust_std_m_s,
            "skid_friction": trial.skid_friction,
            "faults": list(sc.faults)} | ({} if trial.odometry is None else {
                "odometry": trial.odometry,
                "platform_localisation": trial.platform_localisation})


def figures(result: Result) -> dict:
    """What a trial gave (its row's figures)."""
    return {"outcome": result.outcome.value, "reason": result.reason,
            "class": classify(result), "landing_time_s": result.landing_time_s,
            "pitch_error_deg": result.pitch_error_deg,
            "touchdown_normal_speed_mps": result.touchdown_normal_speed_mps,
            "touchdown_tangential_speed_mps": result.touchdown_tangential_speed_mps,
            "estimate_error_m": result.estimate_error_m,
            "estimate_sigma_m": result.estimate_sigma_m, "nees_mean": result.nees_mean,
            "touchdown_offset_m": result.touchdown_offset_m}


def header(config: Config, sim: SimConfig, seed: int, faults: tuple[str, ...],
           random_faults: bool, sensing: bool = True) -> dict:
    """The run a results file belongs to (its configuration and code too). The trial count
    is not in it: trial i is the same for any count, so a resumed run may ask for more
    trials than the first."""
    return {"command": "montecarlo", "seed": seed, "faults": list(faults),
            "random_faults": random_faults, "sensing_drawn": sensing,
            "config": digest(config, sim),
            "code": code_digest()}


def run(config: Config, sim: SimConfig, trials: int, seed: int = 0, jobs: int = 1,
        progress: Callable[[int, int, Result], None] | None = None,
        faults: tuple[str, ...] = (), random_faults: bool = False,
        scheduler: str | None = None, out: ResultsFile | None = None,
        sensing: bool = True) -> dict:
    """The Monte Carlo report; with `out`, each trial's row is appended to it as the trial
    finishes, and the trials already in it (a resumed file) are not run again."""
    drawn = draw(seed, trials, faults, random_faults, sensing)
    tasks = [(*trial_configs(config, sim, t), t.scenario) for t in drawn]
    rows, resumed = run_rows(tasks, [f"trial={t.index}" for t in drawn],
                             [trial_inputs(t) for t in drawn],
                             figures, jobs, scheduler, out,
                             progress)
    report = summarise(rows, seed)
    report["resumed"] = resumed
    return report


def summarise(rows: list[dict], seed: int) -> dict:
    classes = Counter(r["class"] for r in rows)
    lo, hi = wilson(classes["success"], len(rows))
    landed = [r for r in rows if r["class"] == "success"]
    worst = sorted(landed, key=lambda r: -r["touchdown_normal_speed_mps"])[:5]
    return {
        "trials": len(rows), "seed": seed,
        **{name: classes[name] for name in CLASSES},
        "success_rate": classes["success"] / len(rows) if rows else 0.0,
        "success_ci95": [lo, hi],
        "outcomes": dict(Counter(r["outcome"] for r in rows)),
        "by_sensing": by_sensing(rows),
        "worst_touchdowns": worst,
        "failures": [r for r in rows if r["class"] != "success"],
        "rows": rows,
    }


def by_sensing(rows: list[dict]) -> dict:
    """{"odometry": {mode: [successes, trials]}, "platform_localisation": {...}} over the
    rows that drew them (empty when none did)."""
    out: dict = {}
    for key in ("odometry", "platform_localisation"):
        counts: dict = {}
        for r in rows:
            if key in r:
                cell = counts.setdefault(r[key], [0, 0])
                cell[0] += r["class"] == "success"
                cell[1] += 1
        if counts:
            out[key] = dict(sorted(counts.items()))
    return out


def format_report(report: dict) -> str:
    resumed = (f" ({report['resumed']} of them from the resumed file)"
               if report.get("resumed") else "")
    lines = [f"trials {report['trials']} (seed {report['seed']}){resumed}: success "
             f"{report['success']} ({100 * report['success_rate']:.1f} %, 95 % CI "
             f"{100 * report['success_ci95'][0]:.1f}-{100 * report['success_ci95'][1]:.1f} %), "
             f"safe aborts {report['safe_abort']}, failed {report.get('failed', 0)}, "
             f"unsafe {report['unsafe']}",
             "outcomes:"]
    width = max(report["outcomes"].values(), default=1)
    for name, count in sorted(report["outcomes"].items(), key=lambda kv: -kv[1]):
        bar = "#" * max(1, round(40 * count / width))
        lines.append(f"  {name:<14s} {count:5d}  {bar}")
    for key, counts in report.get("by_sensing", {}).items():
        cells = ", ".join(f"{mode} {ok}/{n} ({100 * wilson(ok, n)[0]:.0f}-"
                          f"{100 * wilson(ok, n)[1]:.0f} %)" for mode, (ok, n) in counts.items())
        lines.append(f"success by {key}: {cells}")
    lines.append("worst touchdowns (by normal speed):")
    for r in report["worst_touchdowns"]:
        lines.append(f"  trial {r['trial']:4d}  {r['platform_speed_mps']:.2f} m/s  normal "
                     f"{r['touchdown_normal_speed_mps']:.2f} m/s  pitch error "
                     f"{r['pitch_error_deg']:.2f} deg  offset {r['touchdown_offset_m']:.3f} m")
    if report["failures"]:
        lines.append("failures:")
        for r in report["failures"][:20]:
            sensing = (f"odometry {r['odometry']}, AGV {r['platform_localisation']}  "
                       if "odometry" in r else "")
            lines.append(f"  trial {r['trial']:4d}  {r['platform_speed_mps']:.2f} m/s  "
                         f"{sensing}{' '.join(r['faults']) or 'no fault'}  {r['class']}: "
                         f"{r['outcome']}: {r['reason']}")
    return "\n".join(lines)
