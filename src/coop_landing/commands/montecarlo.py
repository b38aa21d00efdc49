"""`coop-landing montecarlo`: randomised landings of the cooperative method (see
experiments/montecarlo.py for what is drawn and how outcomes are classified), in parallel
over processes, with a progress bar on stderr."""
from __future__ import annotations

import argparse
import sys
import time

from coop_landing.commands.common import (
    UsageError,
    add_fault_option,
    add_jobs_option,
    check_jobs,
    fault_specs,
    write_json,
)
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--trials", type=int, required=True, metavar="N")
    parser.add_argument("--seed", type=int, default=0)
    add_jobs_option(parser)
    parser.add_argument("--json", metavar="FILE|-", help="write the report as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_fault_option(parser, "inject this fault in every trial (repeatable)")
    parser.add_argument("--random-faults", action="store_true",
                        help="add one fault per trial, drawn from the catalogue")


class ProgressBar:
    def __init__(self, stream, enabled: bool) -> None:
        self.stream, self.enabled = stream, enabled
        self.started = time.monotonic()
        self.failures = 0

    def __call__(self, done: int, total: int, result) -> None:
        self.failures += not result.success
        if not self.enabled:
            return
        width = 30
        filled = round(width * done / total)
        elapsed = time.monotonic() - self.started
        eta = elapsed / done * (total - done)
        self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}  "
                          f"not landed {self.failures}  {elapsed:.0f} s, eta {eta:.0f} s ")
        if done == total:
            self.stream.write("\n")
        self.stream.flush()


def run(args: argparse.Namespace) -> int:
    if not 1 <= args.trials <= 100000:
        raise UsageError(f"--trials: {args.trials} is outside [1, 100000]")
    check_jobs(args)
    if args.seed < 0:
        raise UsageError(f"--seed: {args.seed} must be >= 0")
    from coop_landing.experiments import montecarlo
    faults = fault_specs(args)

    bar = ProgressBar(sys.stderr, not args.no_progress and args.json != "-")
    report = montecarlo.run(load_config(args.config_dir), load_sim_config(args.config_dir),
                            args.trials, args.seed, args.jobs, bar, faults,
                            args.random_faults)
    if args.json != "-":
        print(montecarlo.format_report(report))
    write_json(report, args.json)
    return 0 if report["unsafe"] == 0 else 1
