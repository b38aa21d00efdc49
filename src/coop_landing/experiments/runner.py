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

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.control.deck import DeckMode, DeckTiltController, link_lost_before_touchdown
from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop, Reference
from coop_landing.estimation.ekf import BidirectionalEKF, observation_covariance
from coop_landing.experiments.faults import (
    ActuationHold,
    DetectionFaults,
    FaultSet,
    apply_faults,
)
from coop_landing.experiments.scenario import Result, Scenario, _failed
from coop_landing.guidance import METHODS
from coop_landing.guidance.common import GuidanceInput, TagSighting, UnilateralWatch
from coop_landing.guidance.falanga import level_deck_config
from coop_landing.guidance.hover_descend import HoverDescend
from coop_landing.guidance.ibvs import Ibvs
from coop_landing.guidance.landing import (
    ACQUIRE_LIMIT_S,
    AIM_BELOW_M,
    CLIMB_M,
    CLIMB_S,
    ODOM_POSITION_PERIOD_S,
    ODOM_POSITION_SIGMA_M,
    PLATFORM_VELOCITY_SIGMA,
    motors_to_idle,
)
from coop_landing.guidance.reference import (
    go_around_goal,
    plan_reference,
    replan_start,
    window_end,
)
from coop_landing.guidance.supervisor import (
    COMMIT_S,
    DeckReport,
    Phase,
    Supervisor,
)
from coop_landing.link.mavlink import HandshakePhase, MavlinkClient
from coop_landing.link.radio import (
    FrameDecoder,
    MessageType,
    Sender,
    pack_covariance,
    unpack_covariance,
)
from coop_landing.link.radio_transport import EmulatedLink, LinkModel
from coop_landing.perception.extrinsics import DRONE_TAG_IN_BODY
from coop_landing.perception.tags import TagDetector
from coop_landing.planning.planner import (
    CooperativePlanner,
    DroneState,
    Plan,
    PlanKind,
    PlatformState,
)
from coop_landing.sim.cameras import (
    T_BODY_DRONE_CAMERA,
    CameraMode,
    CameraRig,
    drone_camera_rotation,
)
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.vehicle import SimulatedVehicle
from coop_landing.sim.world import World

HANDSHAKE_LIMIT_S = 5.0
# [s] watched after the FC leaves OFFBOARD on mavlink_stall: its failsafe must keep the
# vehicle off the ground and the deck this long
FAILSAFE_WATCH_S = 2.0



