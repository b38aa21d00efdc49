"""`coop-landing simulate`: one landing in the PyBullet world, in process (DESIGN.md).

Methods: proposed (bidirectional), falanga (unilateral predictive, level deck),
hover_descend and ibvs (guidance/).
"""
from __future__ import annotations

import argparse
import math

from coop_landing.commands.common import (
    UsageError,
    add_fault_option,
    add_world_options,
    fault_specs,
    parse_vector,
    with_world_options,
    write_json,
)
from coop_landing.config import load_config, load_sim_config
from coop_landing.guidance import METHODS

CAMERAS = ("render", "fast", "truth")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--method", choices=METHODS, default="proposed")
    parser.add_argument("--platform-speed", type=float, required=True, metavar="V",
                        help="platform speed [m/s]")
    parser.add_argument("--start", required=True, metavar="X,Y,Z",
                        help="drone start relative to the deck centre [m]")
    parser.add_argument("--camera", choices=CAMERAS, default="fast",
                        help="render: PyBullet images; fast: warped tag images; truth: no "
                             "images, true platform state (default fast)")
    add_world_options(parser)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--time-limit", type=float, default=20.0, metavar="S",
                        help="give up after this long [s] (default 20)")
    parser.add_argument("--json", metavar="FILE|-", help="write the result as JSON")
    parser.add_argument("--plot", metavar="DIR", help="write the Fig. 6 style plot here")
    add_fault_option(parser, "inject a fault (repeatable; docs/FAULTS.md lists them)")


def run(args: argparse.Namespace) -> int:
    if not math.isfinite(args.platform_speed) or not 0.0 <= args.platform_speed <= 10.0:
        raise UsageError(f"--platform-speed: {args.platform_speed} is outside [0, 10] m/s")
    if not (math.isfinite(args.time_limit) and 1.0 <= args.time_limit <= 600.0):
        raise UsageError(f"--time-limit: {args.time_limit} is outside [1, 600] s")
    start = parse_vector(args.start, 3, "--start")
    if start[2] <= 0.3:
        raise UsageError(f"--start: Z = {start[2]} must be more than 0.3 m above the deck")
    from coop_landing.experiments.runner import run_landing
    from coop_landing.experiments.scenario import Scenario, result_dict
    from coop_landing.sim.cameras import CameraMode

    scenario = Scenario(args.platform_speed, start, CameraMode(args.camera), args.seed,
                        args.time_limit, args.method, fault_specs(args))
    sim = with_world_options(load_sim_config(args.config_dir), args)
    result = run_landing(load_config(args.config_dir), sim, scenario)
    report = result_dict(result, scenario, args.method)
    report.update(lane=sim.sim.lane, platform_profile=sim.sim.platform_profile)
    if args.plot:
        from pathlib import Path

        from coop_landing.experiments.plots import fig6
        try:
            path = fig6(result.trace, Path(args.plot) / "landing.png",
                        f"{args.method}, {args.platform_speed:.1f} m/s: {report['outcome']}")
        except OSError as exc:
            raise UsageError(f"--plot {args.plot}: cannot write ({exc.strerror})") from None
        if args.json != "-":
            print(f"plot: {path}")
    if args.json != "-":
        print(summary(report))
    write_json(report, args.json)
    return 0 if result.success else 1


def summary(r: dict) -> str:
    def f(key, fmt):
        return "-" if r[key] is None else format(r[key], fmt)

    return (f"{r['outcome']} ({r['reason']})  landing time {f('landing_time_s', '.3f')} s\n"
            f"pitch: desired {f('desired_pitch_deg', '.2f')}  drone {f('quad_pitch_deg', '.2f')}"
            f"  deck {f('deck_pitch_deg', '.2f')}  error {f('pitch_error_deg', '.2f')} deg\n"
            f"touchdown: normal {f('touchdown_normal_speed_mps', '.2f')} m/s  tangential "
            f"{f('touchdown_tangential_speed_mps', '.2f')} m/s  offset "
            f"{f('touchdown_offset_m', '.3f')} m  replans {r['replans']}" + _searches(r))


def _searches(r: dict) -> str:
    s = r.get("detector_searches")
    if not s:
        return ""
    return (f"\ndrone camera: {r['detections']} detections; frames searched in the ROI "
            f"{s['roi']}, ROI then full frame {s['fallback']}, full frame only {s['full']}")
