"""`coop-landing table 1`: the paper's Table I reproduced in process, seeded, next to the
paper's figures (Table II arrives with the baselines)."""
from __future__ import annotations

import argparse

from coop_landing.cli import write_json
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("number", choices=["1"], help="which table")
    parser.add_argument("--camera", choices=("fast", "render", "truth"), default="fast")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", metavar="FILE|-", help="write the rows as JSON")


def run(args: argparse.Namespace) -> int:
    from coop_landing.experiments.tables import format_table1, table1
    from coop_landing.sim.cameras import CameraMode

    rows = table1(load_config(args.config_dir), load_sim_config(args.config_dir),
                  CameraMode(args.camera), args.seed)
    if args.json != "-":
        print(format_table1(rows))
    write_json({"table": 1, "camera": args.camera, "seed": args.seed, "rows": rows}, args.json)
    return 0
