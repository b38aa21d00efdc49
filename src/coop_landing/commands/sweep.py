"""`coop-landing sweep`: a grid of conditions (experiments/sweep.py), `--seeds` landings per
cell, on local processes or a Dask cluster; each landing's row streamed to --out as it
finishes; the success rate per cell with its interval, and a PNG per pair of axes."""
from __future__ import annotations

import argparse
from pathlib import Path

from coop_landing.commands.common import (
    UsageError,
    add_jobs_option,
    add_results_file_options,
    check_jobs,
    results_file,
    user_errors,
    write_json,
)
from coop_landing.commands.progress import ProgressBar
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--grid", action="append", default=[], metavar="AXIS=VALUES",
                        help="an axis and its values, LO:HI:N or V1,V2,... (repeatable); "
                        "axes: platform_speed, radio_latency, radio_loss, camera_noise, "
                        "gust_std")
    parser.add_argument("--seeds", type=int, required=True, metavar="K",
                        help="landings per grid cell")
    parser.add_argument("--seed", type=int, default=0, help="base seed (default 0)")
    add_jobs_option(parser)
    add_results_file_options(parser)
    parser.add_argument("--plot", metavar="DIR", help="write the PNGs into DIR")
    parser.add_argument("--json", metavar="FILE|-", help="write the report as JSON")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from coop_landing.experiments import sweep

    try:
        grid = sweep.parse_grid(args.grid)
    except sweep.GridError as exc:
        raise UsageError(str(exc)) from None
    if not 1 <= args.seeds <= 10000:
        raise UsageError(f"--seeds: {args.seeds} is outside [1, 10000]")
    if args.seed < 0:
        raise UsageError(f"--seed: {args.seed} must be >= 0")
    cells = 1
    for values in grid.values():
        cells *= len(values)
    if cells * args.seeds > sweep.MAX_TRIALS:
        raise UsageError(f"--grid x --seeds: {cells * args.seeds} landings, at most "
                         f"{sweep.MAX_TRIALS}")
    config, sim = load_config(args.config_dir), load_sim_config(args.config_dir)
    check_jobs(args)
    if args.plot is not None:      # before the landings: a folder that cannot be made fails now
        try:
            Path(args.plot).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UsageError(f"--plot {args.plot}: cannot make the folder "
                             f"({exc.strerror or exc})") from None
    out = results_file(args, sweep.header(config, sim, grid, args.seed))
    with user_errors():
        report = sweep.run(config, sim, grid, args.seeds, args.seed, args.jobs,
                           args.scheduler, out, ProgressBar.for_args(args))
    if args.plot is not None:
        report["plots"] = [str(p) for p in sweep.plot(report, Path(args.plot))]
    if args.json != "-":
        print(sweep.format_report(report))
        for path in report.get("plots", []):
            print(f"wrote {path}")
    write_json(report, args.json)
    return 0 if report["unsafe"] == 0 else 1
