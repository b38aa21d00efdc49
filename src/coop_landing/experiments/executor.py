"""Where trials run: this process, a pool of local processes, or a Dask cluster.

A trial is a pure function of (config, sim config, scenario): `pool.run_safely` builds its
own world and returns a Result (a run that raises comes back as an error Result). So a
trial gives the same Result wherever it runs, and an executor only decides where and in
which order they finish; `on_result(index, result)` is called in the caller's process as
each one finishes, which is where results are streamed to a file.

Dask (`scheduler` = tcp://HOST:PORT): each trial is one task. A trial runs only on a
worker with the client's code (provenance.code_digest) and one thread (`dask worker
--nthreads 1`: one world per process, as the local pool has it), checked inside the task,
so a worker that joins later is held to it too; a worker that fails the check ends the run
with SchedulerError. A worker that dies mid-trial loses nothing: the scheduler runs the task
again on another worker. A trial that has lost `distributed.scheduler.allowed-failures` + 1
workers (KilledWorker), a cluster with no worker for WORKER_WAIT_S, or a lost scheduler end
the run with SchedulerError too: the trials finished by then have been handed to on_result,
the others are not results (`--resume` runs them). Without a scheduler, local processes
(`multiprocessing`, spawn), as before.
"""
from __future__ import annotations

import contextlib
import multiprocessing
import re
import time
from collections.abc import Callable, Iterable, Sequence

from coop_landing.experiments.pool import Task, run_safely
from coop_landing.experiments.provenance import code_digest
from coop_landing.experiments.scenario import Result

OnResult = Callable[[int, Result], None]
CONNECT_TIMEOUT_S = 5.0
WORKER_WAIT_S = 30.0
POLL_S = 10.0
ADDRESS = re.compile(r"tcp://([A-Za-z0-9._\-]+|\[[0-9A-Fa-f:.%a-z]+\]):(\d{1,5})")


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
    match = ADDRESS.fullmatch(scheduler)
    if match is None or not 1 <= int(match.group(2)) <= 65535:
        raise SchedulerError(f"--scheduler {scheduler!r}: expected tcp://HOST:PORT, "
                             "PORT in 1..65535")


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return f"{type(exc).__name__}: {text.splitlines()[0]}" if text else type(exc).__name__


class WorkerUnfitError(Exception):
    """Raised inside a task on a worker that must not run trials (pickled to the client)."""


def run_checked(digest: str, config, sim, scenario, keep_trace: bool = False) -> Result:
    """The task: run_safely, on a worker with one thread and the client's code only."""
    from distributed import get_worker

    worker = get_worker()
    threads = worker.state.nthreads
    if threads != 1:
        raise WorkerUnfitError(f"worker {worker.address} runs {threads} threads; each trial needs "
                          "a process of its own (dask worker --nthreads 1)")
    ours = code_digest()
    if ours != digest:
        raise WorkerUnfitError(f"worker {worker.address} runs other code (source digest {ours}, "
                          f"the client's {digest})")
    return run_safely(config, sim, scenario, keep_trace=keep_trace)


def connect(scheduler: str, as_default: bool = False):
    """A distributed.Client on `scheduler` with a worker, or SchedulerError saying why not.
    as_default: the process's default client (distributed.wait needs one)."""
    check_address(scheduler)
    try:
        from distributed import Client
    except ImportError as exc:      # requirements.txt pins it; a broken venv says so
        raise SchedulerError(f"--scheduler needs the 'distributed' package ({exc})") from None
    try:
        client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s", set_as_default=as_default)
    except (OSError, TimeoutError, ValueError, TypeError) as exc:
        raise SchedulerError(f"--scheduler {scheduler}: cannot reach a Dask scheduler "
                             f"within {CONNECT_TIMEOUT_S:.0f} s ({_first_line(exc)})") from None
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_S)
    except (OSError, TimeoutError) as exc:
        client.close()
        raise SchedulerError(f"--scheduler {scheduler}: no worker joined within "
                             f"{WORKER_WAIT_S:.0f} s ({_first_line(exc)})") from None
    return client


def _workers(client) -> int:
    """Workers the scheduler has now (asks the scheduler: a lost one raises OSError)."""
    return len(client.scheduler_info()["workers"])


def _run_dask(tasks: Sequence[Task], todo: list[int], on_result: OnResult, scheduler: str,
              keep_trace: bool) -> None:
    from concurrent.futures import CancelledError

    from distributed import wait

    client = connect(scheduler, as_default=True)
    with contextlib.closing(client):
        digest = code_digest()
        index = {}
        for i in todo:
            # pure=False: every submission runs (a resumed sweep re-runs nothing by choice,
            # not by Dask's cache); the key names the trial on the dashboard.
            future = client.submit(run_checked, digest, *tasks[i], keep_trace=keep_trace,
                                   key=f"trial-{i}-{_token()}", pure=False)
            index[future] = i
        pending, lost, idle_since = set(index), 0, None
        while pending:
            try:
                done, pending = wait(pending, timeout=POLL_S, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done = set()
            except (CancelledError, OSError) as exc:      # the cluster cancelled them
                raise SchedulerError(f"--scheduler {scheduler}: lost the scheduler with "
                                     f"{len(pending)} trials not finished "
                                     f"({_first_line(exc)})") from None
            if not done:       # nothing finished for POLL_S: is anyone working?
                try:
                    workers = _workers(client)
                except (OSError, TimeoutError) as exc:
                    raise SchedulerError(f"--scheduler {scheduler}: lost the scheduler with "
                                         f"{len(pending)} trials not finished "
                                         f"({_first_line(exc)})") from None
                now = time.monotonic()
                idle_since = (idle_since or now) if workers == 0 else None
                if idle_since is not None and now - idle_since > WORKER_WAIT_S:
                    raise SchedulerError(f"--scheduler {scheduler}: no worker for "
                                         f"{WORKER_WAIT_S:.0f} s with {len(pending)} trials "
                                         "not finished")
                continue
            for future in done:
                i = index.pop(future)      # no reference left: the client lets it go
                try:
                    result = future.result()
                except WorkerUnfitError as exc:
                    raise SchedulerError(f"--scheduler {scheduler}: {exc}") from None
                except (CancelledError, OSError) as exc:    # the cluster, not the trial
                    raise SchedulerError(f"--scheduler {scheduler}: lost the scheduler with "
                                         f"{len(pending) + len(done)} trials not finished "
                                         f"({_first_line(exc)})") from None
                except Exception:  # noqa: BLE001 - KilledWorker, NoWorkerError: not a result
                    lost += 1
                    continue
                future.release()
                on_result(i, result)
        if lost:
            raise SchedulerError(f"--scheduler {scheduler}: {lost} trials lost their worker "
                                 "again and again (KilledWorker) and have no result; the "
                                 "others are done (--resume runs those again)")


def _token() -> str:
    import uuid

    return uuid.uuid4().hex[:12]
