"""Touchdown figures and the landing outcome, from physics contacts, judged by the one
touchdown standard (DESIGN.md, config/touchdown.yaml, standard.py).

At the first contact between the landing gear and the deck the figures are taken: drone
and deck pitch in the platform's plane of travel (pitch of the thrust axis / deck normal,
FLU sign: atan2(n . x_platform, n . z_world)), their difference, the relative velocity
split along the deck normal and in the deck plane, the offset of the drone from the deck
centre in the deck plane, and the gear outline's margin inside the deck's edges. The
outcome is then decided:

    unsafe   the first contact broke the standard (speeds, pitch mismatch, footprint)
    landed   on the deck for `dwell_s` after the first contact, none of the below
    bounced  out of contact, the gear's lowest corner more than `bounce_height_m` above
             the deck, after touching it (rocking on one skid is not a bounce)
    slid     the gear's centre moved more than `max_slide_m` over the deck (relative to
             it) since the first contact, or the body's centre went past the deck's edge
    tipped   body axis more than `max_tilt_rad` from the deck normal
    missed   touched the ground, not the deck
    crashed  hit the AGV's chassis or the ground hard (> 2 m/s)
Every one but `landed` is a contact outside the standard. Pure: the world feeds it its
states and contacts every step.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import QuadrotorConfig, TouchdownConfig
from coop_landing.standard import footprint_margin, gear_corners, violations

CRASH_SPEED_M_S = 2.0


class Outcome(enum.Enum):
    """How a landing attempt ended (DESIGN.md's names)."""

    PENDING = "pending"
    LANDED = "landed"
    MISSED = "missed"
    BOUNCED = "bounced"
    SLID = "slid"
    TIPPED = "tipped"
    UNSAFE = "unsafe"                    # a first contact outside the touchdown standard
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
    footprint_margin: float = math.nan   # [m] the gear outline inside the deck's edges


def plane_pitch(axis: np.ndarray, heading: float) -> float:
    """Pitch of a unit axis in the vertical plane of travel (FLU sign) [rad]."""
    forward = np.array([math.cos(heading), math.sin(heading), 0.0])
    return math.atan2(float(axis @ forward), float(axis[2]))


class TouchdownMonitor:
    """Feed `update` every physics step after the landing has started."""

    def __init__(self, standard: TouchdownConfig, quad: QuadrotorConfig,
                 deck_size_m: float) -> None:
        self.standard = standard
        self.half = deck_size_m / 2.0
        self.deck_size = deck_size_m
        self.gear = quad.gear_height_m
        self.footprint = quad.gear_footprint_m
        self.figures: TouchdownFigures | None = None
        self.outcome = Outcome.PENDING
        self.reason = ""
        self._contact_at: np.ndarray | None = None   # the gear's centre in the deck then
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

    def _figures(self, t: float, quad, deck) -> TouchdownFigures:
        rel = quad.p - deck.centre
        v_rel = quad.v - deck.velocity - np.cross(deck.omega_world, rel)
        v_n = float(v_rel @ deck.normal)
        tangential = float(np.linalg.norm(v_rel - v_n * deck.normal))
        in_plane = rel - float(rel @ deck.normal) * deck.normal
        quad_pitch = plane_pitch(quad.R[:, 2], deck.heading)
        deck_pitch = plane_pitch(deck.normal, deck.heading)
        margin = footprint_margin(quad.p, quad.R, self.gear, self.footprint, deck.centre,
                                  deck.R, self.deck_size)
        return TouchdownFigures(t, quad_pitch, deck_pitch, abs(quad_pitch - deck_pitch),
                                -v_n, tangential, float(np.linalg.norm(in_plane)), margin)

    def _gear_on_deck(self, quad, deck) -> np.ndarray:
        """(2,) the gear's centre in the deck plane (deck coordinates)."""
        foot = quad.p - self.gear * quad.R[:, 2]
        return (deck.R.T @ (foot - deck.centre))[:2]

    def update(self, t: float, quad, deck, contacts) -> Outcome:
        """quad: BodyState; deck: DeckTruth; contacts: Contacts (sim.world)."""
        if self.done:
            return self.outcome
        std = self.standard
        before, self._before = self._before, (quad, deck)
        z_body = quad.R[:, 2]
        in_deck = deck.R.T @ (quad.p - deck.centre)     # x, y in the deck plane, n height
        tilt = math.acos(max(-1.0, min(1.0, float(z_body @ deck.normal))))
        speed = float(np.linalg.norm(quad.v - deck.platform_velocity))
        if contacts.deck and self.figures is None:
            # The physics step that made the contact has already resolved it: the
            # figures (and the gear's place on the deck) are the state just before it.
            q0, d0 = before or (quad, deck)
            f = self.figures = self._figures(t, q0, d0)
            self._contact_at = self._gear_on_deck(q0, d0)
            broken = violations(std, f.normal_speed, f.tangential_speed, f.pitch_error,
                                f.footprint_margin)
            if broken:
                self._finish(Outcome.UNSAFE, "touched the deck outside the touchdown "
                                             "standard: " + "; ".join(broken))
        if contacts.agv_body:
            self._finish(Outcome.CRASHED, "hit the AGV's chassis")
        elif contacts.ground:
            if speed > CRASH_SPEED_M_S:
                self._finish(Outcome.CRASHED, f"hit the ground at {speed:.2f} m/s")
            else:
                self._finish(Outcome.MISSED, "touched the ground, not the deck")
        elif self.figures is not None:
            off_deck = max(abs(float(in_deck[0])), abs(float(in_deck[1]))) > self.half
            slide = float(np.linalg.norm(self._gear_on_deck(quad, deck) - self._contact_at))
            lowest = float(np.min((gear_corners(quad.p, quad.R, self.gear, self.footprint)
                                   - deck.centre) @ deck.normal))
            if tilt > std.max_tilt_rad:
                self._finish(Outcome.TIPPED, f"body {math.degrees(tilt):.0f} deg from the "
                                             f"deck normal")
            elif not contacts.deck and lowest > std.bounce_height_m:
                self._finish(Outcome.BOUNCED, f"left the deck {lowest:.2f} m after "
                                              f"touching it")
            elif off_deck:
                self._finish(Outcome.SLID, "slid off the deck")
            elif slide > std.max_slide_m:
                self._finish(Outcome.SLID, f"slid {100 * slide:.0f} cm over the deck after "
                                           f"touching it")
            elif t - self.figures.time_s >= std.dwell_s and contacts.deck:
                self._finish(Outcome.LANDED, f"on the deck for {std.dwell_s:.1f} s within "
                                             f"the touchdown standard")
        return self.outcome
