"""Benchmark `graph`: the whole ROS graph (sim.launch) over one landing, in real time and in
lockstep, one after the other on their own ROS masters.

Real time: the real-time factor it kept over the landing (landing command to touchdown
report: sim seconds over wall seconds). Lockstep: sim seconds per wall second over the same
span, with the real-time ceiling lifted (`real_time_factor:=20`), so the figure is what the
machine allows, and the wall time the world spent waiting for answers. Both read from
sim_world's touchdown-report log line.
"""
from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import tempfile
import time
from pathlib import Path

LINE = re.compile(r"touchdown report: (\w+) .*?([\d.]+) s of sim time in ([\d.]+) s wall "
                  r"\(factor ([\d.]+)\)(?:; lockstep: waited ([\d.]+) s wall)?")
MASTER_PORT = 11433
WALL_LIMIT_S = 240.0


def _one(mode: str, speed: float, port: int) -> dict:
    lockstep = mode == "lockstep"
    args = ["roslaunch", "-p", str(port), "coop_landing", "sim.launch",
            f"platform_speed:={speed}", f"lockstep:={str(lockstep).lower()}",
            f"real_time_factor:={20.0 if lockstep else 1.0}", "time_limit:=20"]
    env = dict(os.environ, ROS_MASTER_URI=f"http://localhost:{port}")
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "sim.log"
        with open(log, "w") as out:
            proc = subprocess.Popen(args, env=env, stdout=out, stderr=subprocess.STDOUT,
                                    stdin=subprocess.DEVNULL, start_new_session=True)
        started = time.monotonic()
        match = None
        try:
            while match is None and time.monotonic() - started < WALL_LIMIT_S:
                if proc.poll() is not None:
                    break
                # The log is read once a second while roslaunch runs (it ends on its own
                # only on a failure: sim_world is required).
                with contextlib.suppress(subprocess.TimeoutExpired):
                    proc.wait(timeout=1.0)
                match = LINE.search(log.read_text(errors="replace"))
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGINT)
                try:
                    proc.wait(timeout=30)
                except subprocess.TimeoutExpired:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait()
        if match is None:
            tail = log.read_text(errors="replace").splitlines()[-5:]
            return {"error": f"no touchdown report within {WALL_LIMIT_S:.0f} s: "
                             + " | ".join(tail)}
    outcome, sim_s, wall_s, factor, waited = match.groups()
    row = {"outcome": outcome, "sim_seconds": float(sim_s), "wall_seconds": float(wall_s),
           "sim_seconds_per_wall_second": float(factor)}
    if waited is not None:
        row["waited_for_answers_s"] = float(waited)
    return row


def run(speed: float = 1.0) -> dict:
    return {"platform_speed_mps": speed,
            "real_time": _one("real_time", speed, MASTER_PORT),
            "lockstep": _one("lockstep", speed, MASTER_PORT + 1)}
