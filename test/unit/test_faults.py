"""Fault specs: parsed with clear errors naming the fault; the catalogue covers every kind."""
import pytest

from coop_landing.experiments.faults import EXPECTED, KINDS, FaultError, FaultSet, parse_fault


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
