"""A grid sweep: every combination of the axes' values, `seeds` landings each, the success
rate of each cell with its 95 % Wilson interval.

Axes (the conditions Monte Carlo draws at random, here set): platform_speed [m/s],
radio_latency [s], radio_loss [-], camera_noise [grey levels], gust_std [m/s]. An axis not
in the grid keeps the configured value (config/*.yaml); the platform speed then is
DEFAULT_SPEED_M_S. Every landing starts at Monte Carlo's nominal start [-5, 0, 5] with the
fast camera; landing `s` of every cell uses the same scenario seed (camera noise, radio
and gust streams), so cells differ by their conditions, not by their luck.

A trial is a pure function of (config, cell, seed): its key names both
("platform_speed=1.3,radio_latency=0.05,seed=2"), its row carries its inputs and figures,
and a results file written by one sweep resumes it (experiments/results_file.py).
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import statistics
from collections.abc import Callable
from pathlib import Path

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.experiments.montecarlo import START, figures, wilson
from coop_landing.experiments.provenance import code_digest
from coop_landing.experiments.results_file import ResultsFile, digest
from coop_landing.experiments.scenario import Result, Scenario
from coop_landing.experiments.trial_rows import run_rows
from coop_landing.faults.spec import with_conditions
from coop_landing.sim.camera_mode import CameraMode

DEFAULT_SPEED_M_S = 1.3
MAX_VALUES_PER_AXIS = 100
MAX_TRIALS = 100000


@dataclasses.dataclass(frozen=True)
class Axis:
    name: str
    unit: str
    low: float                  # allowed range, inclusive
    high: float


AXES = {a.name: a for a in (
    Axis("platform_speed", "m/s", 0.05, 5.0),
    Axis("radio_latency", "s", 0.0, 2.0),
    Axis("radio_loss", "-", 0.0, 0.95),
    Axis("camera_noise", "grey levels", 0.0, 64.0),
    Axis("gust_std", "m/s", 0.0, 5.0),
)}


class GridError(Exception):
    """A grid that cannot be swept: one line naming the axis and what is wrong."""


def parse_axis(text: str) -> tuple[str, tuple[float, ...]]:
    """'NAME=LO:HI:N' (N values from LO to HI) or 'NAME=V1,V2,...'."""
    name, sep, values = text.partition("=")
    name = name.strip()
    if not sep:
        raise GridError(f"--grid {text!r}: expected AXIS=VALUES (AXIS one of "
                        f"{', '.join(AXES)})")
    if name not in AXES:
        raise GridError(f"--grid {text!r}: unknown axis {name!r} (known: {', '.join(AXES)})")
    axis = AXES[name]
    try:
        if ":" in values:
            parts = values.split(":")
            if len(parts) != 3:
                raise GridError(f"--grid {text!r}: a range is LO:HI:N")
            lo, hi, count = float(parts[0]), float(parts[1]), parts[2]
            if not count.strip().isdigit():
                raise GridError(f"--grid {text!r}: N in LO:HI:N must be a whole number, "
                                f"got {count!r}")
            n = int(count)
            if n < 1:
                raise GridError(f"--grid {text!r}: the range is empty (N = {n})")
            if n > MAX_VALUES_PER_AXIS:
                raise GridError(f"--grid {text!r}: {n} values, at most {MAX_VALUES_PER_AXIS}")
            if n > 1 and not hi > lo:
                raise GridError(f"--grid {text!r}: the range is empty (HI must exceed LO)")
            if n == 1 and hi != lo:
                raise GridError(f"--grid {text!r}: one value from LO to HI is ambiguous "
                                "(give LO:LO:1, or a list)")
            grid = tuple(float(v) for v in np.linspace(lo, hi, n))
        else:
            grid = tuple(float(v) for v in values.split(",") if v.strip())
            if not grid:
                raise GridError(f"--grid {text!r}: no values")
    except ValueError:
        raise GridError(f"--grid {text!r}: values must be numbers") from None
    if len(grid) > MAX_VALUES_PER_AXIS:
        raise GridError(f"--grid {text!r}: {len(grid)} values, at most "
                        f"{MAX_VALUES_PER_AXIS}")
    for v in grid:
        if not math.isfinite(v) or not axis.low <= v <= axis.high:
            raise GridError(f"--grid {text!r}: {v:g} is outside [{axis.low:g}, "
                            f"{axis.high:g}] {axis.unit}")
    rounded = tuple(round(v, 6) for v in grid)          # values kept to 1e-6
    if len(set(rounded)) != len(rounded):
        raise GridError(f"--grid {text!r}: a value is repeated (values are kept to 1e-6)")
    return name, rounded


def parse_grid(texts: list[str]) -> dict[str, tuple[float, ...]]:
    grid: dict[str, tuple[float, ...]] = {}
    for text in texts:
        name, values = parse_axis(text)
        if name in grid:
            raise GridError(f"--grid: axis {name!r} given twice")
        grid[name] = values
    if not grid:
        raise GridError("--grid: at least one axis")
    return grid


@dataclasses.dataclass(frozen=True)
class Trial:
    index: int
    cell: tuple[tuple[str, float], ...]      # (axis, value) in the grid's order
    seed: int                                # 0 .. seeds-1 within the cell

    @property
    def key(self) -> str:
        return ",".join(f"{a}={v!r}" for a, v in self.cell) + f",seed={self.seed}"


def trials(grid: dict[str, tuple[float, ...]], seeds: int) -> list[Trial]:
    cells = itertools.product(*[[(a, v) for v in values] for a, values in grid.items()])
    out = []
    for cell in cells:
        for s in range(seeds):
            out.append(Trial(len(out), tuple(cell), s))
    return out


def scenario_seed(base_seed: int, seed: int) -> int:
    return base_seed * 100003 + seed


def task(config: Config, sim: SimConfig, trial: Trial, base_seed: int):
    values = dict(trial.cell)
    config, sim = with_conditions(config, sim, radio_loss=values.get("radio_loss"),
                                  radio_latency_s=values.get("radio_latency"),
                                  camera_noise=values.get("camera_noise"),
                                  gust_std_m_s=values.get("gust_std"))
    scenario = Scenario(values.get("platform_speed", DEFAULT_SPEED_M_S), tuple(START),
                        CameraMode.FAST, seed=scenario_seed(base_seed, trial.seed))
    return config, sim, scenario


def trial_inputs(trial: Trial, base_seed: int) -> dict:
    speed = dict(trial.cell).get("platform_speed", DEFAULT_SPEED_M_S)
    return {**dict(trial.cell), "seed": trial.seed, "platform_speed_mps": speed,
            "scenario_seed": scenario_seed(base_seed, trial.seed),
            "start": [float(c) for c in START], "camera": CameraMode.FAST.value}


def header(config: Config, sim: SimConfig, grid: dict, base_seed: int) -> dict:
    """The sweep a results file belongs to (the seed count is not in it: landing s of a
    cell is the same for any count, so a resumed sweep may ask for more seeds)."""
    return {"command": "sweep", "grid": {a: list(v) for a, v in grid.items()},
            "seed": base_seed, "config": digest(config, sim), "code": code_digest()}


def run(config: Config, sim: SimConfig, grid: dict[str, tuple[float, ...]], seeds: int,
        base_seed: int = 0, jobs: int = 1, scheduler: str | None = None,
        out: ResultsFile | None = None,
        progress: Callable[[int, int, Result], None] | None = None) -> dict:
    todo = trials(grid, seeds)
    if len(todo) > MAX_TRIALS:
        raise GridError(f"--grid x --seeds: {len(todo)} trials, at most {MAX_TRIALS}")
    rows, resumed = run_rows([task(config, sim, t, base_seed) for t in todo],
                             [t.key for t in todo], [trial_inputs(t, base_seed) for t in todo],
                             figures, jobs, scheduler, out,
                             progress)
    return summarise(grid, seeds, base_seed, rows, resumed)


def _cell_stats(rows: list[dict]) -> dict:
    n = len(rows)
    success = sum(r["class"] == "success" for r in rows)
    lo, hi = wilson(success, n)
    times = [r["landing_time_s"] for r in rows if r["class"] == "success"]
    return {"trials": n, "success": success,
            "safe_abort": sum(r["class"] == "safe_abort" for r in rows),
            "failed": sum(r["class"] == "failed" for r in rows),
            "unsafe": sum(r["class"] == "unsafe" for r in rows),
            "success_rate": success / n if n else 0.0, "success_ci95": [lo, hi],
            "median_landing_time_s": statistics.median(times) if times else None}


def summarise(grid: dict, seeds: int, base_seed: int, rows: list[dict],
              resumed: int = 0) -> dict:
    axes = list(grid)
    cells = []
    for values in itertools.product(*grid.values()):
        mine = [r for r in rows if all(r[a] == v for a, v in zip(axes, values, strict=True))]
        cells.append({**dict(zip(axes, values, strict=True)), **_cell_stats(mine)})
    total = _cell_stats(rows)
    return {"grid": {a: list(v) for a, v in grid.items()}, "seeds": seeds, "seed": base_seed,
            "trials": len(rows), "resumed": resumed, "success": total["success"],
            "safe_abort": total["safe_abort"], "failed": total["failed"],
            "unsafe": total["unsafe"], "cells": cells, "rows": rows}


def format_report(report: dict) -> str:
    axes = list(report["grid"])
    resumed = f" ({report['resumed']} from the resumed file)" if report["resumed"] else ""
    lines = [f"sweep: {report['trials']} landings{resumed}, {report['seeds']} per cell; "
             f"success {report['success']}, safe aborts {report['safe_abort']}, "
             f"failed {report['failed']}, unsafe {report['unsafe']}",
             "  ".join(f"{a:>14s}" for a in axes)
             + "   success   rate  95 % CI        safe  failed  unsafe  median time"]
    for c in report["cells"]:
        lo, hi = c["success_ci95"]
        t = c["median_landing_time_s"]
        lines.append("  ".join(f"{c[a]:>14g}" for a in axes)
                     + f"   {c['success']:3d}/{c['trials']:<3d} {100 * c['success_rate']:5.1f} %"
                     + f"  {100 * lo:5.1f}-{100 * hi:5.1f} %  {c['safe_abort']:4d}  "
                     + f"{c['failed']:6d}  {c['unsafe']:6d}  "
                     + (f"{t:.2f} s" if t is not None else "-"))
    return "\n".join(lines)


def plot(report: dict, folder: Path) -> list[Path]:
    """One PNG per pair of axes (the success rate and the median landing time over the two,
    the other axes pooled), or one line plot with the intervals for a single axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    grid, rows = report["grid"], report["rows"]
    axes = list(grid)
    written = []
    if len(axes) == 1:
        a = axes[0]
        stats = [_cell_stats([r for r in rows if r[a] == v]) for v in grid[a]]
        rate = np.array([s["success_rate"] for s in stats])
        lo = np.array([s["success_ci95"][0] for s in stats])
        hi = np.array([s["success_ci95"][1] for s in stats])
        fig, ax = plt.subplots(figsize=(6, 4))
        ax.errorbar(grid[a], 100 * rate, yerr=[100 * (rate - lo), 100 * (hi - rate)],
                    marker="o", capsize=3)
        ax.set_xlabel(f"{a} [{AXES[a].unit}]")
        ax.set_ylabel("success [%] (95 % Wilson interval)")
        ax.set_ylim(-2, 102)
        ax.grid(True, alpha=0.3)
        ax.set_title(f"Sweep: {report['seeds']} landings per value")
        path = folder / f"sweep_{a}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return [path]
    for a, b in itertools.combinations(axes, 2):
        rate = np.zeros((len(grid[b]), len(grid[a])))
        count = np.zeros_like(rate, dtype=int)
        median = np.full_like(rate, np.nan)
        for i, vb in enumerate(grid[b]):
            for j, va in enumerate(grid[a]):
                s = _cell_stats([r for r in rows if r[a] == va and r[b] == vb])
                rate[i, j], count[i, j] = s["success_rate"], s["trials"]
                if s["median_landing_time_s"] is not None:
                    median[i, j] = s["median_landing_time_s"]
        fig, (left, right) = plt.subplots(
            1, 2, figsize=(1.8 * len(grid[a]) + 4.0, 0.8 * len(grid[b]) + 2.2))
        others = [x for x in axes if x not in (a, b)]
        pooled = f" (pooled over {', '.join(others)})" if others else ""
        rate_text = [[f"{100 * r:.0f}%\nn={c}" for r, c in zip(rr, cc, strict=True)]
                     for rr, cc in zip(rate, count, strict=True)]
        time_text = [["-" if np.isnan(m) else f"{m:.2f}" for m in mm] for mm in median]
        panels = ((left, 100 * rate, "RdYlGn", (0, 100), "success [%]", rate_text),
                  (right, median, "YlOrRd", (None, None), "median landing time [s]",
                   time_text))
        for ax, values, cmap, (lo, hi), label, text in panels:
            image = ax.imshow(values, origin="lower", cmap=cmap, vmin=lo, vmax=hi,
                              aspect="auto")
            for i in range(values.shape[0]):
                for j in range(values.shape[1]):
                    ax.text(j, i, text[i][j], ha="center", va="center", fontsize=7)
            ax.set_xticks(range(len(grid[a])), [f"{v:g}" for v in grid[a]])
            ax.set_yticks(range(len(grid[b])), [f"{v:g}" for v in grid[b]])
            ax.set_xlabel(f"{a} [{AXES[a].unit}]")
            ax.set_ylabel(f"{b} [{AXES[b].unit}]")
            ax.set_title(label.split(" [")[0] + pooled, fontsize=9)
            fig.colorbar(image, ax=ax, label=label)
        path = folder / f"sweep_{a}_{b}.png"
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written
