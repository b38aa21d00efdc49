"""Tag pose accuracy, detection rate and detection time: the drone camera looks at the deck
tag from 1 to 6 m at viewing angles 0 to 40 deg (and beyond, to show where detection
ends), in both camera modes, through the real detector and the IPPE pose.

Each frame is searched twice, side by side: the full frame, and from a prediction (the
region of interest of perception/roi.py). The prediction is the true tag position plus an
error drawn from its own covariance, sigma = PREDICTION_SIGMA_M + PREDICTION_SIGMA_PER_M x
range per axis, and the tag's normal off by about NORMAL_ERROR_RAD (the deck's reported
attitude with the drone's); seeded draws, the same in every run. The sigma is two to three
times what the EKF held in the landings of session 11 (1-4 cm at 0.8-3.4 m of range, 0.05-0.3 m
beyond 4 m as the tag is first seen), whose errors ran up to 1.5 times their sigma."""
from __future__ import annotations

import math
import time

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.link.frames import rot_zyx
from coop_landing.perception.roi import TagPrediction
from coop_landing.perception.tags import TagDetector
from coop_landing.sim.cameras import T_BODY_DRONE_CAMERA, CameraMode, CameraRig
from coop_landing.sim.world import World

RANGES_M = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
ANGLES_DEG = (0, 10, 20, 30, 40, 60, 75)
PREDICTION_SIGMA_M = 0.03        # [m] per axis, the prediction's error and its stated sigma,
PREDICTION_SIGMA_PER_M = 0.02    # [m/m] plus this share of the range
NORMAL_ERROR_RAD = 0.035         # [rad] per axis, the predicted tag normal's error
SEARCHES = ("full", "roi")
# The deck tag frame in AprilTag's convention, in the deck_tag link frame (urdf: texture
# top edge along +x, left edge along +y): x_tag = -y_link, y_tag = x_link, z_tag = z_link.
R_LINK_APRILTAG = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


def view_tag(world: World, rig: CameraRig, range_m: float, angle_rad: float,
             yaw_rad: float = 0.0) -> None:
    """Place the drone so that its camera looks at the deck tag centre from range_m, the
    line of sight angle_rad from the vertical (from the tag normal when the deck is level),
    the drone behind the tag along yaw_rad, pitched up towards it."""
    R_tag, p_tag, _ = rig.target_pose("drone")
    d = np.array([-math.sin(angle_rad) * math.cos(yaw_rad),
                  -math.sin(angle_rad) * math.sin(yaw_rad), math.cos(angle_rad)])
    # Pitch so that the (forward-tilted) camera's axis points at the tag.
    tilt = rig.R_body_drone_optical
    tilt_rad = math.atan2(tilt[0, 2], -tilt[2, 2])
    R_body = rot_zyx(0.0, 0.0, yaw_rad) @ rot_zyx(0.0, tilt_rad - angle_rad, 0.0)
    cam = p_tag + range_m * d
    world.place_quad(cam - R_body @ T_BODY_DRONE_CAMERA, R_body)


def measure(world: World, rig: CameraRig, detectors: dict, range_m, angle_rad, yaw,
            rng: np.random.Generator, tag_id: int) -> dict:
    """{search: ((error / range, rotation error [deg]) or None, detect time [s])} for one
    view."""
    view_tag(world, rig, range_m, angle_rad, yaw)
    frame = rig.capture("drone")
    R_tag, p_tag, _ = rig.target_pose("drone")
    p_true = frame.R_world_cam.T @ (p_tag - frame.p_world_cam)
    R_true = frame.R_world_cam.T @ R_tag @ R_LINK_APRILTAG
    sigma = PREDICTION_SIGMA_M + PREDICTION_SIGMA_PER_M * range_m
    normal = R_true[:, 2] + rng.normal(0.0, NORMAL_ERROR_RAD, 3)
    prediction = TagPrediction(tag_id, p_true + rng.normal(0.0, sigma, 3), np.eye(3) * sigma**2,
                               normal / np.linalg.norm(normal))
    out = {}
    for search in SEARCHES:
        started = time.perf_counter()
        found, _ = detectors[search].detect(frame.image, frame.camera.K,
                                            prediction=prediction if search == "roi" else None)
        elapsed = time.perf_counter() - started
        if not found:
            out[search] = (None, elapsed)
            continue
        obs = found[0]
        err = float(np.linalg.norm(obs.p_cam_tag - p_true))
        dR = obs.R_cam_tag.T @ R_true
        angle_err = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(dR) - 1) / 2))))
        out[search] = ((err / range_m, angle_err), elapsed)
    return out


def _row(results: list, total: int) -> dict:
    errors = [r[0][0] for r in results if r[0] is not None]
    rot = [r[0][1] for r in results if r[0] is not None]
    times = [r[1] for r in results]
    return {
        "detection_rate": len(errors) / total,
        "max_position_error_pct_of_range": 100 * max(errors) if errors else None,
        "median_position_error_pct_of_range":
            100 * float(np.median(errors)) if errors else None,
        "max_rotation_error_deg": max(rot) if rot else None,
        "median_detect_ms": 1e3 * float(np.median(times)),
        "p99_detect_ms": 1e3 * float(np.percentile(times, 99)),
        "views": total,
    }


def run(config: Config, sim: SimConfig, quick: bool = False) -> dict:
    tags = {config.platform.tag_id: config.platform.tag_size_m}
    detectors = {search: TagDetector(config.perception, config.estimator, tags)
                 for search in SEARCHES}
    rng = np.random.default_rng(7)
    yaws = (0.0,) if quick else (0.0, 0.7, 2.0)
    out = {}
    with World(sim.sim, config.platform) as world:
        for mode in (CameraMode.RENDER, CameraMode.FAST):
            rig = CameraRig(world, config.camera, mode, config.platform.tag_id)
            rows = {search: {} for search in SEARCHES}
            overall = {search: [] for search in SEARCHES}
            for angle in ANGLES_DEG:
                views = [measure(world, rig, detectors, r, math.radians(angle), yaw, rng,
                                 config.platform.tag_id)
                         for r in RANGES_M for yaw in yaws]
                for search in SEARCHES:
                    results = [v[search] for v in views]
                    rows[search][str(angle)] = _row(results, len(views))
                    overall[search] += results
            for search in SEARCHES:
                rows[search]["all"] = _row(overall[search], len(overall[search]))
                out[f"{mode.value}_{search}"] = rows[search]
    counts = detectors["roi"].counts
    out["roi_searches"] = {"found_in_roi": counts.roi, "fell_back_to_full_frame":
                           counts.fallback, "no_usable_prediction": counts.full}
    return out
