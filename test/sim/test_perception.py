"""Tag detection and pose from rendered and fast images, searched in the full frame and in
the region of interest of a prediction (the bench's), and the deck tilt that keeps the tag
detectable at a viewing angle where a level deck loses it."""
import math

import numpy as np
import pytest

from coop_landing.bench.perception import SEARCHES, measure, view_tag
from coop_landing.config import load_config, load_sim_config
from coop_landing.perception.tags import TagDetector
from coop_landing.sim.cameras import CameraMode, CameraRig
from coop_landing.sim.world import World

CONFIG = load_config()
SIM = load_sim_config()


@pytest.fixture(scope="module")
def world():
    w = World(SIM.sim, CONFIG.platform)
    yield w
    w.close()


@pytest.fixture(scope="module")
def detectors():
    return {search: TagDetector(CONFIG.perception, CONFIG.estimator,
                                {CONFIG.platform.tag_id: CONFIG.platform.tag_size_m})
            for search in SEARCHES}


def view(world, rig, detectors, range_m, angle_rad, yaw):
    return measure(world, rig, detectors, range_m, angle_rad, yaw, np.random.default_rng(3),
                   CONFIG.platform.tag_id)


@pytest.mark.parametrize("mode", [CameraMode.RENDER, CameraMode.FAST])
@pytest.mark.parametrize("range_m", [1.0, 3.0, 6.0])
@pytest.mark.parametrize("angle_deg", [0, 20, 40])
def test_pose_within_2_percent_of_range(world, detectors, mode, range_m, angle_deg):
    rig = CameraRig(world, CONFIG.camera, mode, CONFIG.platform.tag_id)
    before = detectors["roi"].counts.as_dict()
    out = view(world, rig, detectors, range_m, math.radians(angle_deg), 0.4)
    after = detectors["roi"].counts.as_dict()
    assert after["roi"] == before["roi"] + 1, (after, detectors["roi"].counts.last_reason)
    for search in SEARCHES:
        result, _ = out[search]
        assert result is not None, f"tag not detected ({search})"
        relative_error, _ = result
        assert relative_error < 0.02, search


def test_wrong_id_is_rejected_with_a_reason(world):
    rig = CameraRig(world, CONFIG.camera, CameraMode.FAST, CONFIG.platform.tag_id)
    view_tag(world, rig, 3.0, 0.0)
    frame = rig.capture("drone")
    only_other = TagDetector(CONFIG.perception, CONFIG.estimator, {5: 0.4})
    found, rejected = only_other.detect(frame.image, frame.camera.K)
    assert found == [] and "not an expected tag" in rejected[0].reason
    assert only_other.detect(None, frame.camera.K)[1][0].reason.startswith("not a mono8")


@pytest.mark.parametrize("mode", [CameraMode.RENDER, CameraMode.FAST])
def test_tilted_deck_keeps_the_tag_detectable_where_a_level_deck_loses_it(world, detectors,
                                                                          mode):
    """The drone 5 m away, 82 deg off the vertical (an aggressive pitch-up approach seen
    from low behind): a level tag is a sliver the detector cannot read; tilted 30 deg
    towards the drone it is seen at 52 deg."""
    rig = CameraRig(world, CONFIG.camera, mode, CONFIG.platform.tag_id)
    world.set_deck_angles_now(0.0)
    level = view(world, rig, detectors, 5.0, math.radians(82), 0.0)
    world.set_deck_angles_now(-math.radians(30))
    # view_tag places the drone by the angle from the vertical: the same place as above.
    tilted = view(world, rig, detectors, 5.0, math.radians(82), 0.0)
    world.set_deck_angles_now(0.0)
    for search in SEARCHES:
        assert level[search][0] is None, search
        assert tilted[search][0] is not None and tilted[search][0][0] < 0.02, search
