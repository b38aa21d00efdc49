"""`coop-landing montecarlo`: randomised landings of the cooperative method (see
experiments/montecarlo.py for what is drawn and how outcomes are classified), on local
processes or a Dask cluster, each trial's row streamed to --out as it finishes, with a
progress bar on stderr."""
from __future__ import annotations

import argparse

from coop_landing.commands.common import (
    UsageError,
    add_fault_option,
    add_jobs_option,
    add_results_file_options,
    check_jobs,
    fault_specs,
    results_file,
    user_errors,
    write_json,
)
from coop_landing.commands.progress import ProgressBar
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--trials", type=int, required=True, metavar="N")
    parser.add_argument("--seed", type=int, default=0)
    add_jobs_option(parser)
    add_results_file_options(parser)
    parser.add_argument("--json", metavar="FILE|-", help="write the report as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_fault_option(parser, "inject this fault in every trial (repeatable)")
    parser.add_argument("--random-faults", action="store_true",
                        help="add one fault per trial, drawn from the catalogue")
    parser.add_argument("--fixed-sensing", action="store_true",
                        help="the drone's odometry and the AGV's fix as configured, not "
                        "drawn (the Monte Carlo before session 17)")


def run(args: argparse.Namespace) -> int:
    if not 1 <= args.trials <= 100000:
        raise UsageError(f"--trials: {args.trials} is outside [1, 100000]")
    if args.seed < 0:
        raise UsageError(f"--seed: {args.seed} must be >= 0")
    from coop_landing.experiments import montecarlo
    faults = fault_specs(args)
    config, sim = load_config(args.config_dir), load_sim_config(args.config_dir)
    check_jobs(args)
    sensing = not args.fixed_sensing
    out = results_file(args, montecarlo.header(config, sim, args.seed, faults,
                                               args.random_faults, sensing))
    with user_errors():
        report = montecarlo.run(config, sim, args.trials, args.seed, args.jobs,
                                ProgressBar.for_args(args), faults, args.random_faults,
                                scheduler=args.scheduler, out=out, sensing=sensing)
    if args.json != "-":
        print(montecarlo.format_report(report))
    write_json(report, args.json)
    return 0 if report["unsafe"] == 0 else 1
