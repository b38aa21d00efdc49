"""`coop-landing table {1,2}`: the paper's Table I (cooperative method: pitch, landing
time, time-optimal bound) and Table II (landing time per method and speed, failures named)
reproduced in process, seeded, next to the paper's figures."""
from __future__ import annotations

import argparse

from coop_landing.commands.common import (
    UsageError,
    add_jobs_option,
    add_world_options,
    check_jobs,
    user_errors,
    with_world_options,
    write_json,
)
from coop_landing.commands.progress import ProgressBar
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("number", choices=["1", "2"], help="which table")
    parser.add_argument("--camera", choices=("fast", "render", "truth"), default="fast")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--seeds", type=int, default=1, metavar="N",
                        help="table 2: seeds per cell, --seed to --seed + N - 1 (default 1)")
    add_world_options(parser)
    add_jobs_option(parser)
    parser.add_argument("--json", metavar="FILE|-", help="write the rows as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    check_jobs(args)
    from coop_landing.experiments import tables
    from coop_landing.sim.cameras import CameraMode

    if not 1 <= args.seeds <= 100:
        raise UsageError(f"--seeds: {args.seeds} is outside 1..100")
    if args.seeds > 1 and args.number == "1":
        raise UsageError("--seeds: table 1 has one seed (table 2 takes several)")
    if args.number == "2" and args.camera == "truth":
        raise UsageError("table 2 needs camera images (ibvs servoes on them): "
                         "--camera fast or render")
    config = load_config(args.config_dir)
    sim = with_world_options(load_sim_config(args.config_dir), args)
    build, show = ((tables.table1, tables.format_table1) if args.number == "1"
                   else (tables.table2, tables.format_table2))
    extra = {"seeds": args.seeds} if args.number == "2" else {}
    with user_errors():
        rows = build(config, sim, CameraMode(args.camera), args.seed, jobs=args.jobs,
                     scheduler=args.scheduler, progress=ProgressBar.for_args(args), **extra)
    if args.json != "-":
        print(f"lane: {sim.sim.lane}, platform profile: {sim.sim.platform_profile}")
        print(show(rows))
    write_json({"table": int(args.number), "camera": args.camera, "seed": args.seed,
                "seeds": args.seeds,
                "lane": sim.sim.lane, "platform_profile": sim.sim.platform_profile,
                "rows": rows}, args.json)
    return 0
