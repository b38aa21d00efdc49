"""Benchmark of `coop-landing replay`: one bag replayed in process several times (fresh
objects each time), the median wall time of the replay after its set-up, against the bag's
duration (x real time), the set-up (the planners' build and first solve) beside it."""
from __future__ import annotations

import statistics
from pathlib import Path

from coop_landing.config import Config

DEMO_BAG = Path(__file__).resolve().parents[3] / "demo" / "landing.bag"


def run(config: Config, bag: Path, quick: bool = False) -> dict:
    from coop_landing.replay.drone_replay import replay
    from coop_landing.ros.bag_inputs import read_inputs

    inputs = read_inputs(bag)
    runs = [replay(config, inputs) for _ in range(3 if quick else 7)]
    wall = statistics.median(r.wall_s for r in runs)
    bag_s = inputs.end_t - inputs.start_t
    return {"bag": str(bag), "bag_s": bag_s, "runs": len(runs), "median_wall_s": wall,
            "max_wall_s": max(r.wall_s for r in runs),
            "median_setup_s": statistics.median(r.setup_s for r in runs),
            "times_real_time": bag_s / wall, "plans": len(runs[0].plans),
            "odometry_messages": sum(e.kind == "odometry" for e in inputs.events)}
