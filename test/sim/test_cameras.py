"""Both camera modes give images the real AprilTag detector reads, with corners where the
shared intrinsics put them."""
import dataclasses

import apriltag
import numpy as np
import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.link.frames import rot_zyx
from coop_landing.sim.cameras import CameraMode, CameraRig, tag_black_corners
from coop_landing.sim.world import World

CONFIG = load_config()
SIM = load_sim_config()
DETECTOR = apriltag.apriltag("tag36h11")


@pytest.fixture(scope="module")
def world():
    w = World(SIM.sim, CONFIG.platform)
    yield w
    w.close()


def projected_corners(rig, frame, name):
    R_tag, p_tag, outer = rig.target_pose(name)
    corners = p_tag + (R_tag @ tag_black_corners(outer).T).T
    return frame.camera.project((frame.R_world_cam.T @ (corners - frame.p_world_cam).T).T)


def detected_corners(detection):
    """lb, rb, rt, lt as the detector gives them -> our order TL, TR, BR, BL."""
    lb, rb, rt, lt = detection["lb-rb-rt-lt"]
    return np.array([lt, rt, rb, lb])


@pytest.mark.parametrize("mode", [CameraMode.RENDER, CameraMode.FAST])
@pytest.mark.parametrize("pose", [((-0.4, 0.1, 3.0), 0.0, 0.0), ((0.6, -0.3, 2.0), 0.0, 0.2),
                                  ((-0.2, 0.0, 4.0), 0.5, 0.0)])
def test_drone_camera_sees_the_deck_tag_where_the_intrinsics_say(world, mode, pose):
    position, yaw, pitch = pose
    # Pitched by the camera's forward tilt, the drone's camera looks straight down.
    tilt = CONFIG.camera.drone_camera_tilt_rad
    world.place_quad(position, rot_zyx(0.0, pitch + tilt, yaw))
    rig = CameraRig(world, CONFIG.camera, mode, CONFIG.platform.tag_id)
    frame = rig.capture("drone")
    assert frame.image.shape == (480, 640) and frame.image.dtype == np.uint8
    found = [d for d in DETECTOR.detect(frame.image) if d["id"] == CONFIG.platform.tag_id]
    assert len(found) == 1
    error = np.abs(detected_corners(found[0]) - projected_corners(rig, frame, "drone"))
    assert error.max() < 2.0, error


@pytest.mark.parametrize("mode", [CameraMode.RENDER, CameraMode.FAST])
def test_platform_camera_sees_the_drone_tag(world, mode):
    world.place_quad((-3.0, 0.0, 2.3))
    rig = CameraRig(world, CONFIG.camera, mode, CONFIG.platform.tag_id)
    frame = rig.capture("platform")
    found = [d for d in DETECTOR.detect(frame.image) if d["id"] == CONFIG.camera.drone_tag_id]
    assert len(found) == 1
    error = np.abs(detected_corners(found[0]) - projected_corners(rig, frame, "platform"))
    assert error.max() < 2.0, error


def test_camera_info_matches_the_intrinsics_used_for_both_modes(world):
    rig = CameraRig(world, CONFIG.camera, CameraMode.FAST, CONFIG.platform.tag_id)
    info = rig.cameras["drone"].camera_info()
    cfg = CONFIG.camera.drone
    assert (info["width"], info["height"]) == (cfg.width_px, cfg.height_px)
    assert info["K"] == [cfg.fx_px, 0.0, cfg.cx_px, 0.0, cfg.fy_px, cfg.cy_px, 0.0, 0.0, 1.0]
    assert info["P"][:3] == info["K"][:3] and info["D"] == [0.0] * 5


def test_fast_mode_blurs_a_fast_moving_view(world):
    down = rot_zyx(0.0, CONFIG.camera.drone_camera_tilt_rad, 0.0)
    world.place_quad((-0.4, 0.1, 3.0), down)
    quiet = dataclasses.replace(CONFIG.camera, drone=dataclasses.replace(CONFIG.camera.drone,
                                                                         noise_std=0.0))
    rig = CameraRig(world, quiet, CameraMode.FAST, CONFIG.platform.tag_id)
    frame = rig.capture("drone")
    (x0, y0), (x1, y1) = (projected_corners(rig, frame, "drone").min(axis=0).astype(int),
                          projected_corners(rig, frame, "drone").max(axis=0).astype(int))
    still = frame.image[y0:y1, x0:x1].astype(float)
    world.place_quad((-0.4, 0.1, 3.0), down, velocity=(6.0, 0.0, 0.0),
                     omega_world=(0.0, -3.0, 0.0))
    moving = rig.capture("drone").image[y0:y1, x0:x1].astype(float)

    def sharpness(img):      # mean gradient magnitude over the tag
        return float(np.mean(np.abs(np.diff(img, axis=0))) + np.mean(np.abs(np.diff(img, axis=1))))

    # Flying forward at 6 m/s while pitching up at 3 rad/s: the two image motions add
    # (pitching down would cancel them) to about 27 px over the 8 ms exposure.
    assert sharpness(moving) < 0.8 * sharpness(still)
