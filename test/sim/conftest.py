"""Fixtures for the in-process simulation tier: a world, its FC and a MAVLink client."""
import dataclasses

import numpy as np
import pytest

from coop_landing.config import load_config, load_sim_config
from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop
from coop_landing.link.mavlink import MavlinkClient
from coop_landing.sim.vehicle import SimulatedVehicle
from coop_landing.sim.world import World

CONFIG = load_config()
SIM = load_sim_config()


class Flight:
    """A vehicle flown through the whole MAVLink path at the controller's rate; its FC
    reports the true state unless `odometry` names an estimator mode (rtk, gps): these
    tests are about the link and the controller."""

    def __init__(self, start, airframe="paper", odometry="truth"):
        world_cfg = dataclasses.replace(SIM.sim, airframe=airframe)
        self.world = World(world_cfg, CONFIG.platform)
        self.vehicle = SimulatedVehicle(
            self.world, dataclasses.replace(SIM.flight_controller, odometry=odometry))
        self.vehicle.spawn_hovering(np.asarray(start, float))
        # The companion knows the airframe's thrust-to-weight (quadrotor.yaml in the field).
        twr = world_cfg.selected_airframe.thrust_to_weight
        self.client = MavlinkClient(f"udpout:127.0.0.1:{self.vehicle.fc.port}", twr * 9.81)
        self.loop = OffboardLoop(self.client, GeometricController(CONFIG.controller),
                                 odometry_rate_hz=CONFIG.controller.odometry_rate_hz)
        self.dt = 1.0 / CONFIG.controller.rate_hz

    def fly(self, duration_s, reference_at, send=True):
        """Tick the loop for duration_s; reference_at(t) -> Reference. send=False stops
        the setpoint stream (the vehicle keeps running). Returns the samples
        (t, true position, reference position)."""
        samples = []
        t_start = self.vehicle.t
        for k in range(int(round(duration_s / self.dt))):
            t = self.vehicle.t
            ref = reference_at(t)
            if send:
                self.loop.tick(t, ref)
            else:
                self.client.poll(t)
            samples.append((t, self.world.quad_state().p.copy(), ref.p.copy()))
            self.vehicle.advance_until(t_start + (k + 1) * self.dt)
        return samples

    def close(self):
        self.client.close()
        self.vehicle.close()


@pytest.fixture
def flight_at():
    made = []

    def make(start, airframe="paper", odometry="truth"):
        made.append(Flight(start, airframe, odometry))
        return made[-1]

    yield make
    for f in made:
        f.close()
