"""`coop-landing faults`: the whole fault catalogue, one row per fault: outcome, reason,
touchdown figures and whether the behaviour matched docs/FAULTS.md."""
from __future__ import annotations

import argparse

from coop_landing.commands.common import add_jobs_option, check_jobs, user_errors, write_json
from coop_landing.commands.progress import ProgressBar
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_jobs_option(parser)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="FILE|-", help="write the rows as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    check_jobs(args)
    from coop_landing.experiments import catalogue

    with user_errors():
        rows = catalogue.run(load_config(args.config_dir), load_sim_config(args.config_dir),
                             args.jobs, args.seed, args.scheduler,
                             ProgressBar.for_args(args, label="not landed"))
    if args.json != "-":
        print(catalogue.format_rows(rows))
    write_json({"seed": args.seed, "rows": rows}, args.json)
    return 0 if all(r["matched"] for r in rows) else 1
