"""Estimator check on a simulated approach with ground truth: the drone flies a planned
landing trajectory towards a platform moving at constant speed (with small random
accelerations); measurements are drawn from the same noise models the filter assumes:

    drone odometry velocity at 100 Hz (input), drone position (RTK) at 10 Hz,
    z^b from the drone camera at 30 Hz (30 ms processing delay),
    z^p from the platform camera at 30 Hz and the platform velocity at 10 Hz, both over
    the radio with `radio_latency_s`.

Reports the relative-position RMSE and the 9-dof NEES over Monte Carlo runs, for the
filter fusing at the measurement stamps and, for comparison, at the arrival times.
"""
from __future__ import annotations

import heapq
import math

import numpy as np
from scipy.stats import chi2

from coop_landing.config import Config
from coop_landing.estimation.ekf import BidirectionalEKF, camera_covariance
from coop_landing.planning.planner import CooperativePlanner, DroneState, PlatformState

STATES = 9          # [p_b, p_p, v_p]

ODOM_SIGMA = 0.05          # [m/s] odometry velocity noise
RTK_SIGMA = 0.05           # [m]
PLATFORM_V_SIGMA = 0.05    # [m/s]
CAMERA_DELAY_S = 0.03
# Downward camera (drone level) and the platform's camera looking back and 30 deg up.
R_WORLD_DRONE_CAM = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_c, _s = math.cos(math.radians(30)), math.sin(math.radians(30))
R_WORLD_PLATFORM_CAM = np.column_stack([[0.0, 1.0, 0.0], [-_s, 0.0, -_c], [-_c, 0.0, _s]])


def truth(config: Config, speed: float, duration: float, dt: float, rng):
    """Drone along a cooperative plan from [-5, 0, 5] m; platform at `speed` moving as the
    filter models it: its horizontal acceleration a random walk (q_platform_jerk_m2_s5,
    from the prior platform_accel_sigma_m_s2), a white acceleration on top
    (q_platform_accel_m2_s3)."""
    cfg = config.estimator
    planner = CooperativePlanner(config, contact_offset_m=config.quadrotor.gear_height_m)
    plan = planner.plan(0.0, DroneState(np.array([-5.0, 0.0, 5.0]), np.zeros(3)),
                        PlatformState(np.zeros(3), np.array([speed, 0.0, 0.0])))
    ts = np.arange(0.0, duration, dt)
    p_b, v_b, _, _ = plan.sample(ts)
    a_p = np.zeros((len(ts), 3))
    a_p[:, :2] = rng.normal(0, cfg.platform_accel_sigma_m_s2, 2) + np.cumsum(
        rng.normal(0, math.sqrt(cfg.q_platform_jerk_m2_s5 * dt), (len(ts), 2)), axis=0)
    white = rng.normal(0, math.sqrt(cfg.q_platform_accel_m2_s3 * dt), (len(ts), 3))
    v_p = np.array([speed, 0.0, 0.0]) + np.cumsum(a_p * dt + white, axis=0)
    p_p = np.cumsum(v_p, axis=0) * dt
    return ts, p_b, v_b, p_p, v_p, a_p


