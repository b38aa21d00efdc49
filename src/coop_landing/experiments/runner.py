"""The in-process runner: one landing in the PyBullet world, every part at its own rate in
one deterministic loop (sim time), the drone and the platform joined only by the emulated
radio, as in the field.

Drone side: MAVLink odometry (100 Hz) drives the EKF; the downward camera (30 Hz) gives
z^b through the real AprilTag detector; the radio brings the platform state and z^p; the
planner (Eq. 2 + primitives) replans every `replan_period_s` from the estimate; the
Eq. 8-10 controller flies the plan through MAVLink; the plan summary goes to the platform.
Platform side: its state at `platform_state_rate_hz`, the upward camera's z^p (30 Hz), and
the deck control (level, then phi_opt within rate limit and delay).

Camera mode `truth` skips images, detection and the EKF: the planner gets the platform's
true state (the reference the perception runs are compared with).
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop, Reference
from coop_landing.estimation.estimate import Estimate, PlatformReport
from coop_landing.estimation.front import EstimatorFront
from coop_landing.experiments.scenario import Result, Scenario, _failed
from coop_landing.faults.actuation import ActuationHold
from coop_landing.faults.detection import DetectionFaults
from coop_landing.faults.spec import FaultSet, apply_faults
from coop_landing.guidance import METHODS
from coop_landing.guidance.common import GuidanceInput, TagSighting, UnilateralWatch
from coop_landing.guidance.falanga import level_deck_config
from coop_landing.guidance.hover_descend import HoverDescend
from coop_landing.guidance.ibvs import Ibvs
from coop_landing.guidance.landing import AIM_BELOW_M, CLIMB_S
from coop_landing.guidance.reference import window_end
from coop_landing.guidance.sequencer import (
    ABORTED,
    DONE,
    TARGET_LOST,
    FlightCommand,
    LandingSequencer,
    closes_window,
    go_around_plan,
    may_replan,
    replan_from,
)
from coop_landing.guidance.supervisor import DeckReport, Phase
from coop_landing.link.mavlink import HandshakePhase, MavlinkClient
from coop_landing.link.radio import (
    FrameDecoder,
    MessageType,
    Sender,
    pack_covariance,
    unpack_covariance,
)
from coop_landing.link.radio_transport import EmulatedLink, LinkModel
from coop_landing.perception.tags import TagDetector
from coop_landing.planning.planner import CooperativePlanner, Plan
from coop_landing.platform.deck_side import DeckSide, PlanSummary
from coop_landing.platform.reports import (
    StateSchedule,
    platform_state_fields,
    relative_observation,
)
from coop_landing.sim.cameras import CameraMode, CameraRig, drone_camera_rotation
from coop_landing.sim.deck_imu import DeckAccelerometer
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.vehicle import SimulatedVehicle
from coop_landing.sim.world import World

HANDSHAKE_LIMIT_S = 5.0
# [s] watched after the FC leaves OFFBOARD on mavlink_stall: its failsafe must keep the
# vehicle off the ground and the deck this long
FAILSAFE_WATCH_S = 2.0


def run_landing(config: Config, sim: SimConfig, scenario: Scenario) -> Result:
    faults = FaultSet.parse(scenario.faults)
    config, sim = apply_faults(config, sim, faults)
    world = World(sim.sim, config.platform, seed=scenario.seed,
                  deck_tag_id=config.platform.tag_id, drone_tag_id=config.camera.drone_tag_id)
    vehicle = SimulatedVehicle(world, sim.flight_controller)
    twr = sim.sim.selected_airframe.thrust_to_weight
    # The simulated FC stamps odometry with the same (sim) clock.
    client = MavlinkClient(f"udpout:127.0.0.1:{vehicle.fc.port}", twr * 9.81,
                           vehicle_clock_offset_s=0.0)
    try:
        if faults.get("mass_error") is not None:
            world.scale_quad_mass(faults.get("mass_error"))
        if faults.get("deck_slow") is not None:
            world.deck.rate_limit *= faults.get("deck_slow")
        return LandingRun(config, sim, scenario, world, vehicle, client, faults).run()
    finally:
        client.close()
        vehicle.close()


class LandingRun:
    def __init__(self, config: Config, sim: SimConfig, scenario: Scenario, world: World,
                 vehicle: SimulatedVehicle, client: MavlinkClient,
                 faults: FaultSet | None = None) -> None:
        self.cfg, self.sim, self.scenario = config, sim, scenario
        self.faults = faults or FaultSet()
        self.t_command = math.inf
        self._level_planner: CooperativePlanner | None = None
        self.detection_faults = DetectionFaults(self.faults)
        self.world, self.vehicle, self.client = world, vehicle, client
        self.gear = config.quadrotor.gear_height_m
        self.loop = OffboardLoop(
            client, GeometricController(config.controller),
            bias_time_constant_s=config.controller.feedback_bias_time_constant_s,
            k_integral_1_s=config.controller.k_integral_1_s,
            integral_max_m_s2=config.controller.integral_max_m_s2,
            odometry_rate_hz=config.controller.odometry_rate_hz)
        # proposed: bidirectional (platform state, z^p and deck tilt over the radio).
        # falanga: unilateral predictive planning to the level deck (Falanga et al. 2017):
        # the same planner with a zero tilt limit, so the terminal acceleration relative to
        # the platform is zero; drone-only sensing; the deck never tilts.
        if scenario.method not in METHODS:
            raise ValueError(f"unknown method {scenario.method!r} (known: {METHODS})")
        self.bidirectional = scenario.method == "proposed"
        plan_config = config if self.bidirectional else level_deck_config(config)
        self.truth = scenario.camera is CameraMode.TRUTH
        self.watch = None if self.bidirectional or self.truth else UnilateralWatch(
            config.baselines)
        tilt = config.camera.drone_camera_tilt_rad
        self.guidance = None
        if scenario.method == "hover_descend":
            self.guidance = HoverDescend(config.baselines, tilt, self.gear)
        elif scenario.method == "ibvs":
            if self.truth:
                raise ValueError("ibvs needs camera images: use camera fast or render")
            self.guidance = Ibvs(config.baselines, tilt, self.gear, drone_camera_rotation(tilt))
        # The drone's brain, as the nodes host it: sequencer, estimator front, flight rules.
        self.seq = LandingSequencer(config.platform, config.deck_control.track_margin_s,
                                    self.gear, config.radio.link_timeout_s,
                                    commit_checks=self.bidirectional and not self.truth)
        self.front = EstimatorFront(config.estimator, tilt, config.camera.drone.fx_px,
                                    bidirectional=self.bidirectional)
        self.flight = FlightCommand(self.gear, config.controller.jerk_lead_s,
                                    config.planner.touchdown_speed_m_s)
        # The plan aims a little into the deck so that contact comes before its end.
        self.planner = CooperativePlanner(plan_config, contact_offset_m=self.gear - AIM_BELOW_M)
        self.dt = 1.0 / config.controller.rate_hz
        self.ticks = 0
        self.tag: TagSighting | None = None
        radio = config.radio
        model = LinkModel(radio.latency_s, radio.jitter_s, radio.loss, radio.bandwidth_bps)
        self.downlink = EmulatedLink(model, seed=scenario.seed * 2 + 1)    # platform -> drone
        self.uplink = EmulatedLink(model, seed=scenario.seed * 2 + 2)      # drone -> platform
        self.drone_tx, self.platform_tx = Sender(), Sender()
        self.drone_rx, self.platform_rx = FrameDecoder(), FrameDecoder()
        self.detections = 0
        self.est: Estimate | None = None
        if not self.truth:
            self.rig = CameraRig(world, config.camera, scenario.camera, config.platform.tag_id,
                                 seed=scenario.seed)
            self.deck_detector = TagDetector(config.perception, config.estimator,
                                             {config.platform.tag_id: config.platform.tag_size_m})
            self.drone_detector = TagDetector(
                config.perception, config.estimator,
                {config.camera.drone_tag_id: config.camera.drone_tag_size_m})
        # The platform, as its nodes host it: deck decisions, state schedule, its IMU.
        self.deck_side = DeckSide(config, ActuationHold(self.faults.get("deck_delay")))
        self.state_schedule = StateSchedule(config.radio.platform_state_rate_hz)
        self.deck_imu = DeckAccelerometer()
        self._next = {"drone_cam": 0.0, "platform_cam": 0.0, "plan": 0.0}

    # -- loop -----------------------------------------------------------------------------
    def tick(self, reference: Reference, cut: bool = False) -> None:
        thrust = self.cfg.controller.thrust_min_m_s2 if cut else None
        self.loop.tick(self.vehicle.t, reference, thrust_override_m_s2=thrust)
        self.ticks += 1
        self.vehicle.advance_until(self.ticks * self.dt)

    def due(self, name: str, t: float, period: float) -> bool:
        if t + 1e-9 >= self._next[name]:
            self._next[name] = max(self._next[name] + period, t)
            return True
        return False

    def run(self) -> Result:
        world, vehicle, cfg, seq = self.world, self.vehicle, self.cfg, self.seq
        start = world.deck_truth().centre + np.asarray(self.scenario.start, float)
        vehicle.spawn_hovering(start)
        self.loop.start(vehicle.t)
        rates = self.loop.rate_request
        while self.loop.handshake.phase is not HandshakePhase.DONE or rates.outcome is None:
            if vehicle.t > HANDSHAKE_LIMIT_S or self.loop.handshake.phase is HandshakePhase.FAILED:
                return _failed(Outcome.ABORTED, f"offboard handshake: {self.loop.handshake.reason}")
            self.tick(Reference.hold(start))
        if not rates.accepted:
            return _failed(Outcome.ABORTED, f"odometry at {rates.rate_hz:.0f} Hz not granted: "
                           f"{rates.outcome}")
        # The platform is at speed; the landing command is given now.
        world.set_platform_speed(self.scenario.platform_speed_mps)
        t_command = self.t_command = vehicle.t
        # The drone's schedules start at the command; the platform's run on from its start
        # (it does not know when the drone was told to land).
        self._next["drone_cam"] = self._next["plan"] = t_command
        monitor = TouchdownMonitor(cfg.platform.deck_size_m, self.gear, self.sim.sim.landed_dwell_s,
                                   self.sim.sim.tip_over_angle_rad)
        vehicle.step_hooks.append(
            lambda w: monitor.update(w.t, w.quad_state(), w.deck_truth(), w.contacts()))
        trace = {"t": [], "p": [], "deck_p": [], "deck_pitch": [], "quad_pitch": [],
                 "phi_opt": []}
        hold = Reference.hold(start)

        def finish(outcome, reason):
            """Score the run (truth: the touchdown monitor); the sequencer's phases are the
            drone's own account, closed with the score if it had not ended."""
            if seq.phase not in DONE:
                seq.sup.to(vehicle.t, Phase.LANDED if outcome is Outcome.LANDED else
                           Phase.ABORT, f"{outcome.value}: {reason}")
            result = self._finish(outcome, reason, monitor, seq.plan, trace)
            result.phases = seq.sup.reasons
            return result

        def climb():
            """The sequencer aborted: the drone climbs and holds (FlightCommand) for CLIMB_S;
            a contact meanwhile makes it the monitor's outcome instead."""
            until = vehicle.t + CLIMB_S
            while vehicle.t < until and not monitor.contact_seen:
                self.platform_side(vehicle.t)
                self.drone_side(vehicle.t)
                self.fly(vehicle.t, self.client.odometry, None, hold)
                self.record(trace, t_command, seq.plan)
            reason = seq.reason.split(": ", 1)[-1]
            if monitor.contact_seen:
                return finish(monitor.outcome if monitor.done else Outcome.CRASHED,
                              f"{reason}; then a contact during the climb")
            return finish(Outcome(seq.outcome), reason)

        seq.command(t_command)
        self.front.start(t_command)
        lane = self.faults.get("window")
        if lane is not None:
            world.lane_end_m = (world.deck_truth().centre[0] + 0.5 * cfg.platform.deck_size_m
                                + self.scenario.platform_speed_mps * lane)
        stall = self.faults.get("mavlink_stall")
        jump = self.faults.get("odom_jump")
        while not monitor.done and vehicle.t - t_command < self.scenario.time_limit_s:
            t = vehicle.t
            if not self.bidirectional and world.landing_lane_remaining_m() <= 0.0:
                # A passive platform sends no lane: the scenario ends with the lane.
                return finish(Outcome.WINDOW_MISSED, "the platform left the landing lane "
                              "(no-landing zone ahead) before touchdown")
            if stall is not None and t - t_command >= stall:
                return self.stalled(t, monitor, finish)
            if jump is not None and t - t_command >= 1.5 and not vehicle.fc.position_offset.any():
                vehicle.fc.position_offset = np.array([jump, 0.0, 0.0])
            self.platform_side(t)
            est = self.drone_side(t)
            od = self.client.odometry
            # The in-process planner is called in this loop: it is alive whenever it is due.
            step = seq.step(t, od, est, planner_alive_t=t)
            if step.go_around is not None:
                self.send_plan(t, self.go_around(t, od, est, step.go_around))
            guided = None
            if seq.phase is not Phase.ABORT and est is not None:
                guided = self.guide(t, od, est, hold)
            if seq.phase is Phase.ABORT:
                return climb()
            self.fly(t, od, guided, hold)
            self.record(trace, t_command, seq.plan)
        outcome = monitor.outcome if monitor.done else Outcome.TIMEOUT
        return finish(outcome, monitor.reason or "no touchdown within the time limit")

    def guide(self, t: float, od, est: Estimate, hold: Reference) -> Reference | None:
        """The method's own step: a baseline's watch or guidance (its reference), or the
        cooperative replan when due and allowed (None: the sequencer's flight rules)."""
        seq = self.seq
        if seq.cut:
            return None
        platform = est.platform_at(t)
        g = GuidanceInput(t, od.p, od.v, np.asarray(platform.p_deck_world, float), est.v,
                          est.heading, est.sigma_relative, est.sigma_velocity, self.tag, od.R)
        if self.watch is not None:
            verdict = self.watch.check(g)
            if verdict == "wait":
                return hold                            # hover and watch the platform
            if verdict is not None:
                seq.abort(t, TARGET_LOST, verdict)
                return None
        if self.guidance is not None:
            command = self.guidance.step(g)
            if command.abort is not None:
                seq.abort(t, TARGET_LOST if command.lost else ABORTED, command.abort)
                return None
            return command.reference
        if self.due("plan", t, self.cfg.planner.replan_period_s) and \
                may_replan(t, seq.phase, seq.plan):
            start = replan_from(t, seq.plan, od)
            if start is None:
                return None
            report = self.front.report
            window = None if report is None else window_end(
                est.report_t, est.lane_remaining_m, est.v, self.cfg.platform.deck_size_m)
            new = self.active_planner().plan(t, start, platform, window_end_s=window,
                                             force_bias_m_s2=self.loop.feedback_bias)
            if seq.on_plan(t, new, window_closing=closes_window(new)):
                self.send_plan(t, new)
        return None

    def fly(self, t: float, od, guided: Reference | None, hold: Reference) -> None:
        """One control tick: the sequencer's flight rules (or a baseline's reference)."""
        reference, cut = self.flight.reference(t, self.seq.phase, od, self.seq.plan,
                                               self.est, hold)
        if guided is not None and not cut and self.seq.phase is not Phase.ABORT:
            reference = guided
        self.tick(reference, cut=cut)

    def record(self, trace: dict, t_command: float, plan) -> None:
        """One trace sample of the world as it is now (after the tick)."""
        deck, q = self.world.deck_truth(), self.world.quad_state()
        trace["t"].append(self.vehicle.t - t_command)
        trace["p"].append(q.p.tolist())
        trace["deck_p"].append(deck.centre.tolist())
        trace["deck_pitch"].append(deck.pitch)
        trace["quad_pitch"].append(math.atan2(q.R[0, 2], q.R[2, 2]))
        trace["phi_opt"].append(plan.phi_opt if plan is not None else 0.0)

    # -- faults and their detection ---------------------------------------------------------
    def stalled(self, t, monitor, finish) -> Result:
        """mavlink_stall: nothing reaches the FC any more. Its offboard failsafe must take
        over (PX4: hold, then land). Once the FC reports leaving OFFBOARD the vehicle is
        watched for FAILSAFE_WATCH_S more: safe only if it makes no contact meanwhile."""
        limit = t + self.sim.flight_controller.offboard_timeout_s + 2.0
        left: float | None = None
        while not monitor.contact_seen:
            self.platform_side(self.vehicle.t)
            self.client.poll(self.vehicle.t)          # telemetry still arrives
            if left is None and not self.client.status.offboard:
                left = self.vehicle.t
                mode = "LAND" if self.client.status.landing else "HOLD"
            if left is not None and self.vehicle.t - left >= FAILSAFE_WATCH_S:
                height = self.world.quad_state().p[2] - self.world.deck_truth().centre[2]
                return finish(Outcome.ABORTED, f"setpoints stopped at {t - self.t_command:.2f}"
                              f" s: FC offboard failsafe ({mode}), {height:.1f} m above the "
                              f"deck {FAILSAFE_WATCH_S:.0f} s later")
            if left is None and self.vehicle.t >= limit:
                return finish(Outcome.CRASHED, "setpoints stopped and the FC stayed in "
                              "OFFBOARD")
            self.ticks += 1
            self.vehicle.advance_until(self.ticks * self.dt)
        return finish(monitor.outcome if monitor.done else Outcome.CRASHED,
                      "setpoints stopped; contact before the FC failsafe caught the vehicle"
                      if left is None else "setpoints stopped; contact in the FC failsafe")

    def go_around(self, t: float, od, est: Estimate, reason: str) -> Plan:
        """The sequencer went around: the hold, as the planner node plans it."""
        plan = self.seq.plan_before_go_around
        hold = go_around_plan(self.active_planner(), t, od, plan, est, reason,
                              self.seq.sup.level_fallback)
        self.seq.on_plan(t, hold)
        return hold

    def active_planner(self) -> CooperativePlanner:
        if not self.seq.sup.level_fallback:
            return self.planner
        if self._level_planner is None:
            self._level_planner = CooperativePlanner(level_deck_config(self.cfg),
                                                     contact_offset_m=self.gear - AIM_BELOW_M)
        return self._level_planner

    def _finish(self, outcome, reason, monitor, plan, trace) -> Result:
        f = monitor.figures
        deg = math.degrees
        return Result(
            outcome, reason,
            (f.time_s - self.t_command) if f else None, deg(plan.phi_opt) if plan else None,
            deg(f.quad_pitch) if f else None, deg(f.deck_pitch) if f else None,
            deg(f.pitch_error) if f else None, f.normal_speed if f else None,
            f.tangential_speed if f else None, f.offset if f else None, self.seq.replans,
            self.detections, trace)

    # -- the drone ------------------------------------------------------------------------
    def radio_alive(self, t: float) -> bool:
        dead = self.faults.get("radio_dead")
        return dead is None or t - self.t_command < dead

    def occluded(self, t: float) -> bool:
        window = self.faults.get("tag_occluded")
        return window is not None and window[0] <= t - self.t_command < window[1]

    def drone_side(self, t: float) -> Estimate | None:
        """Radio in, camera, estimator front: the estimate the drone has now (kept in
        self.est). Camera mode truth: the platform's true state instead of the EKF's."""
        incoming = self.downlink.receive(t)
        if not self.radio_alive(t):
            incoming = b""
        for message in self.drone_rx.feed(incoming, t):
            f = message.fields
            if message.kind is MessageType.PLATFORM_STATE:
                report = PlatformReport.from_radio(message.stamp_s, f)
                self.front.on_platform_report(report)
                self.seq.on_deck_report(DeckReport(report.t, report.pitch, report.pitch_rate,
                                                   report.pitch_target))
            elif message.kind is MessageType.RELATIVE_OBSERVATION:
                self.front.on_relative(message.stamp_s, f["p_rel"],
                                       unpack_covariance(f["covariance"]))
        od = self.client.odometry
        if od is not None and od is not self.front.od:
            self.front.on_odometry(od)
        if od is not None and not self.truth and \
                self.due("drone_cam", t, 1.0 / self.cfg.camera.drone.rate_hz):
            self.drone_camera(t, od)
        self.est = self.front.estimate()
        if self.truth:
            d, r = self.world.deck_truth(), self.front.report
            self.est = Estimate(t, d.centre, d.platform_velocity, d.heading, 0.0, 0.0,
                                None if r is None else r.t, d.pitch, d.pitch_rate,
                                0.0 if r is None else r.pitch_target,
                                None if r is None else r.lane_remaining_m)
        return self.est

    def sighting(self, t: float, camera: str, detector: TagDetector):
        """(frame, first accepted detection) of one camera now, or None (also while a
        tag_occluded fault hides the tags)."""
        frame = self.rig.capture(camera)
        if self.occluded(t):
            return None
        found, _ = detector.detect(frame.image, frame.camera.K)
        return (frame, found[0]) if found else None

    def drone_camera(self, t: float, od) -> None:
        seen = self.sighting(t, "drone", self.deck_detector)
        if seen is None:
            return
        frame, obs = seen[0], self.detection_faults.apply(t, seen[1])
        self.detections += 1
        # Camera pose from the drone's own attitude (odometry), not the simulator's.
        R_wc = od.R @ self.rig.R_body_drone_optical
        self.tag = TagSighting(frame.stamp, obs.center_px, obs.p_cam_tag, frame.camera.K, R_wc)
        self.front.on_detection(frame.stamp, obs.p_cam_tag)

    def send_plan(self, t: float, plan: Plan) -> None:
        frame = self.drone_tx.frame(MessageType.PLAN_SUMMARY, t, {
            "plan_sequence": plan.sequence, "phi_opt": plan.deck_target_rad, "t_f": plan.t_f,
            "touchdown_time": plan.touchdown_time, "touchdown_point": plan.touchdown_point})
        self.uplink.send(frame, t)

    # -- the platform ---------------------------------------------------------------------
    def platform_side(self, t: float) -> None:
        """The platform: plan summaries in, its state and z^p out, the deck's decision."""
        world = self.world
        incoming = self.uplink.receive(t) if self.radio_alive(t) else b""
        for message in self.platform_rx.feed(incoming, t):
            if message.kind is MessageType.PLAN_SUMMARY:
                f = message.fields
                self.deck_side.on_plan(t, PlanSummary(float(f["phi_opt"]),
                                                      float(f["touchdown_time"]),
                                                      int(round(float(f["plan_sequence"])))))
        deck = world.deck_truth()
        if not self.bidirectional:
            return               # a passive platform: no state sent, the deck stays level
        accel = self.deck_imu.update(t, deck.velocity)
        if self.state_schedule.due(t, deck.platform_velocity):
            self.downlink.send(self.platform_tx.frame(
                MessageType.PLATFORM_STATE, t, platform_state_fields(
                    deck.centre, deck.platform_velocity, deck.heading, deck.pitch, deck.roll,
                    deck.pitch_rate, deck.roll_rate, accel, world.landing_lane_remaining_m(),
                    self.deck_side.target or 0.0)), t)
        if not self.truth and self.due("platform_cam", t, 1.0 / self.cfg.camera.platform.rate_hz):
            seen = self.sighting(t, "platform", self.drone_detector)
            if seen is not None:
                frame, obs = seen
                p_rel, R = relative_observation(
                    self.cfg.estimator, deck.centre, frame.p_world_cam, frame.R_world_cam,
                    obs.p_cam_tag, float(frame.camera.K[0, 0]), accel)
                self.downlink.send(self.platform_tx.frame(
                    MessageType.RELATIVE_OBSERVATION, frame.stamp,
                    {"source": 1, "p_rel": p_rel, "covariance": pack_covariance(R)}), t)
        command = self.deck_side.step(t, deck.pitch)
        if command is not None and not self.faults.get("deck_stuck"):
            world.deck.command(t, command.pitch, 0.0)     # a stuck actuator takes none
