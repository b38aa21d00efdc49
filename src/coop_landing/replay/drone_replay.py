"""The drone side re-run offline on a recorded landing's inputs (ros/bag_inputs.py): the
estimator front + EKF, the planner and the landing sequencer, the same library objects and
rules the runner and the nodes host, fed the bag's odometry, detections (or its images
through the detector), radio frames and feedback bias in the order the bag received them.
Deterministic, no ROS master, as fast as the machine goes.

Open loop: the drone in the bag flew the recorded plans, so the replayed sequencer judges
the recorded flight with the replayed estimate and plans. A go-around the replay takes and
the flight did not (or the other way) is what a changed parameter would have decided at
that moment; what the drone would have flown after it, a bag cannot say.

Time: as the graph in lockstep computes it, the odometry's stamp (ros/node.py
control_time; in the field a node takes the later of its clock and the stamp, a few ms
more); the planner replans every replan period from the landing command, checked at each
estimate (the planner node's rule), the sequencer steps on each odometry. The planner is in
process, so it is never silent: a flown "planner silent" abort is not replayed.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from coop_landing.config import Config
from coop_landing.estimation.front import EstimatorFront
from coop_landing.guidance.falanga import level_deck_config
from coop_landing.guidance.reference import planner_inputs
from coop_landing.guidance.sequencer import (
    LandingSequencer,
    acquisition_plan,
    camera_fixed,
    closes_window,
    go_around_plan,
    may_replan,
    replan_from,
    takes_plan,
)
from coop_landing.planning.plan import Plan, PlanKind
from coop_landing.planning.planner import CooperativePlanner, warm_up


@dataclass(frozen=True)
class ReplayedPlan:
    """A plan the replayed planner answered (taken by the sequencer or not)."""

    t0: float
    sequence: int
    status: str                # as the planner node publishes it: ok, hold, window_missed
    phi_opt: float             # [rad] the deck target it carries
    t_f: float
    a_opt: np.ndarray
    reason: str
    taken: bool

    @classmethod
    def of(cls, plan: Plan, taken: bool) -> ReplayedPlan:
        # plan_to_msg's mapping: a PREVIOUS plan goes out as OK
        status = "ok" if plan.kind is not PlanKind.HOLD else (
            "window_missed" if closes_window(plan) else "hold")
        return cls(plan.t0, plan.sequence, status, float(plan.deck_target_rad),
                   float(plan.t_f), np.asarray(plan.terminal_acceleration, float),
                   plan.reason, taken)


@dataclass
class Replayed:
    plans: list[ReplayedPlan] = field(default_factory=list)
    phases: list[tuple[float, str, str]] = field(default_factory=list)   # (t, name, reason)
    estimates: list[tuple[float, np.ndarray]] = field(default_factory=list)
    detections: int = 0
    setup_s: float = 0.0       # [s] wall: the planners' build and first solve (warm_up)
    images_malformed: int = 0
    wall_s: float = 0.0        # [s] wall: the replay of the inputs after it


class DroneReplay:
    """One replay of one bag's inputs with one configuration."""

    def __init__(self, config: Config) -> None:
        self._created = time.perf_counter()
        self.cfg = config
        rules = self.rules = config.supervisor
        self.front = EstimatorFront(config.estimator, rules,
                                    config.camera.drone_camera_tilt_rad,
                                    config.camera.drone.fx_px)
        self.seq = LandingSequencer(config)
        offset = config.quadrotor.gear_height_m - rules.aim_below_m
        self.planners = {False: CooperativePlanner(config, contact_offset_m=offset),
                         True: CooperativePlanner(level_deck_config(config),
                                                  contact_offset_m=offset)}
        self.detector = None
        self.lens = None
        self.bias = np.zeros(3)
        self.next_plan: float | None = None
        self.out = Replayed()

    def run(self, inputs) -> Replayed:
        """inputs: RecordedInputs (ros/bag_inputs.py)."""
        warm_up(self.planners.values())      # as the planner node does before a landing
        wall = time.perf_counter()
        self.out.setup_s = wall - self._created
        if inputs.detections_from == "images through the detector":
            from coop_landing.perception.tags import TagDetector

            self.detector = TagDetector(self.cfg.perception, self.cfg.estimator,
                                        {self.cfg.platform.tag_id: self.cfg.platform.tag_size_m})
            self.lens = inputs.camera
        for event in inputs.events:
            getattr(self, f"on_{event.kind}")(event.value)
        self.out.phases = [(tr.t, tr.phase.name, tr.reason) for tr in self.seq.sup.history]
        self.out.wall_s = time.perf_counter() - wall
        return self.out

    # -- inputs ------------------------------------------------------------------------------
    def on_command(self, t: float) -> None:
        self.front.start(t)
        self.seq.command(t)
        self.next_plan = t

    def on_platform_report(self, report) -> None:
        self.front.on_platform_report(report)
        self.seq.on_deck_report(report)

    def on_relative(self, value) -> None:
        self.front.on_relative(*value)

    def on_detection(self, value) -> None:
        """The deck tag's detection (the ekf node's rule: the first of the configured id)."""
        stamp, found = value
        mine = [p for tag_id, p in found if tag_id == self.cfg.platform.tag_id]
        if mine:
            self.out.detections += 1
            self.front.on_detection(stamp, mine[0])

    def on_image(self, value) -> None:
        stamp, decode = value
        if self.detector is None:
            return
        image = decode()
        if image is None:
            self.out.images_malformed += 1
            return
        K, dist = self.lens
        tag_id = self.cfg.platform.tag_id
        found, _ = self.detector.detect(image, K, dist, prediction=self.front.tag_prediction(
            stamp, tag_id))
        self.on_detection((stamp, [(f.tag_id, f.p_cam_tag) for f in found]))

    def on_bias(self, bias: np.ndarray) -> None:
        self.bias = bias

    def on_odometry(self, od) -> None:
        front, seq = self.front, self.seq
        front.on_odometry(od)
        est = front.estimate()
        if est is not None:
            self.out.estimates.append((est.t, est.p.copy()))
        t = od.t
        if seq.t_command is None:
            return
        step = seq.step(t, od, est, planner_alive_t=t)
        if step.go_around is not None:
            hold = go_around_plan(self.rules, self.planner(), t, od,
                                  seq.plan_before_go_around, est, step.go_around,
                                  seq.sup.level_fallback)
            self.out.plans.append(ReplayedPlan.of(hold, seq.on_plan(t, hold)))
        if est is None or t + 1e-9 < self.next_plan:
            return
        self.next_plan = max(self.next_plan + self.cfg.planner.replan_period_s, t)
        if not may_replan(self.rules, t, seq.phase, seq.plan):
            return
        if not (seq.fixed or camera_fixed(self.rules, est)):
            hold = acquisition_plan(self.rules, self.planner(), t, od, seq.plan, est)
            if hold is not None:
                self.out.plans.append(ReplayedPlan.of(hold, seq.on_plan(t, hold)))
            return
        start = replan_from(self.rules, t, seq.plan, od)
        if start is None:
            return
        platform, window = planner_inputs(self.cfg, t, est, seq.plan)
        new = self.planner().plan(t, start, platform, window_end_s=window,
                                  force_bias_m_s2=self.bias)
        # What the planner node publishes: the window's closing, or a plan it takes
        # (takes_plan); the sequencer then takes it or not (on_plan).
        if closes_window(new):
            seq.window_closing(t, new.reason)
            self.out.plans.append(ReplayedPlan.of(new, False))
        elif takes_plan(new, seq.plan):
            self.out.plans.append(ReplayedPlan.of(new, seq.on_plan(t, new)))

    def planner(self) -> CooperativePlanner:
        return self.planners[self.seq.sup.level_fallback]


def replay(config: Config, inputs) -> Replayed:
    return DroneReplay(config).run(inputs)

