"""Trials to rows, streamed: the loop shared by `montecarlo` and `sweep`.

Each trial has a key (unique within the run), its inputs and a task; as a trial finishes its
row (inputs + figures) is appended to the results file when there is one, so a killed run
has lost no finished trial, and a resumed file's rows are taken as they are instead of
being run again (experiments/results_file.py refuses a row run with other inputs).
"""
from __future__ import annotations

from collections.abc import Callable, Sequence

from coop_landing.experiments.executor import run_indexed
from coop_landing.experiments.pool import Task
from coop_landing.experiments.results_file import ResultsFile, clean
from coop_landing.experiments.scenario import Result


def run_rows(tasks: Sequence[Task], keys: Sequence[str], inputs: Sequence[dict],
             figures_of: Callable[[Result], dict], jobs: int = 1,
             scheduler: str | None = None, out: ResultsFile | None = None,
             progress: Callable[[int, int, Result], None] | None = None
             ) -> tuple[list[dict], int]:
    """(rows in the order of `tasks`, how many came from the resumed file).

    progress(done, total, result) counts the trials run now, not the resumed ones."""
    rows: list[dict | None] = [None] * len(tasks)
    if out is not None:
        for i, key in enumerate(keys):
            known = out.known(key, inputs[i])
            if known is not None:
                rows[i] = {**known["inputs"], **known["figures"]}
    resumed = sum(r is not None for r in rows)
    to_run = len(tasks) - resumed
    ran = [0]

    def arrived(i: int, result: Result) -> None:
        figs = figures_of(result)
        if out is not None:
            written = out.append(keys[i], inputs[i], figs)
            rows[i] = {**written["inputs"], **written["figures"]}
        else:
            rows[i] = clean({**inputs[i], **figs})
        ran[0] += 1
        if progress:
            progress(ran[0], to_run, result)

    run_indexed(tasks, [i for i, r in enumerate(rows) if r is None], arrived, jobs,
                scheduler)
    return rows, resumed
