"""The in-process runner: one landing in the PyBullet world, every part at its own rate in
one deterministic loop (sim time).

This first version runs the cooperative method on true platform state (camera mode
`truth`): planner (Eq. 2 + primitives) replanning at its period, the Eq. 8-10 controller
at its rate through MAVLink to the simulated flight controller, the deck tracking
phi_opt within its rate limit and delay, and the touchdown monitor on the physics
contacts. Perception, the EKF and the radio join in the experiments issue.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.control.deck import DeckMode, DeckTiltController
from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop, Reference
from coop_landing.link.mavlink import HandshakePhase, MavlinkClient
from coop_landing.planning.planner import (
    CooperativePlanner,
    DroneState,
    Plan,
    PlanKind,
    PlatformState,
)
from coop_landing.sim.touchdown import Outcome, TouchdownMonitor
from coop_landing.sim.vehicle import SimulatedVehicle
from coop_landing.sim.world import World

HANDSHAKE_LIMIT_S = 5.0
CUT_HEIGHT_M = 0.03       # gear this close to the deck (along its normal): motors to idle
COMMIT_S = 0.6            # no replanning this close to the planned touchdown


@dataclass(frozen=True)
class Scenario:
    platform_speed_mps: float
    start: tuple[float, float, float]      # drone relative to the deck centre [m]
    seed: int = 0
    time_limit_s: float = 20.0


@dataclass
class Result:
    outcome: Outcome
    reason: str
    landing_time_s: float | None
    desired_pitch_deg: float | None
    quad_pitch_deg: float | None
    deck_pitch_deg: float | None
    pitch_error_deg: float | None
    touchdown_normal_speed_mps: float | None
    touchdown_tangential_speed_mps: float | None
    touchdown_offset_m: float | None
    replans: int
    trace: dict = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.outcome is Outcome.LANDED


def run_landing(config: Config, sim: SimConfig, scenario: Scenario) -> Result:
    world = World(sim.sim, config.platform, seed=scenario.seed)
    vehicle = SimulatedVehicle(world, sim.flight_controller)
    twr = sim.sim.selected_airframe.thrust_to_weight
    client = MavlinkClient(f"udpout:127.0.0.1:{vehicle.fc.port}", twr * 9.81)
    try:
        return _run(config, sim, scenario, world, vehicle, client)
    finally:
        client.close()
        vehicle.close()


def _run(config, sim, scenario, world, vehicle, client) -> Result:
    gear = config.quadrotor.gear_height_m
    start = world.deck_truth().centre + np.asarray(scenario.start, float)
    vehicle.spawn_hovering(start)
    loop = OffboardLoop(client, GeometricController(config.controller))
    planner = CooperativePlanner(config, contact_offset_m=gear)
    deck_ctrl = DeckTiltController(config.deck_control, config.platform)
    dt = 1.0 / config.controller.rate_hz
    ticks = 0

    def tick(reference: Reference, cut: bool = False) -> None:
        nonlocal ticks
        loop.tick(vehicle.t, reference,
                  thrust_override_m_s2=config.controller.thrust_min_m_s2 if cut else None)
        ticks += 1
        vehicle.advance_until(ticks * dt)

    # The drone hovers while the companion takes over; then the platform is at speed and
    # the landing command is given.
    loop.start(vehicle.t)
    while loop.handshake.phase is not HandshakePhase.DONE:
        if vehicle.t > HANDSHAKE_LIMIT_S or loop.handshake.phase is HandshakePhase.FAILED:
            return _failed(Outcome.ABORTED, f"offboard handshake: {loop.handshake.reason}")
        tick(Reference.hold(start))
    world.set_platform_speed(scenario.platform_speed_mps)
    t_command = vehicle.t
    monitor = TouchdownMonitor(config.platform.deck_size_m, gear, sim.sim.landed_dwell_s,
                               sim.sim.tip_over_angle_rad)
    vehicle.step_hooks.append(
        lambda w: monitor.update(w.t, w.quad_state(), w.deck_truth(), w.contacts()))
    plan: Plan | None = None
    next_plan = t_command
    replans = 0
    deck_target = None
    cut = False
    trace = {"t": [], "p": [], "deck_pitch": [], "quad_pitch": [], "phi_opt": []}
    while not monitor.done and vehicle.t - t_command < scenario.time_limit_s:
        t = vehicle.t
        deck = world.deck_truth()
        platform = PlatformState(deck.centre, deck.platform_velocity, heading_rad=deck.heading,
                                 deck_pitch_rad=deck.pitch)
        committed = plan is not None and plan.touchdown_time - t < COMMIT_S
        if t >= next_plan and not cut and not committed:
            # From the measured state, with the reference acceleration (the drone's actual
            # acceleration is what the controller is producing towards it).
            od = client.odometry
            a_ref = plan.sample(t)[2] if plan is not None else np.zeros(3)
            new = planner.plan(t, DroneState(od.p, od.v, a_ref), platform)
            if new.kind is PlanKind.COOPERATIVE or plan is None:
                plan = new
                replans += 1
            next_plan = t + config.planner.replan_period_s
        mode = deck_ctrl.mode_for(t, plan.touchdown_time if plan else None, deck.pitch,
                                  plan.phi_opt if plan else None)
        if mode is DeckMode.TRACK and (deck_target is None
                                       or abs(deck_target - plan.phi_opt) > math.radians(0.5)):
            deck_target = plan.phi_opt
            world.deck.command(t, deck_target, 0.0)
        q = world.quad_state()
        height = float((q.p - deck.centre) @ deck.normal) - gear
        if plan is not None and height < CUT_HEIGHT_M:
            cut = True
        if t <= plan.touchdown_time:
            p, v, a, j = plan.sample(t)
            reference = Reference(p, v, a, j, yaw=deck.heading)
        else:
            # Past the planned touchdown without contact: keep descending onto the deck
            # along its normal, moving with it.
            s_td = config.planner.touchdown_speed_m_s
            target = deck.centre + deck.normal * (gear - 0.05)
            reference = Reference(target, deck.platform_velocity - s_td * deck.normal,
                                  np.zeros(3), np.zeros(3), yaw=deck.heading)
        tick(reference, cut=cut)
        trace["t"].append(t - t_command)
        trace["p"].append(q.p.tolist())
        trace["deck_pitch"].append(deck.pitch)
        trace["quad_pitch"].append(math.atan2(q.R[0, 2], q.R[2, 2]))
        trace["phi_opt"].append(plan.phi_opt)
    outcome = monitor.outcome if monitor.done else Outcome.TIMEOUT
    f = monitor.figures
    deg = math.degrees
    return Result(
        outcome, monitor.reason or "no touchdown within the time limit",
        (f.time_s - t_command) if f else None, deg(plan.phi_opt) if plan else None,
        deg(f.quad_pitch) if f else None, deg(f.deck_pitch) if f else None,
        deg(f.pitch_error) if f else None, f.normal_speed if f else None,
        f.tangential_speed if f else None, f.offset if f else None, replans, trace)


def _failed(outcome: Outcome, reason: str) -> Result:
    return Result(outcome, reason, None, None, None, None, None, None, None, None, 0)


def result_dict(result: Result, scenario: Scenario, method: str) -> dict:
    """The DESIGN.md `simulate --json` object."""
    out = {k: v for k, v in dataclasses.asdict(result).items() if k != "trace"}
    out.update(success=result.success, outcome=result.outcome.value, method=method,
               platform_speed_mps=scenario.platform_speed_mps, start=list(scenario.start),
               seed=scenario.seed)
    return out
