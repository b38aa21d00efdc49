"""The package's data directory in a source checkout and in a catkin install's layout."""
from pathlib import Path

from coop_landing.package_paths import share_dir


def test_the_checkout_is_its_own_share_dir():
    root = Path(__file__).resolve().parents[2]
    assert share_dir() == root and (root / "config").is_dir()


def test_an_install_finds_share_beside_lib(tmp_path):
    module = tmp_path / "lib" / "python3" / "dist-packages" / "coop_landing" / "package_paths.py"
    module.parent.mkdir(parents=True)
    module.write_text("")
    share = tmp_path / "share" / "coop_landing"
    (share / "config").mkdir(parents=True)
    (share / "package.xml").write_text("<package/>")
    assert share_dir(module) == share
