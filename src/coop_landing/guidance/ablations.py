"""The cooperative method with one mechanism taken out (the ablation rows of Table II):
same world, same seeds, the same sequencer, planner and EKF, so that a difference is the
mechanism's.

- `no_eq24`: no visual servo (deck_control/servo off): the deck stays level until it must
  start tracking phi_opt;
- `no_platform_camera`: the platform's upward camera off: no z^p, the relative position
  from the drone camera alone (and the AGV's own localisation);
- `level_deck`: the platform's radio state and z^p, but a deck held level (the planner's
  and the platform's tilt limit 0, so phi_opt = 0; no servo; the world's deck still the
  stabilised one, held level against the chassis): against `no_eq24` it isolates what
  tilting the deck to phi_opt buys, beside having the platform's state.

The fourth ablation of the issue, a passive deck fixed at phi_opt, needs a planner whose
terminal pitch is pinned to a fixed non-zero deck angle; it is not built."""
from __future__ import annotations

import dataclasses

from coop_landing.config import Config

ABLATIONS = ("no_eq24", "no_platform_camera", "level_deck")


def cooperative(method: str) -> bool:
    """The proposed method or one of its ablations: radio, platform and commit checks."""
    return method == "proposed" or method in ABLATIONS


def ablation_config(config: Config, method: str) -> Config:
    """The configuration the method flies with (unchanged for all but the ablations)."""
    if method == "no_eq24":
        return dataclasses.replace(config, deck_control=dataclasses.replace(
            config.deck_control, servo=False))
    if method == "level_deck":
        return dataclasses.replace(
            config, platform=dataclasses.replace(config.platform, tilt_max_rad=0.0),
            deck_control=dataclasses.replace(config.deck_control, servo=False))
    return config


def platform_camera(method: str) -> bool:
    """Whether the platform's upward camera gives z^p."""
    return method != "no_platform_camera"
