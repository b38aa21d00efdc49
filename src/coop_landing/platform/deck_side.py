"""The platform's deck decisions, in one object for the in-process runner and the
`tilt_servo` node: the drone's plan summaries (radio) in, deck commands out.

Level without a plan; SERVO (Eq. 24, the visual servo that keeps the drone's tag in the
upward camera's view) while there is time; TRACK phi_opt once the deck must start moving to
reach it by the touchdown (delay plus rate-limited travel plus `deck_control/track_margin_s`,
control/deck.py); level again from the planned touchdown on (deck_control/
level_after_touchdown: the drone is on it), or when the drone's radio has been silent for
`radio/link_timeout_s` before the planned touchdown. A new pitch target is taken only when
it differs by more than RETARGET_RAD from the current one, and only when the actuation
accepts it (the deck_delay fault holds it back, faults/actuation.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from coop_landing.config import Config
from coop_landing.control.deck import DeckMode, DeckTiltController, link_lost_before_touchdown
from coop_landing.faults.actuation import ActuationHold

RETARGET_RAD = math.radians(0.5)    # a new target only when it differs by more than this


@dataclass(frozen=True)
class PlanSummary:
    """What the drone's radio says of its plan: the deck's target [rad], the planned
    touchdown [s, drone clock], the plan's sequence number, whether it ends on the deck
    (False: a go-around or acquisition hold, whose touchdown_time is only its end)."""

    pitch_target: float
    touchdown_time: float
    sequence: int
    landing: bool = True

    @classmethod
    def from_fields(cls, fields: dict) -> PlanSummary:
        """From a received PLAN_SUMMARY frame's fields (Plan.summary_fields)."""
        return cls(float(fields["phi_opt"]), float(fields["touchdown_time"]),
                   int(round(float(fields["plan_sequence"]))), fields["landing"] >= 0.5)


@dataclass(frozen=True)
class DeckCommand:
    """A new target for the deck joints: mode, pitch [rad], needed by [s], plan sequence."""

    mode: DeckMode
    pitch: float
    needed_by: float
    sequence: int


class DeckSide:
    def __init__(self, config: Config, hold: ActuationHold | None = None) -> None:
        self.config = config
        self.ctrl = DeckTiltController(config.deck_control, config.platform)
        self.hold = hold or ActuationHold(None)
        self.plan: PlanSummary | None = None
        self.plan_t = -math.inf
        self.target: float | None = None
        self.mode = DeckMode.LEVEL

    def refusal(self, summary: PlanSummary) -> str | None:
        """Why a summary cannot be taken (a target beyond the deck's tilt limit), or None."""
        limit = self.config.platform.tilt_max_rad
        if not abs(summary.pitch_target) <= limit + 1e-9:
            return f"phi_opt {summary.pitch_target:.3f} rad beyond the deck's {limit} rad"
        return None

    def on_plan(self, t: float, summary: PlanSummary) -> str | None:
        """A plan summary arrived at t [s]: taken (None) or refused (the reason)."""
        refusal = self.refusal(summary)
        if refusal is None:
            self.plan, self.plan_t = summary, t
        return refusal

    def step(self, t: float, pitch_now: float) -> DeckCommand | None:
        """The deck's decision at t [s] with the deck at pitch_now [rad]: a new command, or
        None (keep the current one). self.mode says what the deck is doing."""
        plan = self.plan
        if link_lost_before_touchdown(t, plan and plan.touchdown_time, self.plan_t,
                                      self.config):
            plan = None                       # the drone has gone quiet: level the deck
        self.mode = self.ctrl.mode_for(t, plan.touchdown_time if plan else None, pitch_now,
                                       plan.pitch_target if plan else None,
                                       landing=plan.landing if plan else False)
        target = plan.pitch_target if self.mode is DeckMode.TRACK else (
            0.0 if self.mode is DeckMode.LEVEL and self.target is not None else None)
        if target is None or (self.target is not None
                              and abs(self.target - target) <= RETARGET_RAD):
            return None
        if not self.hold.accepts(t):
            return None
        self.target = target
        tracking = self.mode is DeckMode.TRACK
        return DeckCommand(DeckMode.TRACK if tracking else DeckMode.LEVEL, target,
                           plan.touchdown_time if plan else 0.0, plan.sequence if plan else 0)
