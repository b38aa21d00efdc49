"""`coop-landing faults`: the whole fault catalogue, one row per fault: outcome, reason,
touchdown figures and whether the behaviour matched docs/FAULTS.md."""
from __future__ import annotations

import argparse

from coop_landing.cli import UsageError, write_json
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--jobs", type=int, default=2, metavar="J")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="FILE|-", help="write the rows as JSON")


def run(args: argparse.Namespace) -> int:
    if not 1 <= args.jobs <= 64:
        raise UsageError(f"--jobs: {args.jobs} is outside [1, 64]")
    from coop_landing.experiments import catalogue

    rows = catalogue.run(load_config(args.config_dir), load_sim_config(args.config_dir),
                         args.jobs, args.seed)
    if args.json != "-":
        print(catalogue.format_rows(rows))
    write_json({"seed": args.seed, "rows": rows}, args.json)
    return 0 if all(r["matched"] for r in rows) else 1
