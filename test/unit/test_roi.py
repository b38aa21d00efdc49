"""The region of interest (perception/roi.py) against its closed form, and the detector's
search from a prediction (perception/tags.py) against its full-frame search on synthetic
frontal images: same pose, the crop at the border, and every bad prediction falling back
to the full frame without an exception."""
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.perception.roi import TILE_PX, Roi, TagPrediction, plan_roi
from coop_landing.perception.tag_family import tag_texture
from coop_landing.perception.tags import TagDetector

CONFIG = load_config()
CFG = CONFIG.perception
TAG = CONFIG.platform.tag_id
K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
SHAPE = (480, 640)
SIZE = 0.40                       # [m] black square
EXACT = np.zeros((3, 3))


def prediction(p, cov=EXACT, tag_id=TAG):
    return TagPrediction(tag_id, np.asarray(p, float), np.asarray(cov, float))


def test_a_certain_prediction_gives_the_tag_circle_plus_the_margin_on_the_tile_grid():
    z = 5.0
    roi, why = plan_roi(prediction([0.0, 0.0, z]), SIZE, K, SHAPE, CFG)
    assert roi is not None, why
    r = SIZE / math.sqrt(2.0)
    half = 600.0 * r / (z - r) + CFG.roi_margin_px
    d = max(1, min(CFG.roi_max_decimate, math.floor(600.0 * SIZE / z / CFG.roi_min_tag_px)))
    assert roi.decimate == d
    grid = TILE_PX * d
    assert roi.x0 == math.floor((320.0 - half) / grid) * grid
    assert roi.x1 == math.ceil((320.0 + half) / grid) * grid
    assert roi.y0 == math.floor((240.0 - half) / grid) * grid
    assert roi.y1 == math.ceil((240.0 + half) / grid) * grid
    assert all(c % grid == 0 for c in (roi.x0, roi.y0, roi.x1, roi.y1))


def test_the_box_grows_with_the_uncertainty_and_a_near_tag_gets_a_coarse_search():
    sizes = []
    for sigma in (0.0, 0.05, 0.1, 0.2):
        roi, why = plan_roi(prediction([0.3, -0.2, 6.0], np.eye(3) * sigma**2), SIZE, K,
                            SHAPE, CFG)
        assert roi is not None, why
        sizes.append(roi.area_px)
    assert sizes == sorted(sizes) and sizes[-1] > sizes[0]
    far, _ = plan_roi(prediction([0.0, 0.0, 8.0]), SIZE, K, SHAPE, CFG)
    near, _ = plan_roi(prediction([0.0, 0.0, 0.9]), SIZE, K, SHAPE, CFG)
    assert far.decimate == 1 and near.decimate == CFG.roi_max_decimate
    # Near, the circle covers most of the image: the whole image, at the coarse decimation.
    assert (near.x0, near.y0, near.x1, near.y1) == (0, 0, 640, 480)


@pytest.mark.parametrize("p, cov, reason", [
    ([0.0, 0.0, -3.0], EXACT, "behind"),
    ([0.0, 0.0, 0.2], EXACT, "too near"),
    ([0.0, 0.0, 3.0], np.full((3, 3), np.nan), "not finite"),
    ([np.nan, 0.0, 3.0], EXACT, "not finite"),
    ([0.0, 0.0, 3.0], np.eye(3) * 4.0, "too uncertain"),
    ([0.0, 0.0, 3.0], -np.eye(3), "not positive"),
    ([40.0, 0.0, 3.0], EXACT, "outside the image"),
    ([0.0, 0.0], EXACT, "not finite"),
])
def test_a_bad_prediction_gives_no_roi_and_says_why(p, cov, reason):
    roi, why = plan_roi(prediction(p, cov), SIZE, K, SHAPE, CFG)
    assert roi is None and reason in why


def test_the_box_is_clipped_at_the_image_border():
    # The tag centre 20 px inside the top-left corner.
    z = 5.0
    p = [(20.0 - 320.0) * z / 600.0, (20.0 - 240.0) * z / 600.0, z]
    roi, why = plan_roi(prediction(p), SIZE, K, SHAPE, CFG)
    assert roi is not None, why
    assert (roi.x0, roi.y0) == (0, 0) and 20 < roi.x1 < 640 and 20 < roi.y1 < 480


# -- the detector ----------------------------------------------------------------------------

