"""The Eq. 24 ablation: the drone camera's detections along the approach with the deck's
visual servo (deck_control/servo) on and off, same worlds, same seeds. Cases where the
level deck's tag is seen at grazing angles (~80 deg from its normal): Table I's 2.0 m/s run
from 16 m behind and 3 m up, a 1.0 m/s run from 10 m behind and 2 m up, and the 1.5 m/s
run from (-5, 0, 5) on a class C lane (the chassis jolts; the deck holds its attitude in
the world). Scored against truth (experiments/camera_log.py): per frame the viewing angle,
the range, in view or not, detected or not, the pose error."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import Config, SimConfig, with_world
from coop_landing.experiments.scenario import Result, Scenario
from coop_landing.sim.camera_mode import CameraMode


@dataclass(frozen=True)
class Case:
    label: str
    speed_m_s: float
    start: tuple[float, float, float]
    lane: str


CASES = (
    Case("2.0 m/s from (-16, 0, 3), flat", 2.0, (-16.0, 0.0, 3.0), "flat"),
    Case("1.0 m/s from (-10, 0, 2), flat", 1.0, (-10.0, 0.0, 2.0), "flat"),
    Case("1.5 m/s from (-5, 0, 5), class C", 1.5, (-5.0, 0.0, 5.0), "C"),
)
RANGE_BINS_M = np.array([0.5, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 17.0])
GRAZING_DEG = 70.0      # beyond this the level deck's tag is rarely detected


def tasks(config: Config, sim: SimConfig, seeds: int, camera: CameraMode):
    """(task, case, servo on) for each case x servo on/off x seed; a task is run_tasks'
    (config, sim, scenario); servo off is the no_eq24 ablation (guidance/ablations.py)."""
    out = []
    for case in CASES:
        world = with_world(sim, lane=case.lane)
        for servo in (True, False):
            for seed in range(seeds):
                out.append(((config, world, Scenario(case.speed_m_s, case.start, camera, seed,
                                                     method="proposed" if servo
                                                     else "no_eq24")),
                            case, servo))
    return out


@dataclass(frozen=True)
class Summary:
    """Per case and servo setting, over its seeds: landings, in-view frames, detections
    (all, and of frames beyond GRAZING_DEG from the tag normal), the first detection's range
    and time, the median pose error of detections beyond 4 m."""

    landed: int
    runs: int
    in_view: int
    detected: int
    grazing_in_view: int
    grazing_detected: int
    first_range_m: float
    first_t_s: float
    far_error_m: float


def summarise(results: list[Result]) -> Summary:
    samples = [s for r in results for s in r.camera_log]
    seen = [s for s in samples if s.in_view]
    grazing = [s for s in seen if s.view_angle_deg > GRAZING_DEG]
    firsts = [next((s for s in r.camera_log if s.detected), None) for r in results]
    firsts = [s for s in firsts if s is not None]
    far = [s.error_m for s in seen if s.detected and s.range_m > 4.0]
    return Summary(sum(r.success for r in results), len(results), len(seen),
                   sum(s.detected for s in seen), len(grazing),
                   sum(s.detected for s in grazing),
                   float(np.median([s.range_m for s in firsts])) if firsts else math.nan,
                   float(np.median([s.t for s in firsts])) if firsts else math.nan,
                   float(np.median(far)) if far else math.nan)


def binned(results: list[Result]) -> dict[str, np.ndarray]:
    """By range bin (RANGE_BINS_M) over the in-view frames: the detection rate, the median
    viewing angle [deg], the median pose error [m] (NaN where nothing)."""
    seen = [s for r in results for s in r.camera_log if s.in_view]
    rng = np.array([s.range_m for s in seen])
    idx = np.digitize(rng, RANGE_BINS_M) - 1
    n = len(RANGE_BINS_M) - 1
    rate, view, error = np.full(n, np.nan), np.full(n, np.nan), np.full(n, np.nan)
    for k in range(n):
        chunk = [s for s, i in zip(seen, idx, strict=True) if i == k]
        if not chunk:
            continue
        rate[k] = np.mean([s.detected for s in chunk])
        view[k] = np.median([s.view_angle_deg for s in chunk])
        errs = [s.error_m for s in chunk if s.detected]
        error[k] = np.median(errs) if errs else np.nan
    centres = 0.5 * (RANGE_BINS_M[1:] + RANGE_BINS_M[:-1])
    return {"range_m": centres, "rate": rate, "view_deg": view, "error_m": error}


def table(summaries: dict) -> str:
    """summaries: {(case label, servo): Summary} as printed lines."""
    lines = ["case                                servo  landed  in view  detected  "
             ">70deg: seen  det.  first det. [m, s]  pose err >4 m [m]"]
    for (label, servo), s in summaries.items():
        lines.append(f"{label:<36}{'on ' if servo else 'off'}    {s.landed}/{s.runs}    "
                     f"{s.in_view:6d}  {s.detected:8d}  {s.grazing_in_view:11d}  "
                     f"{s.grazing_detected:4d}  {s.first_range_m:6.2f}, {s.first_t_s:5.2f}"
                     f"      {s.far_error_m:.3f}")
    return "\n".join(lines)
