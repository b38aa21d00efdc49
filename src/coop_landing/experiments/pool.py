"""Many independent landings, in this process or spread over worker processes.

Each worker builds its own world (PyBullet client, MAVLink port, planner); results come
back in the order of the scenarios. A run that raises is returned as an error Result
naming the exception, so one bad run never loses a table or a Monte Carlo batch.
"""
from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence

from coop_landing.config import Config, SimConfig
from coop_landing.experiments.scenario import Result, Scenario, failed_result

Task = tuple[Config, SimConfig, Scenario]


def run_safely(config: Config, sim: SimConfig, scenario: Scenario,
               keep_trace: bool = False) -> Result:
    from coop_landing.experiments.runner import run_landing  # the worker's heavy part

    try:
        result = run_landing(config, sim, scenario)
    except Exception as exc:  # recorded, counted and reported; never silent
        return failed_result(f"exception: {type(exc).__name__}: {exc}")
    if not keep_trace:
        result.trace = {}      # results cross processes small unless a plot needs them
    return result


def run_many(config: Config, sim: SimConfig, scenarios: Sequence[Scenario], jobs: int = 1,
             progress: Callable[[int, int, Result], None] | None = None,
             keep_trace: bool = False) -> list[Result]:
    """Results in the order of `scenarios`; `progress(done, total, result)` after each."""
    return run_tasks([(config, sim, s) for s in scenarios], jobs, progress, keep_trace)


def run_tasks(tasks: Sequence[Task], jobs: int = 1,
              progress: Callable[[int, int, Result], None] | None = None,
              keep_trace: bool = False) -> list[Result]:
    """Each task its own configuration; results in the order of `tasks`."""
    total = len(tasks)
    out: list[Result | None] = [None] * total
    if jobs <= 1 or total <= 1:
        for i, task in enumerate(tasks):
            out[i] = run_safely(*task, keep_trace=keep_trace)
            if progress:
                progress(i + 1, total, out[i])
        return out
    context = multiprocessing.get_context("spawn")
    with context.Pool(min(jobs, total), maxtasksperchild=25) as pool:
        for done, (i, result) in enumerate(
                pool.imap_unordered(_indexed, [(i, t, keep_trace) for i, t in
                                               enumerate(tasks)]), start=1):
            out[i] = result
            if progress:
                progress(done, total, result)
    return out


def _indexed(item: tuple[int, Task, bool]) -> tuple[int, Result]:
    return item[0], run_safely(*item[1], keep_trace=item[2])