def frontal_image(u0: float, v0: float, cell_px: int = 6, seed: int = 1) -> tuple:
    """A noisy grey frame with the tag facing the camera, its top-left texture pixel at
    (u0, v0); the true tag centre [m] in the camera frame (the black square is 8 cells)."""
    rng = np.random.default_rng(seed)
    image = np.clip(rng.normal(120.0, 3.0, SHAPE), 0, 255).astype(np.uint8)
    tex = tag_texture(TAG, cell_px)
    image[int(v0):int(v0) + tex.shape[0], int(u0):int(u0) + tex.shape[1]] = tex
    z = 600.0 * SIZE / (8 * cell_px)
    centre = np.array([u0, v0]) + tex.shape[0] / 2.0 - 0.5
    return image, np.array([(centre[0] - 320.0) * z / 600.0, (centre[1] - 240.0) * z / 600.0,
                            z])


def detector():
    return TagDetector(CFG, CONFIG.estimator, {TAG: SIZE})


@pytest.mark.parametrize("u0, v0", [(300.0, 200.0), (4.0, 4.0), (570.0, 410.0)])
def test_the_roi_search_finds_the_pose_the_full_frame_finds(u0, v0):
    image, p_true = frontal_image(u0, v0)
    det = detector()
    full, _ = det.detect(image, K)
    assert len(full) == 1 and det.counts.full == 1
    roi, _ = det.detect(image, K, prediction=prediction(p_true + [0.05, -0.05, 0.1],
                                                        np.eye(3) * 0.1**2))
    assert len(roi) == 1 and det.counts.roi == 1, det.counts
    np.testing.assert_allclose(roi[0].p_cam_tag, full[0].p_cam_tag, rtol=0.01, atol=0.01)
    np.testing.assert_allclose(roi[0].p_cam_tag, p_true, rtol=0.02, atol=0.02)
    assert np.all(roi[0].corners_px >= 0) and np.all(roi[0].corners_px[:, 0] < 640)


def test_a_wrong_prediction_falls_back_to_the_full_frame():
    image, p_true = frontal_image(60.0, 60.0)
    det = detector()
    wrong = prediction([-p_true[0], -p_true[1], p_true[2]], np.eye(3) * 0.02**2)
    found, _ = det.detect(image, K, prediction=wrong)
    assert len(found) == 1 and det.counts.fallback == 1 and det.counts.roi == 0
    np.testing.assert_allclose(found[0].p_cam_tag, p_true, rtol=0.02, atol=0.02)


@pytest.mark.parametrize("bad", [
    prediction([0.0, 0.0, -4.0]),
    prediction([0.0, 0.0, 4.0], np.full((3, 3), np.nan)),
    prediction([0.0, 0.0, 4.0], tag_id=TAG + 1),
    prediction([1e9, 0.0, 4.0]),
])
def test_a_bad_prediction_searches_the_full_frame_without_an_exception(bad):
    image, p_true = frontal_image(250.0, 150.0)
    det = detector()
    found, _ = det.detect(image, K, prediction=bad)
    assert len(found) == 1 and det.counts.full == 1, det.counts
    np.testing.assert_allclose(found[0].p_cam_tag, p_true, rtol=0.02, atol=0.02)


def test_roi_off_in_config_always_searches_the_full_frame():
    import dataclasses

    image, p_true = frontal_image(250.0, 150.0)
    det = TagDetector(dataclasses.replace(CFG, roi=False), CONFIG.estimator, {TAG: SIZE})
    found, _ = det.detect(image, K, prediction=prediction(p_true))
    assert len(found) == 1 and det.counts.full == 1 and det.counts.roi == 0


def test_roi_is_a_value():
    assert Roi(0, 0, 8, 8, 1) == Roi(0, 0, 8, 8, 1.0)


def test_an_oblique_tag_gets_a_finer_decimation_than_one_facing_the_camera():
    p = [0.0, 0.0, 2.0]
    facing, _ = plan_roi(TagPrediction(TAG, np.array(p), EXACT, np.array([0.0, 0.0, -1.0])),
                         SIZE, K, SHAPE, CFG)
    unknown, _ = plan_roi(prediction(p), SIZE, K, SHAPE, CFG)
    view = math.radians(75.0)
    oblique, _ = plan_roi(TagPrediction(TAG, np.array(p), EXACT,
                                        np.array([math.sin(view), 0.0, -math.cos(view)])),
                          SIZE, K, SHAPE, CFG)
    assert facing.decimate == unknown.decimate == CFG.roi_max_decimate
    side_short = 600.0 * SIZE / 2.0 * math.cos(view)
    assert oblique.decimate == max(1, math.floor(side_short / CFG.roi_min_short_side_px))
    assert oblique.decimate < facing.decimate
    # A normal that is not a direction is ignored (the tag taken to face the camera).
    bad, _ = plan_roi(TagPrediction(TAG, np.array(p), EXACT, np.array([np.nan, 0.0, 1.0])),
                      SIZE, K, SHAPE, CFG)
    assert bad.decimate == facing.decimate
