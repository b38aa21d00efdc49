"""Where the package's data (config/, urdf/) is: beside src/ in a source checkout (and the
catkin devel space, whose Python shim points into the source), or in a catkin install's
share directory (<prefix>/share/coop_landing, with <prefix>/lib/python3/dist-packages
holding this module)."""
from __future__ import annotations

from pathlib import Path

PACKAGE = "coop_landing"


def share_dir(here: Path | None = None) -> Path:
    """here: this module's file (another path: tests)."""
    here = (here or Path(__file__)).resolve()
    source = here.parents[2]
    if (source / "package.xml").is_file() and (source / "config").is_dir():
        return source
    for parent in here.parents:
        installed = parent / "share" / PACKAGE
        if (installed / "package.xml").is_file():
            return installed
    return source          # neither: the paths below it name what is missing when used
