"""Where trials run: this process, a pool of local processes, or a Dask cluster.

A trial is a pure function of (config, sim config, scenario): `pool.run_safely` builds its
own world and returns a Result (a run that raises comes back as an error Result). So a
trial gives the same Result wherever it runs, and an executor only decides where and in
which order they finish; `on_result(index, result)` is called in the caller's process as
each one finishes, which is where results are streamed to a file.

Dask (`scheduler` = an address such as tcp://10.0.0.5:8786): each trial is one task. A
worker that dies mid-trial loses nothing: the scheduler runs the task again on another
worker. A trial that has killed `distributed.scheduler.allowed-failures` + 1 workers (a
trial that crashes its process) comes back as an error Result naming that, not as a
crashed sweep. Without a scheduler, local processes (`multiprocessing`, spawn) as before:
measured against a local Dask cluster of the same size in docs/RESULTS.md ("Sweeps").
"""
from __future__ import annotations

import contextlib
import multiprocessing
from collections.abc import Callable, Iterable, Sequence

from coop_landing.experiments.pool import Task, run_safely  # noqa: F401 (Task: the type)
from coop_landing.experiments.scenario import Result, failed_result

OnResult = Callable[[int, Result], None]
CONNECT_TIMEOUT_S = 5.0


class SchedulerError(Exception):
    """The Dask scheduler cannot be reached (or is not a scheduler): one line for the user."""


def run_indexed(tasks: Sequence[Task], indices: Iterable[int], on_result: OnResult,
                jobs: int = 1, scheduler: str | None = None, keep_trace: bool = False) -> None:
    """Run tasks[i] for each i in `indices`; on_result(i, result) as each finishes."""
    todo = list(indices)
    if not todo:
        return
    if scheduler is not None:
        _run_dask(tasks, todo, on_result, scheduler, keep_trace)
    elif jobs <= 1 or len(todo) <= 1:
        for i in todo:
            on_result(i, run_safely(*tasks[i], keep_trace=keep_trace))
    else:
        context = multiprocessing.get_context("spawn")
        with context.Pool(min(jobs, len(todo)), maxtasksperchild=25) as pool:
            for i, result in pool.imap_unordered(
                    _indexed, [(i, tasks[i], keep_trace) for i in todo]):
                on_result(i, result)


def _indexed(item: tuple[int, Task, bool]) -> tuple[int, Result]:
    return item[0], run_safely(*item[1], keep_trace=item[2])


def connect(scheduler: str):
    """A distributed.Client on `scheduler`, or SchedulerError saying why not."""
    try:
        from distributed import Client
    except ImportError as exc:      # requirements.txt pins it; a broken venv says so
        raise SchedulerError(f"--scheduler needs the 'distributed' package ({exc})") from None
    try:
        return Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SchedulerError(f"--scheduler {scheduler}: cannot reach a Dask scheduler "
                             f"within {CONNECT_TIMEOUT_S:.0f} s ({type(exc).__name__}: "
                             f"{str(exc).splitlines()[0] if str(exc) else 'no detail'})"
                             ) from None


def _run_dask(tasks: Sequence[Task], todo: list[int], on_result: OnResult, scheduler: str,
              keep_trace: bool) -> None:
    from distributed import as_completed

    client = connect(scheduler)
    with contextlib.closing(client):
        index = {}
        futures = []
        for i in todo:
            # pure=False: every submission runs (a resumed sweep re-runs nothing by choice,
            # not by Dask's cache); the key names the trial on the dashboard.
            future = client.submit(run_safely, *tasks[i], keep_trace=keep_trace,
                                   key=f"trial-{i}-{_token()}", pure=False)
            index[future.key] = i
            futures.append(future)
        for future in as_completed(futures, loop=client.loop):
            i = index[future.key]
            try:
                result = future.result()
            except Exception as exc:   # KilledWorker and the like: a row, not a crash
                result = failed_result(f"exception on the cluster: {type(exc).__name__}: "
                                       f"{str(exc).splitlines()[0] if str(exc) else ''}")
            future.release()
            on_result(i, result)


def _token() -> str:
    import uuid

    return uuid.uuid4().hex[:12]
