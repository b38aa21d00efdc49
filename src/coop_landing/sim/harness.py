"""The simulated hardware of one landing, in one object for the in-process runner and the
`sim_world` node: the PyBullet world, the vehicle with its flight controller, the two
cameras, the deck's IMU (|a_p|), the touchdown monitor (truth: it scores the run, no
drone-side decision reads it) and the world-side faults, each applied where the hardware
would fail:

- at set-up: mass_error (the quadrotor's true mass), deck_slow (the deck's rate limit), and
  through apply_faults the link, camera-noise and wind conditions;
- at the landing command: window (the no-landing zone that many seconds ahead);
- in flight: odom_jump (the FC's position jumps ODOM_JUMP_AFTER_S after the command),
  tag_occluded (both cameras see no tag in the window), deck_stuck (the deck actuator takes
  no command).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.control.deck import DeckMode
from coop_landing.faults.spec import FaultSet, apply_faults
from coop_landing.sim.agv_localisation import AgvLocalisation
from coop_landing.sim.camera_mode import CameraMode
from coop_landing.sim.cameras import CameraRig
from coop_landing.sim.deck_imu import DeckAccelerometer
from coop_landing.sim.touchdown import TouchdownMonitor
from coop_landing.sim.vehicle import SimulatedVehicle
from coop_landing.sim.world import World

ODOM_JUMP_AFTER_S = 1.5       # [s] after the landing command the odom_jump fault strikes


class SimHarness:
    def __init__(self, config: Config, sim: SimConfig, faults: FaultSet, camera: CameraMode,
                 seed: int = 0, gui: bool = False, url: str = "udpin:127.0.0.1:0") -> None:
        self.config, self.sim = apply_faults(config, sim, faults)
        self.faults = faults
        c = self.config
        self.world = World(self.sim.sim, c.platform, gui=gui, seed=seed,
                           deck_tag_id=c.platform.tag_id, drone_tag_id=c.camera.drone_tag_id)
        self.vehicle = SimulatedVehicle(self.world, self.sim.flight_controller, url=url)
        if faults.get("mass_error") is not None:
            self.world.scale_quad_mass(faults.get("mass_error"))
        if faults.get("deck_slow") is not None:
            self.world.deck.rate_limit *= faults.get("deck_slow")
        self.rig = None if camera is CameraMode.TRUTH else CameraRig(
            self.world, c.camera, camera, c.platform.tag_id, seed=seed)
        self.monitor = TouchdownMonitor(c.touchdown, c.quadrotor, c.platform.deck_size_m)
        self.deck_imu = DeckAccelerometer()
        # The AGV's own localisation from its own generator of the seed (earlier draws of a
        # seed stay what they were).
        self.agv = AgvLocalisation(self.sim.agv, np.random.default_rng([seed, 23]))
        self.t_command: float | None = None
        self.deck_target = 0.0                 # [rad] the deck's last command
        self.deck_roll_target = 0.0            # [rad] and its roll
        self.deck_mode = DeckMode.LEVEL
        self.target_at_contact: float | None = None
        self.trace = {"t": [], "p": [], "deck_p": [], "deck_pitch": [], "quad_pitch": [],
                      "phi_opt": []}
        self.vehicle.step_hooks.append(self._watch_contacts)

    @property
    def t(self) -> float:
        return self.world.t

    def spawn(self, start_from_deck_m, yaw_rad: float = 0.0) -> np.ndarray:
        """The drone hovering at start_from_deck_m [m] from the deck centre; its position."""
        start = self.world.deck_truth().centre + np.asarray(start_from_deck_m, float)
        self.vehicle.spawn_hovering(start, yaw_rad)
        return start

    def command(self, t: float, platform_speed_mps: float) -> None:
        """The landing command at t [s]: the platform driving its profile to (or at) the
        speed, the monitor armed."""
        self.t_command = t
        self.world.drive(self.sim.sim.platform_profile, platform_speed_mps)
        window = self.faults.get("window")
        if window is not None:
            self.world.lane_end_m = (self.world.deck_truth().centre[0]
                                     + 0.5 * self.config.platform.deck_size_m
                                     + platform_speed_mps * window)

    def faults_in_flight(self, t: float) -> None:
        """Called each control period: the odometry jump when its time has come."""
        jump = self.faults.get("odom_jump")
        fc = self.vehicle.fc
        if jump is not None and self.t_command is not None and \
                t - self.t_command >= ODOM_JUMP_AFTER_S and not fc.position_offset.any():
            fc.position_offset = np.array([jump, 0.0, 0.0])

    def capture(self, name: str, t: float):
        """A frame of camera `name` ("drone", "platform") now, tags hidden while a
        tag_occluded fault covers t."""
        window = self.faults.get("tag_occluded")
        if window is not None and self.t_command is not None and \
                window[0] <= t - self.t_command < window[1]:
            return self.rig.capture_occluded(name)
        return self.rig.capture(name)

    def command_deck(self, mode: DeckMode, pitch_rad: float, roll_rad: float = 0.0) -> None:
        """A deck joint command (TRACK: to pitch_rad, roll level; SERVO: to both angles;
        LEVEL: level); a stuck actuator takes none."""
        self.deck_mode = mode
        target = (pitch_rad, 0.0) if mode is DeckMode.TRACK else \
            (pitch_rad, roll_rad) if mode is DeckMode.SERVO else (0.0, 0.0)
        if self.faults.get("deck_stuck") or (abs(target[0] - self.deck_target) <= 1e-6
                                             and abs(target[1] - self.deck_roll_target) <= 1e-6):
            return
        self.deck_target, self.deck_roll_target = target
        self.world.deck.command(self.world.t, *target)

    def deck_state(self, t: float):
        """(deck, landing lane left [m], |a_p| [m/s**2], fix): what the platform's encoders,
        route map, IMU and localisation give - the deck's attitude in the world from its
        joint encoders and the chassis IMU, its centre, velocity and heading as the AGV
        knows them (sim/agv_localisation.py; the fix says with what sigma).
        Truth for scoring: world.deck_truth()."""
        deck = self.world.deck_truth()
        accel = self.deck_imu.update(t, deck.velocity)
        fix = self.agv.update(t, deck.centre, deck.platform_velocity, deck.heading)
        # The deck's attitude in the world from its encoders plus the chassis IMU: the
        # world's, off by the IMU's error (sim/deck_stabiliser.py).
        pitch_error, roll_error = self.world.stabiliser.tilt_error
        known = dataclasses.replace(deck, centre=fix.p, platform_velocity=fix.v,
                                    heading=fix.heading, pitch=deck.pitch + pitch_error,
                                    roll=deck.roll + roll_error)
        return known, self.world.landing_lane_remaining_m(), accel, fix

    def platform_camera_pose(self, t: float, frame) -> tuple[np.ndarray, np.ndarray]:
        """The upward camera's pose at a frame captured now (t [s]) as the AGV knows it: its
        localisation's error at the deck centre and in heading."""
        deck = self.world.deck_truth()
        fix = self.agv.update(t, deck.centre, deck.platform_velocity, deck.heading)
        return self.agv.known_pose(fix, frame.p_world_cam, frame.R_world_cam)

    def record(self, t_rel: float, phi_opt: float) -> None:
        """One trace sample of the world as it is now (truth, for plots and scoring): t_rel
        [s] from the landing command, the plan's phi_opt [rad]."""
        deck, q = self.world.deck_truth(), self.world.quad_state()
        self.trace["t"].append(t_rel)
        self.trace["p"].append(q.p.tolist())
        self.trace["deck_p"].append(deck.centre.tolist())
        self.trace["deck_pitch"].append(deck.pitch)
        self.trace["quad_pitch"].append(math.atan2(q.R[0, 2], q.R[2, 2]))
        self.trace["phi_opt"].append(phi_opt)

    def _watch_contacts(self, world) -> None:
        if self.t_command is None:
            return
        self.monitor.update(world.t, world.quad_state(), world.deck_truth(), world.contacts())
        if self.monitor.figures is not None and self.target_at_contact is None:
            self.target_at_contact = self.deck_target

    def close(self) -> None:
        self.vehicle.close()
