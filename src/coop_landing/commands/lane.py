"""`coop-landing lane`: the ISO 8608 lane classes' effect on the AGV chassis (RMS pitch,
roll, pitch rate, vertical acceleration) at the given speeds (experiments/lane.py)."""
from __future__ import annotations

import argparse
import dataclasses
import math

from coop_landing.commands.common import UsageError, write_json
from coop_landing.config import load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--speeds", default="1.0,2.0", metavar="V,V,...",
                        help="platform speeds [m/s] (default 1.0,2.0)")
    parser.add_argument("--seeds", type=int, default=3, metavar="K",
                        help="roads per cell, each driven 60 s (default 3)")
    parser.add_argument("--json", metavar="FILE|-", help="write the rows as JSON")


def run(args: argparse.Namespace) -> int:
    try:
        speeds = [float(v) for v in args.speeds.split(",")]
    except ValueError:
        raise UsageError(f"--speeds: {args.speeds!r} is not a comma-separated list of "
                         f"numbers") from None
    bad = [v for v in speeds if not (math.isfinite(v) and 0.1 <= v <= 10.0)]
    if bad:
        raise UsageError(f"--speeds: {bad[0]} is outside [0.1, 10] m/s")
    if not 1 <= args.seeds <= 100:
        raise UsageError(f"--seeds: {args.seeds} is outside 1..100")
    from coop_landing.experiments.lane import lane_figures
    from coop_landing.sim.suspension import WHEEL_X_M, WHEEL_Y_M

    sim = load_sim_config(args.config_dir)
    rows = lane_figures(sim.sim, speeds, args.seeds, WHEEL_X_M, WHEEL_Y_M)
    if args.json != "-":
        s = sim.sim.suspension
        print(f"AGV chassis on the ISO 8608 lane ({args.seeds} roads x 60 s per cell; "
              f"{s.sprung_mass_kg:g} kg on {s.corner_stiffness_n_m:g} N/m, "
              f"{s.corner_damping_n_s_m:g} N s/m per wheel)")
        print("class  speed   RMS pitch  RMS roll  RMS pitch rate  RMS vert. accel")
        for r in rows:
            print(f"{r.lane:<5s}  {r.speed_m_s:4.1f}  {r.rms_pitch_deg:8.3f} deg "
                  f"{r.rms_roll_deg:7.3f} deg {r.rms_pitch_rate_deg_s:9.2f} deg/s "
                  f"{r.rms_vertical_accel_m_s2:9.3f} m/s^2")
    write_json([dataclasses.asdict(r) for r in rows], args.json)
    return 0
