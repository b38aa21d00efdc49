"""The deck actuator's fault hook (deck_delay): the platform's actuation held back."""
from __future__ import annotations


class ActuationHold:
    """deck_delay=S: the platform holds its actuation back for the first S s after it
    first wanted to tilt to a plan's target (TRACK), and holds the deck level before that
    (no servo motion either): "the mobile platform initially maintained a horizontal
    attitude (0 deg)" (paper Experiment 3). delay_s None: no hold."""

    def __init__(self, delay_s: float | None) -> None:
        self.delay_s = delay_s
        self.wanted_since: float | None = None

    def accepts(self, t: float, tracking: bool = True) -> bool:
        """Whether a command at t [s] is carried out; tracking False: a servo command,
        which does not start the hold."""
        if self.delay_s is None:
            return True
        if self.wanted_since is None:
            if not tracking:
                return False
            self.wanted_since = t
        return t - self.wanted_since >= self.delay_s
