"""Tag pose accuracy and detection rate: the drone camera looks at the deck tag from 1 to
6 m at viewing angles 0 to 40 deg (and beyond, to show where detection ends), in both
camera modes, through the real detector and the IPPE pose."""
from __future__ import annotations

import math
import time

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.link.frames import rot_zyx
from coop_landing.perception.tags import TagDetector
from coop_landing.sim.cameras import T_BODY_DRONE_CAMERA, CameraMode, CameraRig
from coop_landing.sim.world import World

RANGES_M = (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
ANGLES_DEG = (0, 10, 20, 30, 40, 60, 75)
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


def measure(world: World, rig: CameraRig, detector: TagDetector, range_m, angle_rad, yaw):
    view_tag(world, rig, range_m, angle_rad, yaw)
    frame = rig.capture("drone")
    started = time.perf_counter()
    found, _ = detector.detect(frame.image, frame.camera.K)
    elapsed = time.perf_counter() - started
    R_tag, p_tag, _ = rig.target_pose("drone")
    p_true = frame.R_world_cam.T @ (p_tag - frame.p_world_cam)
    R_true = frame.R_world_cam.T @ R_tag @ R_LINK_APRILTAG
    if not found:
        return None, elapsed
    obs = found[0]
    err = float(np.linalg.norm(obs.p_cam_tag - p_true))
    dR = obs.R_cam_tag.T @ R_true
    angle_err = math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(dR) - 1) / 2))))
    return (err / range_m, angle_err), elapsed


def run(config: Config, sim: SimConfig, quick: bool = False) -> dict:
    detector = TagDetector(config.perception, config.estimator,
                           {config.platform.tag_id: config.platform.tag_size_m})
    yaws = (0.0,) if quick else (0.0, 0.7, 2.0)
    out = {}
    with World(sim.sim, config.platform) as world:
        for mode in (CameraMode.RENDER, CameraMode.FAST):
            rig = CameraRig(world, config.camera, mode, config.platform.tag_id)
            rows = {}
            for angle in ANGLES_DEG:
                errors, rot, seen, total, times = [], [], 0, 0, []
                for r in RANGES_M:
                    for yaw in yaws:
                        result, elapsed = measure(world, rig, detector, r,
                                                  math.radians(angle), yaw)
                        total += 1
                        times.append(elapsed)
                        if result is not None:
                            seen += 1
                            errors.append(result[0])
                            rot.append(result[1])
                rows[str(angle)] = {
                    "detection_rate": seen / total,
                    "max_position_error_pct_of_range": 100 * max(errors) if errors else None,
                    "median_position_error_pct_of_range":
                        100 * float(np.median(errors)) if errors else None,
                    "max_rotation_error_deg": max(rot) if rot else None,
                    "median_detect_ms": 1e3 * float(np.median(times)),
                    "views": total,
                }
            out[mode.value] = rows
    return out
