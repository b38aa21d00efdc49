"""`coop-landing check-config`: load every subsystem's YAML and report it or the error."""
from __future__ import annotations

import argparse

from coop_landing.commands.common import write_json
from coop_landing.config import load_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--json", metavar="FILE|-", help="write the loaded values as JSON")


def run(args: argparse.Namespace) -> int:
    config = load_config(args.config_dir)
    values = config.to_dict()
    count = sum(len(v) for v in values.values())
    if args.json != "-":
        print(f"config OK: {len(values)} subsystems, {count} values from {args.config_dir}")
    write_json(values, args.json)
    return 0
