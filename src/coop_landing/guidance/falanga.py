"""The unilateral predictive baseline after Falanga et al. (2017): the same two-stage
planner, but to a level deck (tilt limit zero, so the terminal acceleration relative to
the platform is zero and the drone touches down level), replanning on its own tag
detections, drone-only sensing; the deck never tilts."""
from __future__ import annotations

import dataclasses

from coop_landing.config import Config


def level_deck_config(config: Config) -> Config:
    """The planner's configuration for a deck that never tilts."""
    return dataclasses.replace(
        config, platform=dataclasses.replace(config.platform, tilt_max_rad=0.0))