def run_once(config: Config, radio_latency_s: float, use_stamps: bool, seed: int,
             speed: float = 1.5, duration: float = 2.6):
    rng = np.random.default_rng(seed)
    dt = 0.01
    ts, p_b, v_b, p_p, v_p, a_p = truth(config, speed, duration, dt, rng)
    cfg = config.estimator
    f_drone = config.camera.drone.fx_px
    f_plat = config.camera.platform.fx_px
    ekf = BidirectionalEKF(cfg)
    ekf.initialise(0.0, p_b[0] + rng.normal(0, 0.1, 3), p_p[0] + rng.normal(0, 0.1, 3),
                   v_p[0] + rng.normal(0, 0.1, 3), 0.1, 0.1, v_b[0])
    events = []     # (arrival time, order, kind, stamp, payload)
    order = 0

    def push(arrival, kind, stamp, payload):
        nonlocal order
        order += 1
        heapq.heappush(events, (arrival, order, kind, stamp, payload))

    for k, t in enumerate(ts):
        push(t, "odom", t, v_b[k] + rng.normal(0, ODOM_SIGMA, 3))
        if k % 10 == 0:
            push(t, "rtk", t, p_b[k] + rng.normal(0, RTK_SIGMA, 3))
            push(t + radio_latency_s, "plat_v", t, v_p[k] + rng.normal(0, PLATFORM_V_SIGMA, 3))
        if k % 3 == 0:
            rel = p_p[k] - p_b[k]
            depth = float(np.linalg.norm(rel))
            Rb = camera_covariance(R_WORLD_DRONE_CAM, depth, f_drone, cfg.sigma_px, cfg.k_z)
            push(t + CAMERA_DELAY_S, "zb", t, (rel + rng.multivariate_normal(np.zeros(3), Rb),
                                              depth))
            Rp = camera_covariance(R_WORLD_PLATFORM_CAM, depth, f_plat, cfg.sigma_px, cfg.k_z)
            Rp = Rp + cfg.k_vib_m2_per_m_s2 * float(np.linalg.norm(a_p[k])) * np.eye(3)
            push(t + radio_latency_s, "zp",
                 t, (rel + rng.multivariate_normal(np.zeros(3), Rp), depth,
                     float(np.linalg.norm(a_p[k]))))
    rel_err, nees = [], []
    truth_index = {round(t / dt): k for k, t in enumerate(ts)}
    next_eval = 0.05
    while events:
        arrival, _, kind, stamp, payload = heapq.heappop(events)
        if arrival > ts[-1]:
            break
        when = stamp if use_stamps else arrival
        if kind == "odom":
            ekf.predict_to(when, payload)
        elif kind == "rtk":
            ekf.update_drone_position(when, payload, RTK_SIGMA)
        elif kind == "plat_v":
            ekf.update_platform_velocity(when, payload, PLATFORM_V_SIGMA)
        elif kind == "zb":
            z, depth = payload
            ekf.update_relative(when, z, R_WORLD_DRONE_CAM, depth, f_drone, "drone_camera")
        else:
            z, depth, acc = payload
            ekf.update_relative(when, z, R_WORLD_PLATFORM_CAM, depth, f_plat,
                                "platform_camera", accel_platform_norm=acc)
        if kind == "odom" and arrival >= next_eval:
            k = truth_index[round(arrival / dt)]
            x_true = np.concatenate([p_b[k], p_p[k], v_p[k]])
            # The filter has run to the newest input (= arrival): compare there.
            # NEES of [p_b, p_p, v_p] (the reports' bias state is the filter's own device).
            err = ekf.x[:STATES] - x_true
            rel_err.append(np.linalg.norm(err[3:6] - err[0:3]))
            nees.append(float(err @ np.linalg.solve(ekf.P[:STATES, :STATES], err)))
            next_eval += 0.05
    return np.array(rel_err), np.array(nees), ekf


def evaluate(config: Config, radio_latency_s: float, runs: int, seed: int = 0) -> dict:
    out = {}
    for label, use_stamps in (("timestamp_aware", True), ("arrival_time", False)):
        errors, nees_runs = [], []
        fused_late = 0
        for r in range(runs):
            rel_err, nees, ekf = run_once(config, radio_latency_s, use_stamps, seed + r)
            errors.append(rel_err)
            nees_runs.append(nees)
            fused_late += ekf.counters.fused_late
        n = min(len(e) for e in nees_runs)
        nees_mat = np.array([e[:n] for e in nees_runs])
        err = np.concatenate(errors)
        avg = nees_mat.mean(axis=0)
        lo, hi = (chi2.ppf(0.025, STATES * runs) / runs,
                  chi2.ppf(0.975, STATES * runs) / runs)
        out[label] = {
            "relative_rmse_m": float(np.sqrt(np.mean(err**2))),
            "mean_nees": float(nees_mat.mean()),
            "nees_band_95": [float(lo), float(hi)],
            "fraction_of_steps_in_band": float(np.mean((avg >= lo) & (avg <= hi))),
            "late_measurements_fused": fused_late,
        }
    out["radio_latency_s"] = radio_latency_s
    out["runs"] = runs
    return out
