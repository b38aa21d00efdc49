"""The region of interest (perception/roi.py) against its closed form, and the detector's
search from a prediction (perception/tags.py) against its full-frame search on synthetic
frontal images: same pose, the crop at the border, and every bad prediction falling back
to the full frame without an exception."""
import math

import cv2
import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.perception.roi import (
    BORDER_FACTOR,
    TILE_PX,
    TagPrediction,
    newest_before,
    plan_roi,
)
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


def corners_with_border(p, R):
    """The tag's outer corners (black square plus its white border) in the camera frame."""
    h = BORDER_FACTOR * SIZE / 2.0
    local = np.array([[-h, -h, 0.0], [h, -h, 0.0], [h, h, 0.0], [-h, h, 0.0]])
    return p + local @ R.T


def test_the_box_holds_the_whole_tag_with_its_border_wherever_it_is_seen():
    """Random poses 0.8-8 m away, tag facing the camera within 80 deg: every outer corner
    that is in the image is in the ROI, for an exact prediction and for one off by up to
    2 sigma per axis with its sigma stated."""
    rng = np.random.default_rng(5)
    checked = 0
    for _ in range(3000):
        z = rng.uniform(0.8, 8.0)
        p = np.array([rng.uniform(-0.55, 0.55) * z, rng.uniform(-0.4, 0.4) * z, z])
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        tilt = rng.uniform(0.0, math.radians(80.0))
        R = cv2.Rodrigues(axis * tilt)[0] @ np.diag([1.0, -1.0, -1.0])   # normal to camera
        sigma = rng.choice([0.0, 0.02, 0.1])
        error = rng.uniform(-2.0, 2.0, 3) * sigma
        roi, why = plan_roi(TagPrediction(TAG, p + error, np.eye(3) * sigma**2), SIZE, K,
                            SHAPE, CFG)
        if roi is None:
            continue
        uv = (corners_with_border(p, R) @ K.T)
        uv = uv[:, :2] / uv[:, 2:]
        inside = (uv[:, 0] >= 0) & (uv[:, 0] < 640) & (uv[:, 1] >= 0) & (uv[:, 1] < 480)
        u, v = uv[inside, 0], uv[inside, 1]
        assert np.all((u >= roi.x0) & (u <= roi.x1) & (v >= roi.y0) & (v <= roi.y1)), (
            p, error, sigma, roi, uv)
        grid = TILE_PX * roi.decimate
        assert all(c % grid == 0 or c in (640, 480) for c in (roi.x0, roi.y0, roi.x1, roi.y1))
        checked += 1
    assert checked > 2000


def test_the_decimation_keeps_the_far_side_above_its_pixel_floor():
    for z in (1.0, 2.0, 4.0, 6.0, 8.0, 12.0):
        roi, why = plan_roi(prediction([0.0, 0.0, z]), SIZE, K, SHAPE, CFG)
        assert roi is not None, why
        side = 600.0 * SIZE / (z + BORDER_FACTOR * SIZE / math.sqrt(2.0))
        assert roi.decimate == max(1, min(CFG.roi_max_decimate,
                                          math.floor(side / CFG.roi_min_tag_px)))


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
    ([0.0, 0.0, 0.3], EXACT, "too near"),
    ([1e200, 0.0, 3.0], np.eye(3) * 0.01, "outside the image"),
    ([1e308, 0.0, 3.0], np.eye(3) * 0.01, "outside the image"),
    ([0.0, 0.0, 1e200], np.eye(3) * 0.01, "beyond the detector's range"),
    ([0.0, 0.0, 3.0], np.full((3, 3), np.nan), "not finite"),
    ([np.nan, 0.0, 3.0], EXACT, "not finite"),
    ([0.0, 0.0, 3.0], np.eye(3) * 4.0, "too uncertain"),
    ([0.0, 0.0, 3.0], -np.eye(3), "not positive"),
    ([40.0, 0.0, 3.0], EXACT, "outside the image"),
    ([0.0, 0.0], EXACT, "malformed"),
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


def test_a_bad_camera_matrix_or_lens_gives_no_roi():
    p = prediction([0.0, 0.0, 4.0])
    assert "not finite" in plan_roi(p, SIZE, np.full((3, 3), np.nan), SHAPE, CFG)[1]
    assert "malformed" in plan_roi(p, SIZE, np.eye(2), SHAPE, CFG)[1]
    assert "malformed" in plan_roi(p, SIZE, [[1, 2], [3]], SHAPE, CFG)[1]
    assert "focal" in plan_roi(p, SIZE, np.zeros((3, 3)), SHAPE, CFG)[1]
    assert "distortion" in plan_roi(p, SIZE, K, SHAPE, CFG, np.ones(3))[1]
    assert "malformed" in plan_roi(p, SIZE, K, SHAPE, CFG, full_decimate=0.0)[1]
    assert plan_roi(p, SIZE, K.tolist(), SHAPE, CFG)[0] is not None


def test_a_costly_roi_is_skipped_unless_it_needs_a_finer_decimation():
    # Uncertain: the whole image at the full frame's decimation is the full frame.
    near, why = plan_roi(prediction([0.0, 0.0, 4.0], np.eye(3) * 0.45**2), SIZE, K, SHAPE,
                         CFG, full_decimate=2.0)
    assert near is None and "cost" in why
    # Far and uncertain: a large crop at full resolution costs more than the full frame at
    # decimation 2, but the full frame is too coarse for the tag: it is searched.
    far, why = plan_roi(prediction([0.0, 0.0, 8.0], np.eye(3) * 0.45**2), SIZE, K, SHAPE, CFG,
                        full_decimate=2.0)
    assert far is not None and far.decimate == 1 and far.area_px > SHAPE[0] * SHAPE[1] / 4


def test_the_lens_distortion_moves_the_box_with_the_tag():
    D = np.array([-0.25, 0.08, 0.0, 0.0, 0.0])
    p = np.array([1.2, 0.9, 3.0])
    plain, _ = plan_roi(prediction(p), SIZE, K, SHAPE, CFG)
    bent, _ = plan_roi(prediction(p), SIZE, K, SHAPE, CFG, D)
    uv, _ = cv2.projectPoints(p.reshape(1, 3), np.zeros(3), np.zeros(3), K, D)
    u, v = uv.reshape(2)
    assert bent.x0 <= u <= bent.x1 and bent.y0 <= v <= bent.y1
    assert (bent.x0, bent.y0) != (plain.x0, plain.y0)


def test_the_prediction_for_an_image_is_the_newest_older_one_within_its_age():
    def at(z, v=None):
        return prediction([0.0, 0.0, z]) if v is None else TagPrediction(
            TAG, np.array([0.0, 0.0, z]), EXACT, None, np.asarray(v, float))

    preds = [(1.000, at(5.0)), (1.010, at(4.0)), (1.020, at(3.0, [0.0, 0.0, -2.0]))]
    assert newest_before(preds, 1.020, 0.1, 0.001).p_cam[2] == 4.0    # not the same step's
    # The newest, carried to the image's time at its velocity.
    assert newest_before(preds, 1.030, 0.1, 0.001).p_cam[2] == pytest.approx(3.0 - 0.02)
    assert newest_before(preds, 1.200, 0.1, 0.001) is None      # too old
    assert newest_before(preds, 0.999, 0.1, 0.001) is None      # none before
    assert newest_before([], 1.0, 0.1, 0.001) is None
