"""Many independent landings, results in the order of the scenarios, wherever they run
(experiments/executor.py: this process, local processes, a Dask cluster).

Each worker builds its own world (PyBullet client, MAVLink port, planner). A run that
raises is returned as an error Result naming the exception, so one bad run never loses a
table or a Monte Carlo batch.
"""
from __future__ import annotations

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
        result.camera_log = []
    return result


def run_many(config: Config, sim: SimConfig, scenarios: Sequence[Scenario], jobs: int = 1,
             progress: Callable[[int, int, Result], None] | None = None,
             keep_trace: bool = False, scheduler: str | None = None) -> list[Result]:
    """Results in the order of `scenarios`; `progress(done, total, result)` after each."""
    return run_tasks([(config, sim, s) for s in scenarios], jobs, progress, keep_trace,
                     scheduler)


def run_tasks(tasks: Sequence[Task], jobs: int = 1,
              progress: Callable[[int, int, Result], None] | None = None,
              keep_trace: bool = False, scheduler: str | None = None) -> list[Result]:
    """Each task its own configuration; results in the order of `tasks`."""
    from coop_landing.experiments.executor import run_indexed

    total = len(tasks)
    out: list[Result | None] = [None] * total
    finished = [0]

    def arrived(i: int, result: Result) -> None:
        out[i] = result
        finished[0] += 1
        if progress:
            progress(finished[0], total, result)

    run_indexed(tasks, range(total), arrived, jobs, scheduler, keep_trace)
    return out
