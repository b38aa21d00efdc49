"""The platform's deck decisions, in one object for the in-process runner and the
`tilt_servo` node: the drone's plan summaries and servo aids (radio) in, deck commands out.

SERVO (Eq. 24, deck_control/servo): the deck turns its tag towards the drone camera (as
far as deck_control/servo_view_max_rad asks, control/deck.py), from the drone's camera pose
shared over the radio (platform/servo_aid.py), before the drone's first plan and while a
plan leaves time (not again once it tracks); its attitude (pitch and roll) is the law's
rates integrated from the last command, within deck_control/servo_tilt_max_rad, and held while
the drone's last aid is older than deck_control/servo_aid_max_age_s. TRACK phi_opt (roll
level) once the deck must start moving to reach it by the touchdown (delay plus the
rate-limited travel of both joints plus `deck_control/track_margin_s`, control/deck.py);
level again from the planned touchdown on (deck_control/level_after_touchdown: the drone is
on it), or when the drone's radio has been silent for `radio/link_timeout_s` before the
planned touchdown, or without a plan and without a fresh aid. With the servo off the deck
holds level until TRACK. A new pitch target is taken only when it differs by more than
RETARGET_RAD from the current one (0.25 deg: 0.5 deg left the deck 0.31 deg short of the
last plan's target in a servoed 1.3 m/s landing, docs/RESULTS.md session 21), and only when
the actuation accepts it (the deck_delay fault holds it back, faults/actuation.py, and holds
the servo still before it). `target` is the last TRACK (or level) target; what the platform
reports to the drone as its target is that of its last command when it was TRACK, else 0
(platform/reports.py reported_target: the servo's attitude is no target).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import Config
from coop_landing.control.deck import (
    DeckMode,
    DeckTiltController,
    camera_matrix,
    link_lost_before_touchdown,
)
from coop_landing.faults.actuation import ActuationHold
from coop_landing.platform.servo_aid import ServoAid

RETARGET_RAD = math.radians(0.25)   # a new target only when it differs by more than this
SERVO_STEP_RAD = 2e-4               # a servo command only when the attitude moved this much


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
    """A new target for the deck joints: mode, pitch [rad], needed by [s], plan sequence,
    roll [rad] (the servo's; TRACK and LEVEL hold it level)."""

    mode: DeckMode
    pitch: float
    needed_by: float
    sequence: int
    roll: float = 0.0


class DeckSide:
    def __init__(self, config: Config, hold: ActuationHold | None = None) -> None:
        self.config = config
        self.ctrl = DeckTiltController(config.deck_control, config.platform)
        self.hold = hold or ActuationHold(None)
        self.plan: PlanSummary | None = None
        self.plan_t = -math.inf
        self.mode = DeckMode.LEVEL
        self.aid: ServoAid | None = None
        self.commanded: tuple[float, float] | None = None   # last (pitch, roll) sent [rad]
        self.commanded_mode: DeckMode | None = None          # and its mode
        self.servo_attitude: tuple[float, float] | None = None
        self.servo_t = -math.inf
        self.K = camera_matrix(config.camera.drone)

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

    @property
    def target(self) -> float | None:
        """The last TRACK or LEVEL command's pitch [rad] (None: none, or the servo's since)."""
        if self.commanded is None or self.commanded_mode is DeckMode.SERVO:
            return None
        return self.commanded[0]

    def on_servo_aid(self, aid: ServoAid) -> None:
        """The drone's camera pose (SERVO_AID); an older one than the last is ignored."""
        if self.aid is None or aid.t > self.aid.t:
            self.aid = aid

    def _aid_fresh(self, t: float) -> bool:
        return self.config.deck_control.servo and self.aid is not None and \
            t - self.aid.t <= self.config.deck_control.servo_aid_max_age_s

    def step(self, t: float, pitch_now: float, roll_now: float = 0.0) -> DeckCommand | None:
        """The deck's decision at t [s] with the deck at (pitch_now, roll_now) [rad]: a new
        command, or None (keep the current one). self.mode says what the deck is doing."""
        plan = self.plan
        if link_lost_before_touchdown(t, plan and plan.touchdown_time, self.plan_t,
                                      self.config):
            plan = None                       # the drone has gone quiet: level the deck
        # TRACK's travel from the measured attitude, as the drone's deck check has it
        # (guidance/supervisor.py DeckWatch; the servo's motion still queued in the
        # actuation delay is within track_margin_s).
        mode = self.ctrl.mode_for(t, plan.touchdown_time if plan else None, pitch_now,
                                  plan.pitch_target if plan else None,
                                  landing=plan.landing if plan else False, roll_now=roll_now)
        if mode is DeckMode.SERVO and self.mode is DeckMode.TRACK:
            mode = DeckMode.TRACK             # once tracking, the deck keeps to its target
        if mode is DeckMode.LEVEL and self.plan is None and self._aid_fresh(t):
            mode = DeckMode.SERVO             # no plan yet: make the tag seen (never after
            #                                   one: a silent drone's deck levels)
        entering = mode is DeckMode.SERVO and self.mode is not DeckMode.SERVO
        self.mode = mode
        if mode is DeckMode.SERVO:
            return self._servo(t, (pitch_now, roll_now) if entering else None)
        target = plan.pitch_target if mode is DeckMode.TRACK else 0.0
        if mode is DeckMode.LEVEL and self.commanded is None:
            return None                       # never moved
        if self.commanded_mode is mode and abs(self.commanded[0] - target) <= RETARGET_RAD:
            return None
        if not self.hold.accepts(t):
            return None
        self.commanded, self.commanded_mode = (target, 0.0), mode
        return DeckCommand(mode, target, plan.touchdown_time if plan else 0.0,
                           plan.sequence if plan else 0)

    def _servo(self, t: float, start: tuple[float, float] | None) -> DeckCommand | None:
        """Eq. 24 at t [s]: the attitude integrated at the law's rates from the last command
        (from the deck's measured attitude when the servo starts), the image predicted for
        when the command takes effect. Without a fresh aid the attitude holds."""
        if start is not None or self.servo_attitude is None:
            self.servo_attitude, self.servo_t = start or (0.0, 0.0), t
        dt, self.servo_t = min(max(t - self.servo_t, 0.0), 0.1), t
        if not self._aid_fresh(t) or dt <= 0.0:
            return None
        pitch, roll = self.servo_attitude
        p = self.config.platform
        geometry = self.aid.geometry(t + p.actuation_delay_s, pitch, roll, self.K, p.tag_size_m)
        rates = self.ctrl.servo(geometry).rates
        limit = min(self.config.deck_control.servo_tilt_max_rad, p.tilt_max_rad)
        # The law's rates are the deck's own (x: roll, y: pitch); with R = Ry(pitch) Rx(roll)
        # the pitch joint turns at omega_y / cos(roll).
        new = (float(np.clip(pitch + rates[1] * dt / math.cos(roll), -limit, limit)),
               float(np.clip(roll + rates[0] * dt, -limit, limit)))
        if self.commanded is not None and max(abs(new[0] - self.commanded[0]),
                                              abs(new[1] - self.commanded[1])) < SERVO_STEP_RAD:
            self.servo_attitude = new
            return None
        if not self.hold.accepts(t, tracking=False):
            return None
        self.servo_attitude = self.commanded = new
        self.commanded_mode = DeckMode.SERVO
        plan = self.plan
        return DeckCommand(DeckMode.SERVO, new[0], plan.touchdown_time if plan else 0.0,
                           plan.sequence if plan else 0, roll=new[1])
