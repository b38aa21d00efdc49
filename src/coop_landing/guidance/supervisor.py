"""The landing supervisor's decisions (DESIGN.md's state machine), free of any runner:
the phases and the reason of every transition, whether to commit to touchdown, when to go
around, when to abort. The in-process runner uses it now; the supervisor node will wrap
the same class.

Thresholds: config/supervisor.yaml. Commit (paper Experiment 3): from commit_s before the
planned touchdown, every control tick while the gear is above go_around_min_height_m, the
relative position must be known (worst-axis sigma <= commit_sigma_m) and the deck, as last
reported over the radio, must be able to be at its target by the touchdown: moving, at the
rate it reports; still, at its rate limit after its actuation delay - unless the platform
took a target more than delay + deck_start_tolerance_s ago and the deck has not moved
("deck not moving"). Otherwise: go around. The estimate is also checked on the way down,
from the decision height on: the lowest gear height from which a go-around still stops the
descent above the deck (go_around_min_height_m plus the stopping distance at
go_around_brake_m_s2 after go_around_lag_s, at the current closing speed). The
touchdown-brake bound of stage one makes the end of the approach a slow glide along the
deck normal, so a go-around decided only commit_s out could start a few cm above the
deck; a slow, low approach (2.0 m/s from 16 m) gets a low decision height and waits for
the platform camera until the commit.
After a second go-around with a deck that has not moved at all, the next plans are for a
level touchdown. On the same ticks the platform's motion is checked against the one the
plan was made for (`departure`): an AGV that speeds up, brakes or starts again under a
committed plan (which is no longer replanned) would be met at the wrong speed and attitude.
"""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from coop_landing.config import PlatformConfig, SupervisorConfig
from coop_landing.guidance.reference import planned_acceleration


class Phase(enum.IntEnum):
    """As in msg/SupervisorStatus.msg."""

    IDLE = 0
    ACQUIRE = 1
    PLAN = 2
    APPROACH = 3
    COMMIT = 4
    TOUCHDOWN = 5
    LANDED = 6
    ABORT = 7
    GO_AROUND = 8


@dataclass(frozen=True)
class Transition:
    t: float
    phase: Phase
    reason: str


@dataclass(frozen=True)
class DeckReport:
    """The deck as the platform last reported it: stamp [s], pitch [rad], pitch rate
    [rad/s], the target it is driving to [rad]."""

    t: float
    pitch: float
    rate: float
    target: float


class DeckWatch:
    """Follows the platform's deck reports: when it first took a (non-level) target and
    where the deck was then."""

    def __init__(self, platform: PlatformConfig, rules: SupervisorConfig,
                 track_margin_s: float | None = None) -> None:
        """track_margin_s: how early the platform starts tracking (deck_control); given,
        a report newer than that start that still shows no target means the deck is late
        (its actuation held back, or the plan never reached it)."""
        self.platform, self.rules = platform, rules
        self.track_margin_s = track_margin_s
        self.report: DeckReport | None = None
        self.target_seen: tuple[float, float] | None = None    # (stamp, pitch then)

    def update(self, report: DeckReport) -> None:
        self.report = report
        if abs(report.target) < self.rules.deck_level_rad:
            self.target_seen = None
        elif self.target_seen is None:
            self.target_seen = (report.t, report.pitch)

    def mismatch(self, touchdown_time: float, target: float) -> str | None:
        """A reason when the deck cannot be within deck_mismatch_rad of `target` by
        `touchdown_time`, judged from the last report; None when it can (or no report)."""
        r, rules = self.report, self.rules
        mismatch_rad = rules.deck_mismatch_rad
        if r is None:
            return None
        error = target - r.pitch
        seen = self.target_seen
        # Before the platform takes a target its deck may be moving in SERVO (Eq. 24, the
        # tag turned towards the drone camera): that motion says nothing of its tracking.
        moving = seen is not None and r.rate * error > 0.0 and \
            abs(r.rate) > rules.deck_moving_rad_s
        left = touchdown_time - r.t
        delay, rate = self.platform.actuation_delay_s, self.platform.tilt_rate_max_rad_s
        if moving:            # at the rate it reports (a slow deck shows here)
            travel = abs(r.rate) * max(left, 0.0)
        elif seen is not None:
            since = r.t - seen[0]
            unmoved = abs(r.pitch - seen[1]) < rules.deck_level_rad
            if unmoved and since > delay + rules.deck_start_tolerance_s and \
                    abs(error) > mismatch_rad:
                return (f"deck not moving: at {math.degrees(r.pitch):.1f} deg "
                        f"{since:.2f} s after the platform took a target")
            travel = rate * max(left - max(delay - since, 0.0), 0.0)
        else:                 # the platform has not taken the target yet
            if self.track_margin_s is not None and abs(error) > mismatch_rad:
                start = touchdown_time - delay - abs(error) / rate - self.track_margin_s
                if r.t > start + rules.deck_start_tolerance_s:
                    return (f"deck not tracking: no target in the platform's report "
                            f"{r.t - start:.2f} s after it should have taken "
                            f"{math.degrees(target):.1f} deg")
            travel = rate * max(left - delay, 0.0)
        residual = abs(error) - travel
        if residual <= mismatch_rad:
            return None
        return (f"deck pitch {math.degrees(r.pitch):.1f} deg cannot reach its target "
                f"{math.degrees(target):.1f} deg by the touchdown (short by "
                f"{math.degrees(residual):.1f} deg)")


