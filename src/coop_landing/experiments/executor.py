"""Where trials run: this process, a pool of local processes, or a Dask cluster.

A trial is a pure function of (config, sim config, scenario): `pool.run_safely` builds its
own world and returns a Result (a run that raises comes back as an error Result). So a
trial gives the same Result wherever it runs, and an executor only decides where and in
which order they finish; `on_result(index, result)` is called in the caller's process as
each one finishes, which is where results are streamed to a file.

Dask (`scheduler` = tcp://HOST:PORT or tls://HOST:PORT): each trial is one task. The
workers must run the client's code (provenance.code_digest) and one thread each (`dask
worker --nthreads 1`: one world per process, as the local pool has it); otherwise, or with
no worker within WORKER_WAIT_S, the run does not start. A worker that dies mid-trial loses
nothing: the scheduler runs the task again on another worker. A trial that has killed
`distributed.scheduler.allowed-failures` + 1 workers (a trial that crashes its process)
comes back as an error Result naming that. Losing the scheduler itself ends the run with
SchedulerError: the trials finished by then have been handed to on_result, the others are
not results (a resumed run does them). Without a scheduler, local processes
(`multiprocessing`, spawn), as before.
"""
from __future__ import annotations

import contextlib
import multiprocessing
import re
from collections.abc import Callable, Iterable, Sequence

from coop_landing.experiments.pool import Task, run_safely
from coop_landing.experiments.provenance import code_digest
from coop_landing.experiments.scenario import Result, failed_result

OnResult = Callable[[int, Result], None]
CONNECT_TIMEOUT_S = 5.0
WORKER_WAIT_S = 30.0
ADDRESS = re.compile(r"^(tcp|tls)://([A-Za-z0-9.\-]+|\[[0-9A-Fa-f:.]+\]):(\d{1,5})$")


class SchedulerError(Exception):
    """The Dask cluster cannot run the trials (unreachable, lost, unfit): one line."""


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


def check_address(scheduler: str) -> None:
    match = ADDRESS.match(scheduler)
    if match is None or not 1 <= int(match.group(3)) <= 65535:
        raise SchedulerError(f"--scheduler {scheduler!r}: expected tcp://HOST:PORT "
                             "(or tls://HOST:PORT), PORT in 1..65535")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


def connect(scheduler: str):
    """A distributed.Client on `scheduler`, checked fit to run trials, or SchedulerError."""
    check_address(scheduler)
    try:
        from distributed import Client
    except ImportError as exc:      # requirements.txt pins it; a broken venv says so
        raise SchedulerError(f"--scheduler needs the 'distributed' package ({exc})") from None
    try:
        client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=False)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SchedulerError(f"--scheduler {scheduler}: cannot reach a Dask scheduler "
                             f"within {CONNECT_TIMEOUT_S:.0f} s ({_first_line(exc)})") from None
    try:
        _check_workers(client, scheduler)
    except BaseException:
        client.close()
        raise
    return client


def _check_workers(client, scheduler: str) -> None:
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except (TimeoutError, OSError) as exc:
        raise SchedulerError(f"--scheduler {scheduler}: no worker joined within "
                             f"{WORKER_WAIT_S:.0f} s ({_first_line(exc)})") from None
    threads = client.nthreads()
    many = {w: n for w, n in threads.items() if n != 1}
    if many:
        worker, n = next(iter(many.items()))
        raise SchedulerError(f"--scheduler {scheduler}: worker {worker} runs {n} threads; "
                             "each trial needs a process of its own (dask worker "
                             "--nthreads 1)")
    ours = code_digest()
    for worker, theirs in client.run(code_digest).items():
        if theirs != ours:
            raise SchedulerError(f"--scheduler {scheduler}: worker {worker} runs other code "
                                 f"(source digest {theirs}, here {ours})")


def _run_dask(tasks: Sequence[Task], todo: list[int], on_result: OnResult, scheduler: str,
              keep_trace: bool) -> None:
    from distributed import as_completed
    from distributed.client import FutureCancelledError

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
        left = len(futures)
        for future in as_completed(futures, loop=client.loop):
            i = index[future.key]
            try:
                result = future.result()
            except (FutureCancelledError, OSError) as exc:    # the cluster, not the trial
                raise SchedulerError(f"--scheduler {scheduler}: lost the cluster with "
                                     f"{left} trials not finished ({_first_line(exc)})"
                                     ) from None
            except Exception as exc:   # KilledWorker and the like: the trial's own row
                result = failed_result(f"exception on the cluster: {_first_line(exc)}")
            future.release()
            left -= 1
            on_result(i, result)


def _token() -> str:
    import uuid

    return uuid.uuid4().hex[:12]
