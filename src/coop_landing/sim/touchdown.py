"""Touchdown figures and the landing outcome, from physics contacts (DESIGN.md).

At the first contact between the landing gear and the deck the figures are taken: drone
and deck pitch in the platform's plane of travel (pitch of the thrust axis / deck normal,
FLU sign: atan2(n . x_platform, n . z_world)), their difference, the relative velocity
split along the deck normal and in the deck plane, and the offset of the drone from the
deck centre in the deck plane. The outcome is then decided:

    landed   on the deck for `landed_dwell_s` after first contact, never tipped
    bounced  left the deck (> 5 cm above it) for more than 0.2 s after touching it
    tipped   body axis more than `tip_over_angle_rad` from the deck normal
    missed   touched the ground, or slid off the deck, without a landing
    crashed  hit the AGV's chassis or the ground hard (> 2 m/s), or fell over on it
Pure: the world feeds it its states and contacts every step.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

BOUNCE_GAP_S = 0.2
BOUNCE_HEIGHT_M = 0.05
CRASH_SPEED_M_S = 2.0


class Outcome(enum.Enum):
    """How a landing attempt ended (DESIGN.md's names)."""

    PENDING = "pending"
    LANDED = "landed"
    MISSED = "missed"
    BOUNCED = "bounced"
    TIPPED = "tipped"
    TIMEOUT = "timeout"
    ABORTED = "aborted"
    CRASHED = "crashed"
    TARGET_LOST = "target_lost"
    WINDOW_MISSED = "window_missed"      # the platform reached a no-landing zone first
    ERROR = "error"                      # the run raised: a bug, reported, never a landing


@dataclass(frozen=True)
class TouchdownFigures:
    """Taken at the first deck contact; angles [rad], speeds [m/s], offset [m]."""

    time_s: float
    quad_pitch: float
    deck_pitch: float
    pitch_error: float
    normal_speed: float
    tangential_speed: float
    offset: float


def plane_pitch(axis: np.ndarray, heading: float) -> float:
    """Pitch of a unit axis in the vertical plane of travel (FLU sign) [rad]."""
    forward = np.array([math.cos(heading), math.sin(heading), 0.0])
    return math.atan2(float(axis @ forward), float(axis[2]))


class TouchdownMonitor:
    """Feed `update` every physics step after the landing has started."""

    def __init__(self, deck_size_m: float, gear_height_m: float, landed_dwell_s: float,
                 tip_over_angle_rad: float) -> None:
        self.half = deck_size_m / 2.0
        self.gear = gear_height_m
        self.dwell = landed_dwell_s
        self.tip = tip_over_angle_rad
        self.figures: TouchdownFigures | None = None
        self.outcome = Outcome.PENDING
        self.reason = ""
        self._last_deck_contact = -math.inf
        self._before: tuple | None = None   # (quad, deck) of the previous step

    @property
    def done(self) -> bool:
        return self.outcome is not Outcome.PENDING

    @property
    def contact_seen(self) -> bool:
        """Any deck, chassis or ground contact so far."""
        return self.done or self.figures is not None

    def _finish(self, outcome: Outcome, reason: str) -> None:
        if not self.done:
            self.outcome, self.reason = outcome, reason

    @staticmethod
    def _figures(t: float, quad, deck) -> TouchdownFigures:
        rel = quad.p - deck.centre
        v_rel = quad.v - deck.velocity - np.cross(deck.omega_world, rel)
        v_n = float(v_rel @ deck.normal)
        tangential = float(np.linalg.norm(v_rel - v_n * deck.normal))
        in_plane = rel - float(rel @ deck.normal) * deck.normal
        quad_pitch = plane_pitch(quad.R[:, 2], deck.heading)
        deck_pitch = plane_pitch(deck.normal, deck.heading)
        return TouchdownFigures(t, quad_pitch, deck_pitch, abs(quad_pitch - deck_pitch),
                                -v_n, tangential, float(np.linalg.norm(in_plane)))

    def update(self, t: float, quad, deck, contacts) -> Outcome:
        """quad: BodyState; deck: DeckTruth; contacts: Contacts (sim.world)."""
        if self.done:
            return self.outcome
        before, self._before = self._before, (quad, deck)
        z_body = quad.R[:, 2]
        rel = quad.p - deck.centre
        height = float(rel @ deck.normal)
        in_plane = rel - height * deck.normal
        tilt = math.acos(max(-1.0, min(1.0, float(z_body @ deck.normal))))
        speed = float(np.linalg.norm(quad.v - deck.platform_velocity))
        if contacts.deck:
            self._last_deck_contact = t
            if self.figures is None:
                # The physics step that made the contact has already resolved it: the
                # figures are the state just before that step.
                self.figures = self._figures(t, *(before or (quad, deck)))
        if contacts.agv_body:
            self._finish(Outcome.CRASHED, "hit the AGV's chassis")
        elif contacts.ground:
            if speed > CRASH_SPEED_M_S:
                self._finish(Outcome.CRASHED, f"hit the ground at {speed:.2f} m/s")
            else:
                self._finish(Outcome.MISSED, "touched the ground, not the deck")
        elif self.figures is not None:
            off_deck = max(abs(float(in_plane @ deck.R[:, 0])),
                           abs(float(in_plane @ deck.R[:, 1]))) > self.half
            if tilt > self.tip:
                self._finish(Outcome.TIPPED, f"body {math.degrees(tilt):.0f} deg from the "
                                             f"deck normal")
            elif off_deck and height < self.gear + BOUNCE_HEIGHT_M:
                self._finish(Outcome.MISSED, "slid off the deck")
            elif (t - self._last_deck_contact > BOUNCE_GAP_S
                  and height > self.gear + BOUNCE_HEIGHT_M):
                self._finish(Outcome.BOUNCED, f"left the deck {height - self.gear:.2f} m")
            elif t - self.figures.time_s >= self.dwell and contacts.deck:
                self._finish(Outcome.LANDED, f"on the deck for {self.dwell:.1f} s")
        return self.outcome
