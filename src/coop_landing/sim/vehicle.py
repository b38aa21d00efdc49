"""The simulated vehicle: the world and its flight controller stepped together at the
physics rate, with the MAVLink endpoint serviced before every step (lockstep, so that a
run is deterministic; the ROS sim_world node runs the same thing against the wall clock).
"""
from __future__ import annotations

import numpy as np

from coop_landing.config import FlightControllerConfig
from coop_landing.sim.flight_controller import SimFlightController
from coop_landing.sim.world import World


class SimulatedVehicle:
    def __init__(self, world: World, fc_cfg: FlightControllerConfig,
                 url: str = "udpin:127.0.0.1:0") -> None:
        self.world = world
        # The FC's estimator error from its own generator of the world's seed: the other
        # draws of a seed stay what they were.
        self.fc = SimFlightController(fc_cfg, world.model, world.quad_inertia, url,
                                      odometry_rng=np.random.default_rng([world.seed, 17]))
        self.step_hooks = []     # callables(world) run after every physics step

    @property
    def t(self) -> float:
        return self.world.t

    def spawn_hovering(self, position, yaw_rad: float = 0.0) -> None:
        """Put the quadrotor at `position` [m] (ENU), rotors at hover thrust, the flight
        controller armed and holding there."""
        from coop_landing.link.frames import rot_zyx

        self.world.place_quad(position, rot_zyx(0.0, 0.0, yaw_rad))
        self.fc.start_hovering(self.world.quad_state())

    def advance_until(self, t_target: float) -> int:
        """Run physics steps until the clock reaches t_target [s] (to within half a step);
        callers at rates that do not divide the physics rate keep their average rate.
        Returns the number of steps taken."""
        steps = max(0, round((t_target - self.world.t) / self.world.dt))
        self._run(steps)
        return steps

    def advance(self, duration_s: float) -> None:
        """Run the physics for duration_s [s] (rounded to whole steps)."""
        self._run(max(1, round(duration_s / self.world.dt)))

    def _run(self, steps: int) -> None:
        for _ in range(steps):
            self.fc.service(self.world.t)
            commands = self.fc.step(self.world.t, self.world.dt, self.world.quad_state())
            self.world.set_rotor_commands(commands)
            self.world.step()
            for hook in self.step_hooks:
                hook(self.world)

    def close(self) -> None:
        self.fc.close()
        self.world.close()
