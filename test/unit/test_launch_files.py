"""Every launch file parses and passes roslaunch-check (its packages, nodes and
arguments resolve), and every argument a user can set says what it is (`doc=`, shown by
`roslaunch --ros-args`)."""
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

LAUNCH = sorted((Path(__file__).resolve().parents[2] / "launch").glob("*.launch"))


@pytest.mark.parametrize("path", LAUNCH, ids=lambda p: p.name)
def test_every_settable_arg_has_a_doc(path):
    root = ET.parse(path).getroot()
    assert root.tag == "launch"
    settable = [a for a in root.findall("arg") if "value" not in a.attrib]
    assert settable, f"{path.name}: no argument"
    missing = [a.get("name") for a in settable if not a.get("doc", "").strip()]
    assert not missing, f"{path.name}: arguments without doc=: {missing}"


@pytest.mark.parametrize("path", LAUNCH, ids=lambda p: p.name)
def test_roslaunch_check_passes(path):
    rlutil = pytest.importorskip("roslaunch.rlutil")
    # Required arguments (drone.launch fcu_url, replay.launch bag) stay unset.
    assert rlutil.check_roslaunch(str(path), ignore_unset_args=True) is None


def test_there_are_launch_files():
    assert len(LAUNCH) >= 8