class OdometryJumpDetector:
    """Position samples that disagree with the velocity between them by more than
    odom_jump_m: an estimator reset or a bad fix."""

    def __init__(self, jump_m: float) -> None:
        self.jump_m = jump_m
        self._prev = None
        self.last_jump_m = 0.0

    def jumped(self, odometry) -> bool:
        if odometry is None:
            return False
        prev, self._prev = self._prev, odometry
        if prev is None or odometry.t <= prev.t:
            return False
        predicted = prev.p + 0.5 * (prev.v + odometry.v) * (odometry.t - prev.t)
        self.last_jump_m = float(np.linalg.norm(odometry.p - predicted))
        return self.last_jump_m > self.jump_m


@dataclass
class Supervisor:
    platform: PlatformConfig
    rules: SupervisorConfig
    track_margin_s: float | None = None     # deck_control/track_margin_s (see DeckWatch)
    phase: Phase = Phase.IDLE
    history: list[Transition] = field(default_factory=list)
    go_arounds: int = 0
    level_fallback: bool = False

    def __post_init__(self) -> None:
        self.deck = DeckWatch(self.platform, self.rules, self.track_margin_s)
        self.odometry = OdometryJumpDetector(self.rules.odom_jump_m)
        self._pitch_at_go_around = 0.0

    def to(self, t: float, phase: Phase, reason: str = "") -> None:
        if phase is not self.phase:
            self.phase = phase
            self.history.append(Transition(t, phase, reason))

    def commit_blocker(self, touchdown_time: float, deck_target: float,
                       relative_sigma_m: float, committed: bool = True,
                       odometry_offset_m: float = 0.0) -> str | None:
        """Checked every tick below the decision height or in the committed phase (see
        check_due): a reason to go around, or None. The deck is judged from the commit.
        odometry_offset_m: the odometry off the EKF's drone position (Estimate's): the
        height above the deck the motor cut would judge is off by up to that much."""
        limit = self.rules.commit_sigma_m
        if relative_sigma_m > limit:
            return (f"relative position too uncertain to commit: sigma "
                    f"{relative_sigma_m:.3f} m > {limit} m (tag detections missing)")
        offset_max = self.rules.odometry_offset_max_m
        if not odometry_offset_m <= offset_max:
            return (f"odometry {odometry_offset_m:.3f} m off the estimator's drone position "
                    f"> {offset_max} m: the height above the deck is not known")
        return self.deck.mismatch(touchdown_time, deck_target) if committed else None

    def departure(self, t: float, plan, platform, persistence_s: float) -> str | None:
        """A reason to go around when the platform (PlatformState, carried to t) has left
        the motion the plan was made for: its velocity at the planned touchdown, as now
        predicted the way the plan predicted it (planned_acceleration over the time left,
        persistence_s), off the plan's (Plan.platform_velocity) by more than
        platform_departure_m_s in the horizontal. None when it has not, or the plan does
        not say what it was made for (a hold, an old bag)."""
        if plan.platform_velocity is None:
            return None
        left = max(plan.touchdown_time - t, 0.0)
        v = np.asarray(platform.v_world, float)
        v_td = v + planned_acceleration(v, platform.a_world, left, persistence_s) * left
        dv = float(np.linalg.norm((v_td - plan.platform_velocity)[:2]))
        limit = self.rules.platform_departure_m_s
        if dv > limit:
            return (f"platform left the plan: its velocity at touchdown now {dv:.2f} m/s "
                    f"off the planned > {limit} m/s")
        return None

    def decision_height(self, closing_speed_m_s: float) -> float:
        """Gear height [m] below which a go-around must be decided, at this closing speed
        on the deck [m/s, positive descending]."""
        c, r = max(closing_speed_m_s, 0.0), self.rules
        return r.go_around_min_height_m + c * r.go_around_lag_s + \
            c * c / (2 * r.go_around_brake_m_s2)

    def check_due(self, committed: bool, gear_height_m: float,
                  closing_speed_m_s: float) -> bool:
        """Whether commit_blocker runs this tick of a cooperative approach: committed or
        below the decision height, and still high enough for a go-around."""
        return gear_height_m > self.rules.go_around_min_height_m and \
            (committed or gear_height_m < self.decision_height(closing_speed_m_s))

    def going_around(self, t: float, reason: str) -> None:
        """Book a go-around; the second one with a deck that never moved switches the
        plans to a level touchdown (`level_fallback`)."""
        self.go_arounds += 1
        r = self.deck.report
        pitch = r.pitch if r is not None else 0.0
        if self.go_arounds >= 2 and abs(pitch) < 0.02 and \
                abs(pitch - self._pitch_at_go_around) < self.rules.deck_level_rad:
            self.level_fallback = True
        self._pitch_at_go_around = pitch
        self.to(t, Phase.GO_AROUND, reason + ("; next: level touchdown"
                                              if self.level_fallback else ""))

    @property
    def reasons(self) -> list[str]:
        return [f"{tr.t:.2f} s {tr.phase.name}: {tr.reason}" for tr in self.history]
