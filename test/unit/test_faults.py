"""Fault specs: parsed with clear errors naming the fault; the catalogue covers every kind;
the detection faults in closed form."""
import numpy as np
import pytest

from coop_landing.faults.detection import DetectionFaults
from coop_landing.faults.spec import EXPECTED, KINDS, FaultError, FaultSet, parse_fault
from coop_landing.perception.tags import TagObservation


def test_values_and_windows_parse():
    assert parse_fault("deck_delay=1.5").value == 1.5
    assert parse_fault("deck_stuck").value is None
    assert parse_fault("tag_occluded=0.5:3").value == (0.5, 3.0)
    faults = FaultSet.parse(["radio_loss=0.3", "tag_flip"])
    assert faults.get("radio_loss") == 0.3 and faults.get("tag_flip") is True
    assert faults.get("gust") is None
    assert faults.specs == ["radio_loss=0.3", "tag_flip"]


@pytest.mark.parametrize("spec, words", [
    ("bogus", "unknown fault 'bogus'"),
    ("deck_delay", "needs a value"),
    ("deck_stuck=1", "takes no value"),
    ("radio_loss=1.5", "outside [0, 1]"),
    ("radio_loss=nan", "outside"),
    ("gust=fast", "expected a number"),
    ("tag_occluded=3:1", "T0 < T1"),
    ("tag_occluded=1", "expected T0:T1"),
])
def test_bad_specs_name_what_is_wrong(spec, words):
    with pytest.raises(FaultError, match=None) as info:
        parse_fault(spec)
    assert words in str(info.value)


def test_duplicates_refused():
    with pytest.raises(FaultError, match="given twice: gust"):
        FaultSet.parse(["gust=1", "gust=2"])


def test_catalogue_covers_every_fault_kind_with_parsable_specs():
    names = {parse_fault(spec).name for spec in EXPECTED}
    assert names == set(KINDS)
    assert set(EXPECTED.values()) <= {"land", "abort", "land_or_abort"}


def observation(p, R=None):
    R = np.eye(3) if R is None else R
    return TagObservation(7, 0, 50.0, np.zeros((4, 2)), np.zeros(2), np.asarray(R, float),
                          np.asarray(p, float), np.eye(3) * 1e-4, 0.1, 0.3)


def test_tag_flip_mirrors_every_other_pose_about_the_line_of_sight():
    faults = DetectionFaults(FaultSet.parse(["tag_flip"]))
    p = np.array([0.3, -0.2, 3.0])
    R = np.array([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])  # facing the lens
    first, second, third = (faults.apply(0.1 * k, observation(p, R)) for k in range(3))
    np.testing.assert_array_equal(first.R_cam_tag, R)
    np.testing.assert_array_equal(third.R_cam_tag, R)
    np.testing.assert_allclose(second.p_cam_tag, p, atol=1e-15)     # position untouched
    flipped = second.R_cam_tag
    np.testing.assert_allclose(flipped @ flipped.T, np.eye(3), atol=1e-12)   # a rotation
    assert np.linalg.det(flipped) == pytest.approx(1.0, abs=1e-12)
    # The tag normal (its z axis, up to sign) mirrored about the line of sight: the same
    # angle to it, the other side of it.
    sight = p / np.linalg.norm(p)
    mirrored = 2.0 * (R[:, 2] @ sight) * sight - R[:, 2]
    np.testing.assert_allclose(np.abs(flipped[:, 2]), np.abs(mirrored), atol=1e-12)
    assert abs(flipped[:, 2] @ R[:, 2]) < 1.0 - 1e-3


def test_tag_jump_displaces_the_first_detection_of_each_second():
    faults = DetectionFaults(FaultSet.parse(["tag_jump=2.0"]))
    p = np.array([0.0, 0.0, 3.0])
    moved = [float(faults.apply(t, observation(p)).p_cam_tag[0])
             for t in (10.01, 10.5, 10.9, 11.0, 11.3, 13.2)]
    assert moved == [2.0, 0.0, 0.0, 2.0, 0.0, 2.0]


def test_no_detection_fault_leaves_the_detection_alone():
    faults = DetectionFaults(FaultSet.parse(["radio_loss=0.3"]))
    obs = observation([0.1, 0.2, 3.0])
    assert faults.apply(5.0, obs) is obs
