"""The deck actuator's fault hook (deck_delay): the platform's actuation held back."""
from __future__ import annotations


class ActuationHold:
    """deck_delay=S: the platform holds its actuation back for the first S s after it
    first wanted to move (paper Experiment 3). delay_s None: no hold."""

    def __init__(self, delay_s: float | None) -> None:
        self.delay_s = delay_s
        self.wanted_since: float | None = None

    def accepts(self, t: float) -> bool:
        if self.delay_s is None:
            return True
        if self.wanted_since is None:
            self.wanted_since = t
        return t - self.wanted_since >= self.delay_s