@dataclass
class PlatformView:
    """What the drone knows of the platform from the radio."""

    t: float
    p: np.ndarray
    v: np.ndarray
    heading: float
    deck_pitch: float
    lane_remaining_m: float | None = None
    deck_pitch_rate: float = 0.0
    deck_pitch_target: float = 0.0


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
        self.supervisor = Supervisor(config.platform, config.deck_control.track_margin_s)
        self._level_planner: CooperativePlanner | None = None
        self.platform_last: PlatformState | None = None
        self.detection_faults = DetectionFaults(self.faults)
        self.deck_hold = ActuationHold(self.faults.get("deck_delay"))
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
        # The plan aims a little into the deck so that contact comes before its end.
        self.planner = CooperativePlanner(plan_config, contact_offset_m=self.gear - AIM_BELOW_M)
        self.deck_ctrl = DeckTiltController(config.deck_control, config.platform)
        self.dt = 1.0 / config.controller.rate_hz
        self.ticks = 0
        self.tag: TagSighting | None = None
        radio = config.radio
        model = LinkModel(radio.latency_s, radio.jitter_s, radio.loss, radio.bandwidth_bps)
        self.downlink = EmulatedLink(model, seed=scenario.seed * 2 + 1)    # platform -> drone
        self.uplink = EmulatedLink(model, seed=scenario.seed * 2 + 2)      # drone -> platform
        self.drone_tx, self.platform_tx = Sender(), Sender()
        self.drone_rx, self.platform_rx = FrameDecoder(), FrameDecoder()
        self.ekf = BidirectionalEKF(config.estimator)
        self.view: PlatformView | None = None
        self.detections = 0
        if not self.truth:
            self.rig = CameraRig(world, config.camera, scenario.camera, config.platform.tag_id,
                                 seed=scenario.seed)
            self.deck_detector = TagDetector(config.perception, config.estimator,
                                             {config.platform.tag_id: config.platform.tag_size_m})
            self.drone_detector = TagDetector(
                config.perception, config.estimator,
                {config.camera.drone_tag_id: config.camera.drone_tag_size_m})
        # Platform-side state.
        self.platform_plan: dict | None = None
        self.platform_plan_t = -math.inf
        self.platform_accel = 0.0
        self._deck_v_prev: tuple[float, np.ndarray] | None = None
        self.deck_target: float | None = None
        self._next = {"state": 0.0, "drone_cam": 0.0, "platform_cam": 0.0, "odom_pos": 0.0,
                      "plan": 0.0}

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
        world, vehicle, cfg = self.world, self.vehicle, self.cfg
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
        t_command = vehicle.t
        for key in self._next:
            self._next[key] = t_command
        monitor = TouchdownMonitor(cfg.platform.deck_size_m, self.gear, self.sim.sim.landed_dwell_s,
                                   self.sim.sim.tip_over_angle_rad)
        vehicle.step_hooks.append(
            lambda w: monitor.update(w.t, w.quad_state(), w.deck_truth(), w.contacts()))
        plan: Plan | None = None
        replans, cut = 0, False
        trace = {"t": [], "p": [], "deck_p": [], "deck_pitch": [], "quad_pitch": [],
                 "phi_opt": []}

        def finish(outcome, reason):
            sup = self.supervisor
            sup.to(vehicle.t, Phase.LANDED if outcome is Outcome.LANDED else Phase.ABORT,
                   f"{outcome.value}: {reason}")
            result = self._finish(outcome, reason, monitor, t_command, plan, replans, trace)
            result.phases = sup.reasons
            return result

        def abort(outcome, reason):
            """Abort and climb: CLIMB_M up from here, held CLIMB_S; a contact meanwhile
            makes it the monitor's outcome instead."""
            od = self.client.odometry
            here = od.p if od is not None else world.quad_state().p
            target = here + np.array([0.0, 0.0, CLIMB_M])
            until = vehicle.t + CLIMB_S
            while vehicle.t < until and not monitor.contact_seen:
                self.platform_side(vehicle.t)
                self.tick(Reference.hold(target))
                self.record(trace, t_command, plan)
            if monitor.contact_seen:
                return finish(monitor.outcome if monitor.done else Outcome.CRASHED,
                              f"{reason}; then a contact during the climb")
            return finish(outcome, reason)

        self.t_command = t_command
        self.supervisor.to(t_command, Phase.ACQUIRE, "landing command")
        lane = self.faults.get("window")
        if lane is not None:
            world.lane_end_m = (world.deck_truth().centre[0] + 0.5 * cfg.platform.deck_size_m
                                + self.scenario.platform_speed_mps * lane)
        stall = self.faults.get("mavlink_stall")
        jump = self.faults.get("odom_jump")
        while not monitor.done and vehicle.t - t_command < self.scenario.time_limit_s:
            t = vehicle.t
            if world.landing_lane_remaining_m() <= 0.0:
                if self.bidirectional:
                    return abort(Outcome.WINDOW_MISSED, "the platform reached the no-landing "
                                 "zone before touchdown")
                return finish(Outcome.WINDOW_MISSED, "the platform left the landing lane "
                              "(no-landing zone ahead) before touchdown")
            if stall is not None and t - t_command >= stall:
                return self.stalled(t, monitor, finish)
            if jump is not None and t - t_command >= 1.5 and not vehicle.fc.position_offset.any():
                vehicle.fc.position_offset = np.array([jump, 0.0, 0.0])
            self.platform_side(t)
            platform = self.drone_side(t)
            if platform is not None:
                self.platform_last = platform
            if self.supervisor.odometry.jumped(self.client.odometry):
                return abort(Outcome.ABORTED, "odometry jump: position moved "
                             f"{self.supervisor.odometry.last_jump_m:.2f} m beyond its "
                             "velocity between samples")
            if self.bidirectional and not self.truth and not cut and self.view is not None \
                    and t - self.view.t > cfg.radio.link_timeout_s:
                return abort(Outcome.ABORTED, f"radio link stale: no platform state for "
                             f"{t - self.view.t:.2f} s > {cfg.radio.link_timeout_s} s")
            if platform is None:
                if t - t_command > ACQUIRE_LIMIT_S:
                    return abort(Outcome.TARGET_LOST, f"no platform estimate after "
                                 f"{ACQUIRE_LIMIT_S} s")
                self.tick(Reference.hold(start))
                continue
            g = self.guidance_input(t, platform)
            committed = False
            if self.watch is not None and not cut:
                verdict = self.watch.check(g)
                if verdict == "wait":
                    self.tick(Reference.hold(start))     # hover and watch the platform
                    continue
                if verdict is not None:
                    return abort(Outcome.TARGET_LOST, verdict)
            if self.guidance is not None:
                command = self.guidance.step(g)
                if command.abort is not None:
                    return abort(Outcome.TARGET_LOST if command.lost else Outcome.ABORTED,
                                 command.abort)
                reference = command.reference
            else:
                cooperative = plan is not None and plan.kind is not PlanKind.HOLD
                committed = cooperative and plan.touchdown_time - t < COMMIT_S
                height = float((self.client.odometry.p - platform.p_deck_world)[2]) - self.gear
                sinking = float(platform.v_world[2] - self.client.odometry.v[2])
                if cooperative and not cut and self.bidirectional and not self.truth and \
                        self.supervisor.check_due(committed, height, sinking):
                    mismatch = self.commit_blocker(t, plan, committed)
                    if mismatch is not None:
                        plan = self.go_around(t, plan, mismatch)
                        committed = False
                # After a go-around the hold is flown to (nearly) its end before replanning.
                holding = plan is not None and plan.kind is PlanKind.HOLD and \
                    t < plan.touchdown_time - 0.3
                if not cut and not committed and self.due("plan", t,
                                                          cfg.planner.replan_period_s) \
                        and not holding:
                    new = self.active_planner().plan(
                        t, self.replan_start(t, plan), platform,
                        window_end_s=self.window_end(),
                        force_bias_m_s2=self.loop.feedback_bias)
                    if new.kind is PlanKind.HOLD and "window" in new.reason:
                        plan = new
                        return abort(Outcome.ABORTED, f"landing window closing: {new.reason}")
                    if new.kind is PlanKind.COOPERATIVE or plan is None:
                        plan = new
                        replans += 1
                        self.send_plan(t, plan)
                        if new.kind is PlanKind.COOPERATIVE:
                            self.supervisor.to(t, Phase.APPROACH, f"plan {new.sequence}: "
                                               f"touchdown in {new.t_f:.2f} s")
                reference = None
            deck = world.deck_truth()   # its normal, for the reference after touchdown
            est_height = float((self.client.odometry.p - platform.p_deck_world)
                               @ deck.normal) - self.gear
            if committed and not cut:
                self.supervisor.to(t, Phase.COMMIT, "touchdown within "
                                   f"{COMMIT_S} s; deck and estimate checked")
            closing = -float((self.client.odometry.v - np.asarray(platform.v_world, float))
                             @ deck.normal)
            planned = plan.touchdown_time if plan is not None and \
                plan.kind is not PlanKind.HOLD else None
            if not cut and motors_to_idle(est_height, closing, t, planned):
                cut = True
                self.supervisor.to(t, Phase.TOUCHDOWN, f"gear {est_height:.3f} m above the "
                                   f"deck, closing at {closing:.2f} m/s: motors to idle")
            if reference is None:
                reference = self.reference(t, plan, platform, deck)
            self.tick(reference, cut=cut)
            self.record(trace, t_command, plan)
        outcome = monitor.outcome if monitor.done else Outcome.TIMEOUT
        return finish(outcome, monitor.reason or "no touchdown within the time limit")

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

    def commit_blocker(self, t: float, plan: Plan, committed: bool) -> str | None:
        sigma = math.sqrt(float(np.max(np.linalg.eigvalsh(self.ekf.relative()[1]))))
        return self.supervisor.commit_blocker(plan.touchdown_time, plan.deck_target_rad,
                                              sigma, committed)

    def go_around(self, t: float, plan: Plan, reason: str) -> Plan:
        """Climb away moving with the platform, then replan; a deck that did not move at
        all since the last go-around gets a level touchdown instead."""
        self.supervisor.going_around(t, reason)
        od = self.client.odometry
        target, T = go_around_goal(od.p, self.platform_last)
        hold = self.active_planner().go_around(
            t, DroneState(od.p, od.v, plan.sample(t)[2]), target, self.platform_last.v_world, T,
            f"go-around: {reason}")
        # The deck keeps its target meanwhile (the next plan will most likely want it).
        hold = dataclasses.replace(hold, deck_target_rad=0.0 if self.supervisor.level_fallback
                                   else plan.deck_target_rad)
        self.send_plan(t, hold)
        return hold

    def active_planner(self) -> CooperativePlanner:
        if not self.supervisor.level_fallback:
            return self.planner
        if self._level_planner is None:
            self._level_planner = CooperativePlanner(level_deck_config(self.cfg),
                                                     contact_offset_m=self.gear - AIM_BELOW_M)
        return self._level_planner

    def guidance_input(self, t: float, platform: PlatformState) -> GuidanceInput:
        od = self.client.odometry
        if self.truth:
            sigma_rel = sigma_v = 0.0
        else:
            sigma_rel = math.sqrt(float(np.max(np.linalg.eigvalsh(self.ekf.relative()[1]))))
            sigma_v = math.sqrt(float(np.max(np.linalg.eigvalsh(self.ekf.P[6:9, 6:9]))))
        return GuidanceInput(t, od.p, od.v, np.asarray(platform.p_deck_world, float),
                             np.asarray(platform.v_world, float), platform.heading_rad,
                             sigma_rel, sigma_v, self.tag, od.R)

    def window_end(self) -> float | None:
        """Latest touchdown time [s] from the platform's lane report (proposed only)."""
        view = self.view
        if view is None:
            return None
        return window_end(view.t, view.lane_remaining_m, view.v, self.cfg.platform.deck_size_m)

    def replan_start(self, t: float, plan: Plan | None) -> DroneState:
        od = self.client.odometry
        return replan_start(t, plan, od.p, od.v)

    def _finish(self, outcome, reason, monitor, t_command, plan, replans, trace) -> Result:
        f = monitor.figures
        deg = math.degrees
        return Result(
            outcome, reason,
            (f.time_s - t_command) if f else None, deg(plan.phi_opt) if plan else None,
            deg(f.quad_pitch) if f else None, deg(f.deck_pitch) if f else None,
            deg(f.pitch_error) if f else None, f.normal_speed if f else None,
            f.tangential_speed if f else None, f.offset if f else None, replans,
            self.detections, trace)

    def reference(self, t, plan, platform, deck) -> Reference:
        c = self.cfg
        return plan_reference(t, plan, platform, deck.normal, self.gear,
                              c.controller.jerk_lead_s, c.planner.touchdown_speed_m_s)

    # -- the drone ------------------------------------------------------------------------
    def radio_alive(self, t: float) -> bool:
        dead = self.faults.get("radio_dead")
        return dead is None or t - self.t_command < dead

    def occluded(self, t: float) -> bool:
        window = self.faults.get("tag_occluded")
        return window is not None and window[0] <= t - self.t_command < window[1]

    def drone_side(self, t: float) -> PlatformState | None:
        """Radio in, camera, estimator; returns the platform as the planner should see it."""
        incoming = self.downlink.receive(t)
        if not self.radio_alive(t):
            incoming = b""
        for message in self.drone_rx.feed(incoming, t):
            self.drone_message(message)
        if self.truth:
            d = self.world.deck_truth()
            return PlatformState(d.centre, d.platform_velocity, heading_rad=d.heading,
                                 deck_pitch_rad=d.pitch)
        od = self.client.odometry
        if not self.bidirectional:
            return self.drone_only(t, od)
        if od is None or self.view is None:
            return None
        if not self.ekf.initialised:
            self.ekf.initialise(min(self.view.t, od.t), od.p, self.view.p, self.view.v, 0.3,
                                0.3, od.v)
        self.ekf.predict_to(od.t, od.v)
        if self.due("odom_pos", t, ODOM_POSITION_PERIOD_S):
            self.ekf.update_drone_position(od.t, od.p, ODOM_POSITION_SIGMA_M)
        if self.due("drone_cam", t, 1.0 / self.cfg.camera.drone.rate_hz):
            self.drone_camera(t, od)
        # The estimate runs to the newest odometry stamp; carry the platform to now.
        ahead = max(t - self.ekf.t, 0.0)
        return PlatformState(self.ekf.p_p + self.ekf.v_p * ahead, self.ekf.v_p,
                             heading_rad=self.view.heading, deck_pitch_rad=self.view.deck_pitch)

    def drone_only(self, t: float, od) -> PlatformState | None:
        """Unilateral sensing: the EKF starts at the first tag detection (platform velocity
        unknown) and is fed by the drone camera and odometry alone."""
        if od is None:
            return None
        if self.ekf.initialised:
            self.ekf.predict_to(od.t, od.v)
            if self.due("odom_pos", t, ODOM_POSITION_PERIOD_S):
                self.ekf.update_drone_position(od.t, od.p, ODOM_POSITION_SIGMA_M)
        if self.due("drone_cam", t, 1.0 / self.cfg.camera.drone.rate_hz):
            self.drone_camera(t, od)
        if not self.ekf.initialised:
            return None
        v = self.ekf.v_p
        heading = math.atan2(v[1], v[0]) if math.hypot(v[0], v[1]) > 0.3 else 0.0
        ahead = max(t - self.ekf.t, 0.0)
        return PlatformState(self.ekf.p_p + v * ahead, v, heading_rad=heading)

    def drone_message(self, message) -> None:
        f = message.fields
        if message.kind is MessageType.PLATFORM_STATE:
            self.view = PlatformView(message.stamp_s, f["p"], f["v"], f["heading"],
                                     f["deck_pitch"], f["lane_remaining_m"],
                                     f["deck_pitch_rate"], f["deck_pitch_target"])
            self.supervisor.deck.update(DeckReport(message.stamp_s, f["deck_pitch"],
                                                   f["deck_pitch_rate"],
                                                   f["deck_pitch_target"]))
            if self.ekf.initialised:
                self.ekf.update_platform_velocity(message.stamp_s, f["v"],
                                                  PLATFORM_VELOCITY_SIGMA)
        elif message.kind is MessageType.RELATIVE_OBSERVATION and self.ekf.initialised:
            od = self.client.odometry
            # z^p measures the deck relative to the drone's tag: add the tag's offset.
            z = f["p_rel"] + od.R @ DRONE_TAG_IN_BODY
            self.ekf.update_relative_covariance(message.stamp_s, z,
                                                unpack_covariance(f["covariance"]),
                                                "platform_camera")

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
        z = od.R @ T_BODY_DRONE_CAMERA + R_wc @ obs.p_cam_tag
        if not self.ekf.initialised:     # unilateral start: platform velocity unknown
            self.ekf.initialise(min(frame.stamp, od.t), od.p, od.p + z, np.zeros(3), 0.3, 2.0,
                                od.v)
            return
        self.ekf.update_relative(frame.stamp, z, R_wc, float(obs.p_cam_tag[2]),
                                 float(frame.camera.K[0, 0]), "drone_camera",
                                 omega_b=od.R @ od.omega_body)

    def send_plan(self, t: float, plan: Plan) -> None:
        frame = self.drone_tx.frame(MessageType.PLAN_SUMMARY, t, {
            "plan_sequence": plan.sequence, "phi_opt": plan.deck_target_rad, "t_f": plan.t_f,
            "touchdown_time": plan.touchdown_time, "touchdown_point": plan.touchdown_point})
        self.uplink.send(frame, t)

    # -- the platform ---------------------------------------------------------------------
    def platform_side(self, t: float) -> None:
        world, cfg = self.world, self.cfg
        incoming = self.uplink.receive(t)
        if not self.radio_alive(t):
            incoming = b""
        for message in self.platform_rx.feed(incoming, t):
            if message.kind is MessageType.PLAN_SUMMARY:
                self.platform_plan = message.fields
                self.platform_plan_t = t
        deck = world.deck_truth()
        if not self.bidirectional:
            return               # a passive platform: no state sent, the deck stays level
        self.update_platform_accel(t, deck)
        if self.due("state", t, 1.0 / cfg.radio.platform_state_rate_hz):
            self.downlink.send(self.platform_tx.frame(MessageType.PLATFORM_STATE, t, {
                "p": deck.centre, "v": deck.platform_velocity, "heading": deck.heading,
                "deck_pitch": deck.pitch, "deck_roll": deck.roll,
                "deck_pitch_rate": deck.pitch_rate, "deck_roll_rate": deck.roll_rate,
                "accel_norm": self.platform_accel,
                "lane_remaining_m": world.landing_lane_remaining_m(),
                "deck_pitch_target": self.deck_target or 0.0}), t)
        if not self.truth and self.due("platform_cam", t, 1.0 / cfg.camera.platform.rate_hz):
            self.platform_camera(t, deck)
        plan = self.platform_plan
        if link_lost_before_touchdown(t, plan and plan["touchdown_time"], self.platform_plan_t,
                                      cfg):
            plan = None                      # the drone has gone quiet: level the deck
        mode = self.deck_ctrl.mode_for(t, plan["touchdown_time"] if plan else None, deck.pitch,
                                       plan["phi_opt"] if plan else None)
        target = plan["phi_opt"] if mode is DeckMode.TRACK else (
            0.0 if mode is DeckMode.LEVEL and self.deck_target is not None else None)
        if target is not None and (self.deck_target is None or abs(
                self.deck_target - target) > math.radians(0.5)) and self.deck_hold.accepts(t):
            self.deck_target = target
            if not self.faults.get("deck_stuck"):      # a stuck actuator takes no command
                world.deck.command(t, self.deck_target, 0.0)

    def update_platform_accel(self, t: float, deck) -> None:
        """|a_p| of the deck (what an IMU on it would give; terrain jolts show up here),
        for the vibration term k_vib |a_p| of R^p (Eq. 12)."""
        if self._deck_v_prev is not None and t > self._deck_v_prev[0]:
            self.platform_accel = float(np.linalg.norm(deck.velocity - self._deck_v_prev[1])
                                        / (t - self._deck_v_prev[0]))
        self._deck_v_prev = (t, deck.velocity.copy())

    def platform_camera(self, t: float, deck) -> None:
        seen = self.sighting(t, "platform", self.drone_detector)
        if seen is None:
            return
        frame, obs = seen
        # The deck centre relative to the drone's tag, in the world frame.
        p_rel = (deck.centre - frame.p_world_cam) - frame.R_world_cam @ obs.p_cam_tag
        R = observation_covariance(self.cfg.estimator, "platform_camera", frame.R_world_cam,
                                   float(obs.p_cam_tag[2]), float(frame.camera.K[0, 0]),
                                   accel_platform_norm=self.platform_accel)
        self.downlink.send(self.platform_tx.frame(MessageType.RELATIVE_OBSERVATION,
                                                  frame.stamp, {"source": 1, "p_rel": p_rel,
                                                                "covariance": pack_covariance(R)}),
                           t)
