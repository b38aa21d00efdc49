"""The in-process runner: one landing in the PyBullet world, every part at its own rate in
one deterministic loop (sim time), drone and platform joined only by the emulated radio. It
hosts what the ROS nodes host - the landing sequencer, the estimator front and the flight
rules (guidance/sequencer.py, estimation/front.py), the deck side (platform_host.py), the
simulated hardware (sim/harness.py); no drone-side decision reads simulator truth, which
only scores the run. Drone: MAVLink odometry drives the EKF, the downward camera (30 Hz)
gives z^b through the AprilTag detector, the radio brings the platform state and z^p, the
planner (Eq. 2 + primitives) replans every `replan_period_s`, the Eq. 8-10 controller flies
the plan through MAVLink. Camera mode `truth`: no images, detection or EKF, the planner gets
the platform's true state (the reference for the perception runs). The baselines (falanga,
hover_descend, ibvs) sense with the drone camera alone; their platform is passive.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop, Reference
from coop_landing.estimation.ekf import CHI2_3
from coop_landing.estimation.estimate import Estimate, PlatformReport
from coop_landing.estimation.front import EstimatorFront
from coop_landing.experiments.camera_log import CameraSample, camera_sample
from coop_landing.experiments.fc_failsafe import watch_failsafe
from coop_landing.experiments.platform_host import PlatformHost
from coop_landing.experiments.radio_pair import RadioPair
from coop_landing.experiments.scenario import Result, Scenario, _failed
from coop_landing.faults.detection import DetectionFaults
from coop_landing.faults.spec import FaultSet
from coop_landing.guidance import METHODS
from coop_landing.guidance.ablations import ablation_config, cooperative, platform_camera
from coop_landing.guidance.baselines import BaselineStep, with_method_camera
from coop_landing.guidance.falanga import level_deck_config
from coop_landing.guidance.reference import planner_inputs
from coop_landing.guidance.sequencer import (
    DONE,
    FlightCommand,
    LandingSequencer,
    acquisition_plan,
    camera_fixed,
    closes_window,
    go_around_plan,
    may_replan,
    replan_from,
    takes_plan,
)
from coop_landing.guidance.supervisor import Phase
from coop_landing.link.mavlink import HandshakePhase, MavlinkClient
from coop_landing.link.radio import MessageType, unpack_covariance
from coop_landing.perception.tags import TagDetector
from coop_landing.planning.planner import CooperativePlanner, Plan
from coop_landing.platform.servo_aid import AidSchedule
from coop_landing.sim.cameras import CameraMode
from coop_landing.sim.harness import SimHarness
from coop_landing.sim.touchdown import Outcome

HANDSHAKE_LIMIT_S = 5.0


def run_landing(config: Config, sim: SimConfig, scenario: Scenario) -> Result:
    if scenario.method not in METHODS:
        raise ValueError(f"unknown method {scenario.method!r} (known: {METHODS})")
    config = with_method_camera(config, scenario.method)
    # The world is the same for every method; an ablation changes the landing's side only
    # (a level_deck's deck is still the stabilised one, held level).
    harness = SimHarness(config, sim, FaultSet.parse(scenario.faults), scenario.camera,
                         seed=scenario.seed)
    twr = harness.sim.sim.selected_airframe.thrust_to_weight
    client = MavlinkClient(f"udpout:127.0.0.1:{harness.vehicle.fc.port}", twr * 9.81,
                           vehicle_clock_offset_s=0.0)     # the FC stamps in sim time too
    try:
        # harness.config: the world's with the faults' link, camera and wind conditions
        return LandingRun(harness, scenario, client,
                          ablation_config(harness.config, scenario.method)).run()
    finally:
        client.close()
        harness.close()


class LandingRun:
    def __init__(self, harness: SimHarness, scenario: Scenario, client: MavlinkClient,
                 config: Config | None = None) -> None:
        """config: the landing's (drone and platform), default the world's."""
        self.harness, self.scenario, self.client = harness, scenario, client
        self.cfg = config = config or harness.config
        self.vehicle = harness.vehicle
        self.gear = config.quadrotor.gear_height_m
        c = config.controller
        self.loop = OffboardLoop(client, GeometricController(c),
                                 bias_time_constant_s=c.feedback_bias_time_constant_s,
                                 k_integral_1_s=c.k_integral_1_s,
                                 integral_max_m_s2=c.integral_max_m_s2,
                                 odometry_rate_hz=c.odometry_rate_hz,
                                 disarm_at_touchdown=c.disarm_at_touchdown)
        # proposed: bidirectional (platform state, z^p, deck tilt over the radio); falanga:
        # the same planner on a level deck, drone-only sensing (guidance/baselines.py).
        self.bidirectional = cooperative(scenario.method)
        self.truth = scenario.camera is CameraMode.TRUTH
        tilt = config.camera.drone_camera_tilt_rad
        self.baseline = BaselineStep.for_method(scenario.method, config, self.truth)
        self.rules = config.supervisor
        self.seq = LandingSequencer(config, commit_checks=self.bidirectional and not self.truth)
        self.front = EstimatorFront(config.estimator, self.rules, tilt,
                                    config.camera.drone.fx_px, bidirectional=self.bidirectional)
        self.flight = FlightCommand(config)
        # The plan aims a little into the deck so that contact comes before its end.
        offset = self.gear - self.rules.aim_below_m
        self.planners = {False: CooperativePlanner(
            config if self.bidirectional else level_deck_config(config), contact_offset_m=offset)}
        self.radio = RadioPair(config.radio, scenario.seed, harness.faults.get("radio_dead"))
        self.platform = PlatformHost(config, harness, self.radio, self.bidirectional,
                                     not self.truth and platform_camera(scenario.method))
        self.detection_faults = DetectionFaults(harness.faults)
        self.detector = None if self.truth else TagDetector(
            config.perception, config.estimator,
            {config.platform.tag_id: config.platform.tag_size_m})
        self.dt = 1.0 / c.rate_hz
        self.ticks = 0
        self.detections = 0
        self.est: Estimate | None = None
        self.t_command = math.inf
        self._next = {"drone_cam": 0.0, "plan": 0.0}
        self.aid_schedule = AidSchedule(config.radio.servo_aid_rate_hz)
        self.estimate_error: tuple[float, float] | None = None   # [m] error, sigma
        self.nees: list[float] = []      # the EKF's relative NEES each tick of the approach
        self.camera_log: list[CameraSample] = []     # each drone camera frame (scoring)

    # -- loop -----------------------------------------------------------------------------
    def tick(self, reference: Reference, cut: bool = False) -> None:
        thrust = self.cfg.controller.thrust_min_m_s2 if cut else None
        self.loop.tick(self.vehicle.t, reference, thrust_override_m_s2=thrust)
        self.advance()

    def advance(self) -> None:
        self.ticks += 1
        self.vehicle.advance_until(self.ticks * self.dt)

    def due(self, name: str, t: float, period: float) -> bool:
        if t + 1e-9 >= self._next[name]:
            self._next[name] = max(self._next[name] + period, t)
            return True
        return False

    def run(self) -> Result:
        vehicle, seq, monitor = self.vehicle, self.seq, self.harness.monitor
        hold = Reference.hold(self.harness.spawn(self.scenario.start))
        self.loop.start(vehicle.t)
        rates = self.loop.rate_request
        while self.loop.handshake.phase is not HandshakePhase.DONE or rates.outcome is None:
            if vehicle.t > HANDSHAKE_LIMIT_S or self.loop.handshake.phase is HandshakePhase.FAILED:
                return _failed(Outcome.ABORTED, f"offboard handshake: {self.loop.handshake.reason}")
            self.tick(hold)
        if not rates.accepted:
            return _failed(Outcome.ABORTED, f"odometry at {rates.rate_hz:.0f} Hz not granted: "
                           f"{rates.outcome}")
        # The platform is at speed; the landing command is given now.
        t_command = self.t_command = self.radio.t_command = vehicle.t
        self.harness.command(t_command, self.scenario.platform_speed_mps)
        self._next = {"drone_cam": t_command, "plan": t_command}
        seq.command(t_command)
        self.front.start(t_command)
        stall = self.harness.faults.get("mavlink_stall")
        while not monitor.done and vehicle.t - t_command < self.scenario.time_limit_s:
            t = vehicle.t
            if not self.bidirectional and self.harness.world.landing_lane_remaining_m() <= 0.0:
                # A passive platform sends no lane: the scenario ends with the lane.
                return self.finish(Outcome.WINDOW_MISSED, "the platform left the landing "
                                   "lane (no-landing zone ahead) before touchdown")
            if stall is not None and t - t_command >= stall:
                return self.finish(*watch_failsafe(self, t))
            self.harness.faults_in_flight(t)
            self.platform.step(t)
            est = self.drone_side(t)
            od = self.client.odometry
            if monitor.figures is not None and self.estimate_error is None:
                self.note_estimate_error(t, od, est)
            elif monitor.figures is None:
                self.sample_nees(t, od)
            # The in-process planner is called in this loop: it is alive whenever it is due.
            step = seq.step(t, od, est, planner_alive_t=t)
            if step.go_around is not None:
                self.go_around(t, od, est, step.go_around)
            guided = self.guide(t, od, est, hold) if est is not None and \
                seq.phase is not Phase.ABORT else None
            if seq.phase is Phase.ABORT:
                return self.climb(hold)
            self.fly(t, od, guided, hold)
        outcome = monitor.outcome if monitor.done else Outcome.TIMEOUT
        return self.finish(outcome, monitor.reason or "no touchdown within the time limit")

    def climb(self, hold: Reference) -> Result:
        """The sequencer aborted: the drone climbs and holds (FlightCommand) for climb_s;
        a contact meanwhile makes it the monitor's outcome instead."""
        monitor, until = self.harness.monitor, self.vehicle.t + self.rules.climb_s
        while self.vehicle.t < until and not monitor.contact_seen:
            self.platform.step(self.vehicle.t)
            self.drone_side(self.vehicle.t)
            self.fly(self.vehicle.t, self.client.odometry, None, hold)
        reason = self.seq.reason.split(": ", 1)[-1]
        if monitor.contact_seen:
            return self.finish(monitor.outcome if monitor.done else Outcome.CRASHED,
                               f"{reason}; then a contact during the climb")
        return self.finish(Outcome(self.seq.outcome), reason)

    def guide(self, t: float, od, est: Estimate, hold: Reference) -> Reference | None:
        """A baseline's own step (its reference), or the cooperative replan when due and
        allowed (None: the sequencer's flight rules fly the plan)."""
        seq = self.seq
        if seq.cut:
            return None
        if self.baseline is not None:
            reference = self.baseline.step(t, od, est, seq, hold)
            if reference is not None or seq.phase is Phase.ABORT or not self.baseline.plans:
                return reference
        if not (self.due("plan", t, self.cfg.planner.replan_period_s)
                and may_replan(self.rules, t, seq.phase, seq.plan)):
            return None
        if self.baseline is None and not (seq.fixed or camera_fixed(self.rules, est)):
            hold = acquisition_plan(self.rules, self.planner(), t, od, seq.plan, est)
            if hold is not None and seq.on_plan(t, hold):
                self.send_plan(t, hold)
            return None
        start = replan_from(self.rules, t, seq.plan, od)
        if start is None:
            return None
        platform, window = planner_inputs(self.cfg, t, est, seq.plan)
        new = self.planner().plan(t, start, platform, window_end_s=window,
                                  force_bias_m_s2=self.loop.feedback_bias)
        if closes_window(new):
            seq.window_closing(t, new.reason)
        elif takes_plan(new, seq.plan) and seq.on_plan(t, new):
            self.send_plan(t, new)
        return None

    def fly(self, t: float, od, guided: Reference | None, hold: Reference) -> None:
        """One control tick: the sequencer's flight rules (or a baseline's reference)."""
        reference, cut = self.flight.reference(t, self.seq.phase, od, self.seq.plan,
                                               self.est, hold)
        if guided is not None and not cut and self.seq.phase is not Phase.ABORT:
            reference = guided
        self.tick(reference, cut=cut)
        self.record()

    def go_around(self, t: float, od, est: Estimate, reason: str) -> None:
        """The sequencer went around: the hold, as the planner node plans it."""
        hold = go_around_plan(self.rules, self.planner(), t, od, self.seq.plan_before_go_around,
                              est, reason, self.seq.sup.level_fallback)
        if self.seq.on_plan(t, hold):
            self.send_plan(t, hold)

    def planner(self) -> CooperativePlanner:
        level = self.seq.sup.level_fallback
        if level not in self.planners:
            self.planners[level] = CooperativePlanner(
                level_deck_config(self.cfg), contact_offset_m=self.gear - self.rules.aim_below_m)
        return self.planners[level]

    # -- the drone ------------------------------------------------------------------------
    def drone_side(self, t: float) -> Estimate | None:
        """Radio in, camera, estimator front: the estimate the drone has now (kept in
        self.est). Camera mode truth: the platform's true state instead of the EKF's."""
        for message in self.radio.at_drone(t):
            f = message.fields
            if message.kind is MessageType.PLATFORM_STATE:
                try:
                    report = PlatformReport.from_radio(message.stamp_s, f)
                except ValueError:
                    continue              # the graph's InputGuard refuses it the same way
                self.front.on_platform_report(report)
                self.seq.on_deck_report(report)
            elif message.kind is MessageType.RELATIVE_OBSERVATION:
                self.front.on_relative(message.stamp_s, f["p_rel"],
                                       unpack_covariance(f["covariance"]))
        od = self.client.odometry
        if od is not None and od is not self.front.od:
            self.front.on_odometry(od)
        if od is not None and self.detector is not None and \
                self.due("drone_cam", t, 1.0 / self.cfg.camera.drone.rate_hz):
            self.drone_camera(t, od)
        self.est = self.front.estimate()
        if self.bidirectional and self.aid_schedule.due(t):
            aid = self.front.servo_aid(t)
            if aid is not None:
                self.radio.to_platform(t, MessageType.SERVO_AID, t, aid.fields())
        if self.truth:
            # The true relative position, given in the odometry's frame: the drone flies
            # its odometry (with odometry truth, the deck's true centre).
            d, r = self.harness.world.deck_truth(), self.front.report
            centre = d.centre if od is None else \
                d.centre + od.p + od.v * (t - od.t) - self.harness.world.quad_state().p
            self.est = Estimate(t, centre, d.platform_velocity, d.heading, 0.0, 0.0,
                                None if r is None else r.t, d.pitch, d.pitch_rate,
                                0.0 if r is None else r.pitch_target,
                                None if r is None else r.lane_remaining_m,
                                a=d.platform_acceleration)
        return self.est

    def drone_camera(self, t: float, od) -> None:
        frame = self.harness.capture("drone", t)
        found, _ = self.detector.detect(frame.image, frame.camera.K, prediction=(
            self.front.tag_prediction(frame.stamp, self.cfg.platform.tag_id)))
        self.camera_log.append(camera_sample(t - self.t_command, frame,
                                             self.harness.world.deck_truth(),
                                             found[0].p_cam_tag if found else None))
        if not found:
            return
        obs = self.detection_faults.apply(t, found[0])
        self.detections += 1
        if self.baseline is not None:
            self.baseline.sighted(frame, obs, od, self.harness.rig.R_body_drone_optical)
        self.front.on_detection(frame.stamp, obs.p_cam_tag)

    def send_plan(self, t: float, plan: Plan) -> None:
        self.radio.to_platform(t, MessageType.PLAN_SUMMARY, t, plan.summary_fields())

    # -- the score ------------------------------------------------------------------------
    def record(self) -> None:
        plan = self.seq.plan
        self.harness.record(self.vehicle.t - self.t_command,
                            plan.phi_opt if plan is not None else 0.0)

    def note_estimate_error(self, t: float, od, est: Estimate | None) -> None:
        """At the first control tick after the first contact: |relative position the
        drone believes (its platform estimate minus its odometry, both carried to t) -
        the true one| [m], and the estimate's relative sigma [m]."""
        if od is None or est is None:
            return
        world = self.harness.world
        believed = est.platform_at(t).p_deck_world - (od.p + od.v * max(t - od.t, 0.0))
        true = world.deck_truth().centre - world.quad_state().p
        self.estimate_error = (float(np.linalg.norm(believed - true)), est.sigma_relative)

    def sample_nees(self, t: float, od) -> None:
        """One NEES sample of the EKF's relative estimate against the truth, e^T P^-1 e
        (3 degrees of freedom), its state carried from its own time to t at the relative
        velocity. Truth-camera runs have no EKF to score."""
        ekf = self.front.ekf
        if self.truth or od is None or not ekf.initialised:
            return
        z, P = ekf.relative()
        z = z + (ekf.v_p - od.v) * max(t - ekf.t, 0.0)
        world = self.harness.world
        e = z - (world.deck_truth().centre - world.quad_state().p)
        try:
            nees = float(e @ np.linalg.solve(P, e))
        except np.linalg.LinAlgError:
            return
        if math.isfinite(nees):
            self.nees.append(nees)

    def finish(self, outcome: Outcome, reason: str) -> Result:
        """Score the run (truth: the touchdown monitor); the sequencer's phases are the
        drone's own account, closed with the score if it had not ended."""
        seq, f = self.seq, self.harness.monitor.figures
        if f is not None and self.estimate_error is None:     # the contact ended the run
            self.note_estimate_error(self.vehicle.t, self.client.odometry, self.est)
        if seq.phase not in DONE:
            seq.sup.to(self.vehicle.t, Phase.LANDED if outcome is Outcome.LANDED else
                       Phase.ABORT, f"{outcome.value}: {reason}")
        plan, deg = seq.plan, math.degrees
        result = Result(
            outcome, reason,
            (f.time_s - self.t_command) if f else None, deg(plan.phi_opt) if plan else None,
            deg(f.quad_pitch) if f else None, deg(f.deck_pitch) if f else None,
            deg(f.pitch_error) if f else None, f.normal_speed if f else None,
            f.tangential_speed if f else None, f.offset if f else None, seq.replans,
            self.detections, self.harness.trace)
        result.phases = seq.sup.reasons
        result.touchdown_footprint_margin_m = f.footprint_margin if f else None
        if self.estimate_error is not None:
            result.estimate_error_m, result.estimate_sigma_m = self.estimate_error
        if self.nees:
            result.nees_mean = float(np.mean(self.nees))
            result.nees_within_95 = float(np.mean(np.array(self.nees) <= CHI2_3[0.95]))
        result.detector_searches = self.detector.counts.as_dict() if self.detector else {}
        result.camera_log = self.camera_log
        return result

