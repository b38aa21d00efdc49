"""The quad threshold's contrast floor (perception/detector_options.py) reaches the C
detector: a faint tag is found at the library's default floor and not above its contrast,
a strong one at both; a foreign object or a bad value is refused by name."""
import dataclasses

import apriltag
import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.perception.detector_options import (
    LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF,
    DetectorOptionsError,
    min_white_black_diff,
    set_min_white_black_diff,
)
from coop_landing.perception.tag_family import tag_texture
from coop_landing.perception.tags import TagDetector

CONFIG = load_config()
TAG = CONFIG.platform.tag_id
K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
ARGS = {"threads": 1, "decimate": 2.0, "blur": 0.0, "refine_edges": True}


def faint_tag(contrast: float, seed: int = 3) -> np.ndarray:
    """A frontal tag whose black and white differ by `contrast` grey levels around 120, on
    a grey frame with 3 grey levels of sensor noise."""
    rng = np.random.default_rng(seed)
    tex = tag_texture(TAG, 8).astype(float) / 255.0          # 0 black, 1 white
    image = np.full((480, 640), 120.0)
    image[150:150 + tex.shape[0], 250:250 + tex.shape[1]] = 120.0 + contrast * (tex - 0.5)
    return np.clip(image + rng.normal(0.0, 3.0, image.shape), 0, 255).astype(np.uint8)


def detector(floor: int) -> TagDetector:
    cfg = dataclasses.replace(CONFIG.perception, min_white_black_diff=floor, roi=False)
    return TagDetector(cfg, CONFIG.estimator, {TAG: 0.40})


def test_the_floor_is_written_into_the_c_detector_and_read_back():
    d = apriltag.apriltag("tag36h11", threads=1, maxhamming=1, decimate=2.0, blur=0.0,
                          refine_edges=True)
    assert min_white_black_diff(d, **ARGS) == LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF
    set_min_white_black_diff(d, 50, **ARGS)
    assert min_white_black_diff(d, **ARGS) == 50


def test_a_tag_fainter_than_the_floor_is_not_found_and_one_above_it_is():
    faint, strong = faint_tag(30.0), faint_tag(150.0)
    default, high = detector(LIBRARY_DEFAULT_MIN_WHITE_BLACK_DIFF), detector(50)
    assert len(default.detect(faint, K)[0]) == 1      # the library's floor finds it
    assert high.detect(faint, K)[0] == []             # 30 grey levels < 50: not segmented
    assert len(default.detect(strong, K)[0]) == 1
    assert len(high.detect(strong, K)[0]) == 1
    # The same pose from either floor where both find the tag.
    np.testing.assert_allclose(high.detect(strong, K)[0][0].p_cam_tag,
                               default.detect(strong, K)[0][0].p_cam_tag, atol=1e-3)


def test_the_configured_floor_is_the_one_every_decimation_gets():
    det = detector(50)
    for decimate in (1.0, 3.0):
        d = det._detector(decimate)
        assert min_white_black_diff(d, threads=1, decimate=decimate, blur=0.0,
                                    refine_edges=True) == 50


@pytest.mark.parametrize("thing", [object(), "apriltag", np.zeros(8)])
def test_something_other_than_the_detector_is_refused_by_name(thing):
    with pytest.raises(DetectorOptionsError, match="not a python3-apriltag detector"):
        set_min_white_black_diff(thing, 50, **ARGS)


def test_a_detector_built_otherwise_than_stated_is_refused_naming_the_field():
    d = apriltag.apriltag("tag36h11", threads=1, decimate=3.0)
    with pytest.raises(DetectorOptionsError, match="quad_decimate reads 3.0, expected 2.0"):
        set_min_white_black_diff(d, 50, **ARGS)


@pytest.mark.parametrize("value", [-1, 256])
def test_a_floor_outside_the_grey_levels_is_refused(value):
    d = apriltag.apriltag("tag36h11", threads=1, decimate=2.0)
    with pytest.raises(DetectorOptionsError, match="not a grey level"):
        set_min_white_black_diff(d, value, **ARGS)
