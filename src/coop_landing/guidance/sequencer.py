"""The drone-side landing sequencer: every decision of one landing, in one object that the
in-process runner and the ROS graph both host (the runner steps it in its loop; the
`supervisor` node on each odometry message; the `planner` and `controller` nodes use its
gating and flight rules). Pure: plain values in, plain values out, no world, no ROS; it
sees only what the drone really has at time t - its odometry, the estimate (EKF + the
radio's deck report), the current plan, the planner's last sign of life.

Phases (DESIGN.md): IDLE -> ACQUIRE (landing command) -> APPROACH (a cooperative plan) ->
COMMIT (touchdown within commit_s) -> TOUCHDOWN (motors to idle) -> LANDED (on the deck,
moving with it, for landed_dwell_s; thresholds: config/supervisor.yaml); GO_AROUND
(commit blocked: guidance/supervisor.py) and back to APPROACH with the next plan; ABORT
from any phase. Checks each step, in this order:
the landing lane (radio) ran out, odometry jump, radio link stale, planner silent, no
estimate by acquire_limit_s, in ACQUIRE no relative sigma down to acquire_sigma_m by
acquire_fix_limit_s (no camera has fixed where the deck is: until then the drone flies to
where the cameras can find the deck of the AGV's fix, `acquisition_plan`, and a fix as
coarse as a plain GNSS one never lands; with an RTK fix on both vehicles the relative
sigma is that small without a camera, and the commit's commit_sigma_m decides),
max_go_arounds go-arounds reached; then the commit checks (with the platform's departure
from the plan's motion), the commit, the motor cut, the dwell.
An abort names its outcome (sim/touchdown.py's names: aborted, window_missed, target_lost).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import Config, SupervisorConfig
from coop_landing.control.offboard import Reference
from coop_landing.control.offboard_entry import yaw_of
from coop_landing.estimation.estimate import Estimate, PlatformReport
from coop_landing.guidance.landing import motors_to_idle
from coop_landing.guidance.reference import (
    acquisition_goal,
    go_around_goal,
    plan_reference,
    replan_start,
)
from coop_landing.guidance.supervisor import DeckReport, Phase, Supervisor
from coop_landing.planning.plan import DroneState, Plan, PlanKind, PlanStatus

DONE = (Phase.LANDED, Phase.ABORT)
CUT_PHASES = (Phase.TOUCHDOWN, Phase.LANDED)
PLANNING_PHASES = (Phase.ACQUIRE, Phase.PLAN, Phase.APPROACH, Phase.GO_AROUND)

ABORTED, WINDOW_MISSED, TARGET_LOST = "aborted", "window_missed", "target_lost"


@dataclass(frozen=True)
class Step:
    """What one step decided: the phase and the reason of its latest transition, whether
    the motors are at idle, a go-around begun at this step (its reason: the host plans
    the hold with `go_around_plan` and hands it to `on_plan`), the outcome of an abort."""

    phase: Phase
    reason: str
    motors_cut: bool
    go_around: str | None = None
    outcome: str | None = None


def committed(rules: SupervisorConfig, t: float, plan: Plan | None) -> bool:
    """A cooperative plan whose touchdown is within commit_s: no more replans."""
    return plan is not None and plan.kind is not PlanKind.HOLD and \
        plan.touchdown_time - t < rules.commit_s


def may_replan(rules: SupervisorConfig, t: float, phase: Phase, plan: Plan | None) -> bool:
    """Whether a replan (when its period is due) may run now: the landing is under way and
    not committed, and a hold (a go-around's) is flown to within hold_flown_s of its end -
    except the acquisition hold, replanned at every period (a camera's fix ends it)."""
    if phase not in PLANNING_PHASES or committed(rules, t, plan):
        return False
    return not (plan is not None and plan.kind is PlanKind.HOLD
                and plan.status is not PlanStatus.ACQUIRE
                and t < plan.touchdown_time - rules.hold_flown_s)


def takes_plan(new: Plan, current: Plan | None) -> bool:
    """A replan replaces the current plan when it is cooperative, or when there is none."""
    return new.kind is PlanKind.COOPERATIVE or current is None


def closes_window(plan: Plan) -> bool:
    """The planner's answer that the landing window has closed (a hold for that reason)."""
    return plan.kind is PlanKind.HOLD and plan.status is PlanStatus.WINDOW_MISSED


def replan_from(rules: SupervisorConfig, t: float, plan: Plan | None, od
                ) -> DroneState | None:
    """The state a replan at t starts from (guidance/reference.py's replan_start), with the
    odometry carried to t; None when the odometry is older than odometry_too_old_s."""
    age = t - od.t
    if age > rules.odometry_too_old_s:
        return None
    return replan_start(rules, t, plan, od.p + od.v * max(age, 0.0), od.v)


def camera_fixed(rules: SupervisorConfig, estimate: Estimate) -> bool:
    """Whether the relative position is known as well as a camera knows it
    (acquire_sigma_m): a landing may be planned."""
    return estimate.sigma_relative <= rules.acquire_sigma_m


def acquisition_plan(rules: SupervisorConfig, planner, t: float, od, plan: Plan | None,
                     estimate: Estimate) -> Plan | None:
    """Before a camera has fixed the platform (camera_fixed): not a landing but a hold to
    where both cameras can find their tags (acquisition_goal, guidance/reference.py: behind
    the estimated deck at the drone's height), moving with the platform - replanned as any
    hold, from the state replan_from gives (None: odometry too old)."""
    start = replan_from(rules, t, plan, od)
    if start is None:
        return None
    platform = estimate.platform_at(t)
    target, T = acquisition_goal(rules, np.asarray(start.p_world, float), platform)
    hold = planner.go_around(t, start, target, platform.v_world, T,
                             f"acquire: no camera fix yet (relative sigma "
                             f"{estimate.sigma_relative:.2f} m > {rules.acquire_sigma_m} m)")
    return dataclasses.replace(hold, status=PlanStatus.ACQUIRE)


def go_around_plan(rules: SupervisorConfig, planner, t: float, od, plan: Plan,
                   estimate: Estimate, reason: str, level_fallback: bool) -> Plan:
    """The go-around hold: climb away, moving with the platform, from the odometry carried
    to t. The deck keeps its target meanwhile (the next plan will most likely want it),
    unless the next plans are for a level touchdown."""
    platform = estimate.platform_at(t)
    p_now = od.p + od.v * max(t - od.t, 0.0)
    target, T = go_around_goal(rules, p_now, platform)
    hold = planner.go_around(t, DroneState(p_now, od.v, plan.sample(t)[2]), target,
                             platform.v_world, T, f"go-around: {reason}")
    return dataclasses.replace(hold, deck_target_rad=0.0 if level_fallback
                               else plan.deck_target_rad)


class FlightCommand:
    """What the controller flies in each phase: before a plan (or an estimate), the host's
    hold point; the plan (plan_reference: its point, then onto the deck along the reported
    deck normal); TOUCHDOWN and LANDED: motors to idle; ABORT: climb climb_m above where it
    was and hold."""

    def __init__(self, config: Config) -> None:
        self.gear_m = config.quadrotor.gear_height_m
        self.jerk_lead_s = config.controller.jerk_lead_s
        self.touchdown_speed_m_s = config.planner.touchdown_speed_m_s
        self.rules = config.supervisor
        self.climb_to: Reference | None = None

    def reference(self, t: float, phase: Phase, od, plan: Plan | None,
                  estimate: Estimate | None, hold: Reference) -> tuple[Reference, bool]:
        """(reference, motors cut)."""
        if phase in CUT_PHASES:
            return Reference.hold(od.p, yaw_of(od.R)), True
        if phase is Phase.ABORT:
            if self.climb_to is None:
                self.climb_to = Reference.hold(
                    od.p + np.array([0.0, 0.0, self.rules.climb_m]), yaw_of(od.R))
            return self.climb_to, False
        if phase is Phase.IDLE or plan is None or estimate is None:
            return hold, False
        return plan_reference(t, plan, estimate.platform_at(t), estimate.deck_normal,
                              self.gear_m, self.jerk_lead_s, self.touchdown_speed_m_s,
                              self.rules.keep_descending_m), False


class LandingSequencer:
    def __init__(self, config: Config, commit_checks: bool = True) -> None:
        """commit_checks: the cooperative commit and decision-height checks (off for the
        unilateral baselines, which have no deck to judge)."""
        self.rules = r = config.supervisor
        self.sup = Supervisor(config.platform, r, config.deck_control.track_margin_s)
        self.gear_m = config.quadrotor.gear_height_m
        self.link_timeout_s = config.radio.link_timeout_s
        self.commit_checks = commit_checks
        self.persistence_s = config.planner.platform_accel_persistence_s
        self.t_command: float | None = None
        self.plan: Plan | None = None
        self.replans = 0
        self.cut = False
        self.outcome: str | None = None
        self.deck_error = 0.0                 # [rad] deck vs its target at the last check
        self.t_go_around = -math.inf
        self.plan_before_go_around: Plan | None = None
        self._on_deck_since: float | None = None
        self.fixed = False                    # a relative sigma down to acquire_sigma_m seen
        self._closing_prev: tuple[float, float] | None = None    # (odometry t, [m/s])

    @property
    def phase(self) -> Phase:
        return self.sup.phase

    @property
    def reason(self) -> str:
        return self.sup.history[-1].reason if self.sup.history else ""

    def result(self, go_around: str | None = None) -> Step:
        return Step(self.phase, self.reason, self.cut, go_around, self.outcome)

    # -- events ------------------------------------------------------------------------------
    def command(self, t: float) -> None:
        """The operator's landing command (accepted: guidance/readiness.py decides)."""
        self.t_command = t
        self.sup.to(t, Phase.ACQUIRE, "landing command")

    def on_deck_report(self, report: PlatformReport) -> None:
        """The platform's radio report: its deck, for the commit's deck checks."""
        self.sup.deck.update(DeckReport(report.t, report.pitch, report.pitch_rate,
                                        report.pitch_target))

    def abort(self, t: float, outcome: str, reason: str) -> Step:
        """End the attempt: climb and hold (FlightCommand). Also the baselines' own aborts."""
        if self.phase not in DONE:
            self.outcome = outcome
            self.sup.to(t, Phase.ABORT, f"{outcome}: {reason}")
        return self.result()

    def window_closing(self, t: float, reason: str) -> None:
        """The planner's answer that the landing window has closed (closes_window): abort."""
        if self.phase not in DONE and not self.cut:
            self.abort(t, ABORTED, f"landing window closing: {reason}")

    def on_plan(self, t: float, plan: Plan) -> bool:
        """A plan the planner published (its own choice: takes_plan, or a go-around's
        hold), which the controller flies: taken (True), unless the landing is over, the
        motors are cut, or it was computed before the latest go-around (superseded)."""
        if self.phase in DONE or self.cut or plan.t0 < self.t_go_around:
            return False
        self.plan = plan
        if plan.kind is PlanKind.COOPERATIVE:
            self.replans += 1
            if self.phase in PLANNING_PHASES:
                self.sup.to(t, Phase.APPROACH, f"plan {plan.sequence}: touchdown in "
                            f"{plan.t_f:.2f} s")
        return True

    # -- the step ----------------------------------------------------------------------------
    def step(self, t: float, od, estimate: Estimate | None,
             planner_alive_t: float | None) -> Step:
        """One decision at t [s] from the odometry `od` (t, p, v, R), the estimate (None: not
        yet) and the planner's last sign of life [s] (None: none since the command)."""
        sup, est, plan, rules = self.sup, estimate, self.plan, self.rules
        if self.phase is Phase.IDLE or self.phase in DONE:
            return self.result()
        if est is not None and est.lane_remaining_m is not None and \
                est.lane_remaining_m <= 0.0 and not self.cut:
            return self.abort(t, WINDOW_MISSED, "the platform reached the no-landing zone "
                              "before touchdown")
        if sup.odometry.jumped(od):
            return self.abort(t, ABORTED, f"odometry jump: position moved "
                              f"{sup.odometry.last_jump_m:.2f} m beyond its velocity between "
                              "samples")
        if est is not None and est.report_t is not None and not self.cut and \
                t - est.report_t > self.link_timeout_s:
            return self.abort(t, ABORTED, f"radio link stale: no platform state for "
                              f"{t - est.report_t:.2f} s > {self.link_timeout_s} s")
        silent = t - (planner_alive_t if planner_alive_t is not None else self.t_command)
        # Through a go-around too: once its hold is flown the controller follows the last
        # plan onto the deck (a planner killed mid-approach had the drone touch down on the
        # hold's end with no plan, session 7).
        if self.phase in PLANNING_PHASES and silent > rules.planner_silent_s:
            return self.abort(t, ABORTED, f"planner silent for {silent:.2f} s > "
                              f"{rules.planner_silent_s} s")
        if est is None:
            if t - self.t_command > rules.acquire_limit_s:
                return self.abort(t, TARGET_LOST, f"no platform estimate after "
                                  f"{rules.acquire_limit_s} s")
            return self.result()
        self.fixed = self.fixed or camera_fixed(rules, est)
        if self.commit_checks and not self.fixed and self.phase is Phase.ACQUIRE and \
                t - self.t_command > rules.acquire_fix_limit_s:
            return self.abort(t, TARGET_LOST, f"no camera fix of the platform after "
                              f"{rules.acquire_fix_limit_s} s: relative sigma "
                              f"{est.sigma_relative:.2f} m > {rules.acquire_sigma_m} m")
        if sup.go_arounds >= rules.max_go_arounds and not self.cut:
            return self.abort(t, ABORTED, f"{sup.go_arounds} go-arounds without a landing")
        platform = est.platform_at(t)
        p_deck, v_deck = np.asarray(platform.p_deck_world), np.asarray(platform.v_world)
        cooperative = plan is not None and plan.kind is not PlanKind.HOLD
        is_committed = committed(rules, t, plan)
        if cooperative and not self.cut and self.commit_checks:
            height = float((od.p - p_deck)[2]) - self.gear_m
            sinking = float(v_deck[2] - od.v[2])
            if sup.check_due(is_committed, height, sinking):
                blocker = sup.commit_blocker(plan.touchdown_time, plan.deck_target_rad,
                                             est.sigma_relative, is_committed,
                                             est.odometry_offset_m) or \
                    sup.departure(t, plan, platform, self.persistence_s)
                if blocker is not None:
                    sup.going_around(t, blocker)
                    self.t_go_around = t
                    self.plan_before_go_around, self.plan = plan, None
                    return self.result(go_around=blocker)
                r = sup.deck.report
                self.deck_error = abs((r.pitch if r else 0.0) - plan.deck_target_rad)
        if is_committed and not self.cut:
            sup.to(t, Phase.COMMIT, f"touchdown within {rules.commit_s} s; deck and estimate "
                   "checked")
        normal = est.deck_normal
        est_height = float((od.p - p_deck) @ normal) - self.gear_m
        closing = -float((od.v - v_deck) @ normal)
        drop, prev = None, self._closing_prev      # per odometry sample, not per step
        if prev is None or od.t > prev[0]:
            drop = None if prev is None else prev[1] - closing
            self._closing_prev = (od.t, closing)
        planned = plan.touchdown_time if cooperative else None
        if not self.cut and motors_to_idle(rules, est_height, closing, t, planned, drop):
            self.cut = True
            sup.to(t, Phase.TOUCHDOWN, f"gear {est_height:.3f} m above the deck, closing at "
                   f"{closing:.2f} m/s: motors to idle")
        if self.cut:
            still = est_height < rules.on_deck_height_m and float(
                np.linalg.norm(od.v - v_deck)) < rules.on_deck_speed_m_s
            if not still:
                self._on_deck_since = None
            elif self._on_deck_since is None:
                self._on_deck_since = t
            elif t - self._on_deck_since >= rules.landed_dwell_s:
                sup.to(t, Phase.LANDED, f"on the deck for {rules.landed_dwell_s} s")
        return self.result()
