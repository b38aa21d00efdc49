"""What each ISO 8608 lane class does to the AGV's chassis: RMS pitch, roll, pitch rate and
vertical acceleration [deg, deg, deg/s, m/s**2] of the sprung mass driven at a constant
speed over the lane's road (sim/road_profile.py, sim/suspension.py), each over DRIVE_S
seconds of road per seed after SETTLE_S to forget the start - the figures `coop-landing
lane` prints and docs/RESULTS.md quotes. Pure numpy: the same road and suspension the
PyBullet world rides, without the world.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from coop_landing.config import LANES, WorldConfig
from coop_landing.sim.suspension import Suspension
from coop_landing.sim.terrain import Terrain

DRIVE_S = 60.0         # [s] road driven per seed for the statistics
SETTLE_S = 2.0         # [s] driven first and not counted


@dataclasses.dataclass(frozen=True)
class LaneFigures:
    lane: str
    speed_m_s: float
    seeds: int
    rms_pitch_deg: float
    rms_roll_deg: float
    rms_pitch_rate_deg_s: float
    rms_vertical_accel_m_s2: float


def chassis_motion(world: WorldConfig, lane: str, speed_m_s: float, seed: int,
                   half_wheelbase_m: float, half_track_m: float) -> np.ndarray:
    """Rows (pitch [rad], roll [rad], pitch rate [rad/s], vertical acceleration [m/s**2])
    at the physics rate over DRIVE_S after SETTLE_S, driving the lane at speed_m_s."""
    cfg = dataclasses.replace(world, lane=lane,
                              flat_length_m=speed_m_s * (DRIVE_S + SETTLE_S) + 10.0)
    terrain = Terrain(cfg, half_track_m, seed)
    suspension = Suspension(world.suspension, half_wheelbase_m, half_track_m)
    dt = 1.0 / world.physics_rate_hz
    steps = round((DRIVE_S + SETTLE_S) / dt)
    x = speed_m_s * dt * np.arange(steps + 1)
    wheels_x = x[:, None] + suspension.wheel_x
    road = terrain.height(wheels_x, np.broadcast_to(suspension.wheel_y, wheels_x.shape))
    suspension.settle(road[0])
    rows = np.empty((steps, 4))
    for i in range(steps):
        q = suspension.step(dt, road[i + 1], (road[i + 1] - road[i]) / dt)
        rows[i] = q[1], q[2], suspension.q_dot[1], suspension.q_ddot[0]
    return rows[round(SETTLE_S / dt):]


def lane_figures(world: WorldConfig, speeds, seeds: int, half_wheelbase_m: float,
                 half_track_m: float, lanes=LANES[1:]) -> list[LaneFigures]:
    out = []
    for lane in lanes:
        for speed in speeds:
            motion = np.concatenate([chassis_motion(world, lane, speed, seed,
                                                    half_wheelbase_m, half_track_m)
                                     for seed in range(seeds)])
            rms = np.sqrt(np.mean(motion**2, axis=0))
            out.append(LaneFigures(lane, float(speed), seeds, math.degrees(rms[0]),
                                   math.degrees(rms[1]), math.degrees(rms[2]),
                                   float(rms[3])))
    return out
