"""The progress bar of the long commands (montecarlo, sweep, table, faults): done/total,
the rate, the elapsed time and an ETA from the rate of this run's own trials (a resumed
run's earlier trials do not count toward the rate). On stderr, and only when stdout is a
terminal and the report is not going to stdout as JSON (`--json -`)."""
from __future__ import annotations

import sys
import time


class ProgressBar:
    def __init__(self, stream=None, enabled: bool = True, label: str = "not landed") -> None:
        self.stream = sys.stderr if stream is None else stream
        self.enabled = enabled
        self.label = label
        self.started = time.monotonic()
        self.failures = 0

    @classmethod
    def for_args(cls, args, label: str = "not landed") -> ProgressBar:
        quiet = getattr(args, "no_progress", False) or getattr(args, "json", None) == "-"
        return cls(sys.stderr, not quiet and sys.stdout.isatty(), label)

    def __call__(self, done: int, total: int, result) -> None:
        self.failures += not result.success
        if not self.enabled or total <= 0:
            return
        width = 30
        filled = round(width * done / total)
        elapsed = time.monotonic() - self.started
        rate = done / elapsed if elapsed > 0 else 0.0
        eta = (total - done) / rate if rate > 0 else float("inf")
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}  "
                          f"{self.label} {self.failures}  {rate * 60:.1f}/min  "
                          f"{elapsed:.0f} s, eta {eta:.0f} s ")
        if done == total:
            self.stream.write("\n")
        self.stream.flush()
