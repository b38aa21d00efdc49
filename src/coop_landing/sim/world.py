"""The PyBullet world: quadrotor, AGV with a tilting deck, terrain with no-landing zones.

Frames: world ENU (z up), bodies FLU. Fixed physics step (>= 240 Hz), PyBullet DIRECT
unless a GUI is asked for, and the client id passed on every call so that several worlds
can live in one process. The world knows nothing about controllers: it takes rotor thrust
commands and deck commands and reports states and contacts.
"""
from __future__ import annotations

import math
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from coop_landing.config import PlatformConfig, WorldConfig
from coop_landing.link.frames import quat_to_rot, rot_to_quat, rot_zyx
from coop_landing.package_paths import share_dir
from coop_landing.perception.tag_family import tag_texture
from coop_landing.sim.bullet import p
from coop_landing.sim.deck_actuator import DeckActuator
from coop_landing.sim.deck_stabiliser import DeckStabiliser
from coop_landing.sim.platform_motion import PlatformMotion
from coop_landing.sim.quad_model import QuadModel
from coop_landing.sim.suspension import WHEEL_X_M, WHEEL_Y_M, Suspension
from coop_landing.sim.terrain import Terrain

URDF_DIR = share_dir() / "urdf"
DECK_SURFACE_ABOVE_PIVOT_M = 0.03     # urdf/agv.urdf
HEIGHTFIELD_STEP_M = 0.25
GROUND_BEHIND_M = 25.0    # [m] heightfield extent behind the AGV's start
GROUND_BEYOND_M = 25.0    # [m] past the end of the flat lane
GROUND_SIDE_M = 7.5       # [m] either side of the lane


@dataclass(frozen=True)
class BodyState:
    """A rigid body's state: world ENU position [m], velocity [m/s], R_world_body (FLU),
    body angular velocity [rad/s] (FLU)."""

    p: np.ndarray
    v: np.ndarray
    R: np.ndarray
    omega_body: np.ndarray


@dataclass(frozen=True)
class DeckTruth:
    """The deck as the world has it: surface centre [m], its velocity [m/s], the deck
    normal, its pitch and roll in the world and their rates [rad, rad/s] (joint angles plus
    the chassis's, first order; pitch about the platform's y, FLU sign),
    the platform's heading [rad], velocity [m/s] and acceleration [m/s^2] (its speed
    controller's), the deck orientation R_world_deck."""

    centre: np.ndarray
    velocity: np.ndarray
    omega_world: np.ndarray
    normal: np.ndarray
    R: np.ndarray
    pitch: float
    roll: float
    pitch_rate: float
    roll_rate: float
    heading: float
    platform_velocity: np.ndarray
    platform_acceleration: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass(frozen=True)
class Contacts:
    """Contacts of the quadrotor this step: with the deck, with the rest of the AGV, with
    the ground; points on the deck [m] and the largest normal force [N]."""

    deck: bool
    agv_body: bool
    ground: bool
    deck_points: np.ndarray
    max_normal_force_n: float


class World:
    """One simulated scene. Call `step()` at the physics rate."""

    def __init__(self, cfg: WorldConfig, platform: PlatformConfig, gui: bool = False,
                 seed: int = 0, deck_tag_id: int = 0, drone_tag_id: int = 1) -> None:
        self.cfg = cfg
        self.platform_cfg = platform
        self.dt = 1.0 / cfg.physics_rate_hz
        self.t = 0.0
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.cid = p.connect(p.GUI if gui else p.DIRECT)
        if self.cid < 0:
            raise RuntimeError("PyBullet could not start a physics server")
        self._tmp = Path(tempfile.mkdtemp(prefix="coop_landing_world_"))
        p.setGravity(0, 0, -9.81, physicsClientId=self.cid)
        p.setTimeStep(self.dt, physicsClientId=self.cid)
        p.setPhysicsEngineParameter(numSolverIterations=60, physicsClientId=self.cid)
        self.terrain = Terrain(cfg, WHEEL_Y_M, seed)
        self.suspension = Suspension(cfg.suspension, WHEEL_X_M, WHEEL_Y_M)
        self.ground = self._load_ground()
        self.agv = p.loadURDF(str(URDF_DIR / "agv.urdf"), [0, 0, 0],
                              flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.cid)
        self._agv_links = self._link_indices(self.agv)
        # PyBullet places a base by its centre of mass; the URDF frames are offset from it.
        self._agv_com = np.array(p.getDynamicsInfo(self.agv, -1, physicsClientId=self.cid)[3])
        self.deck_link = self._agv_links["deck"]
        self.deck_joints = (self._joint_index(self.agv, "deck_pitch"),
                            self._joint_index(self.agv, "deck_roll"))
        for j in self.deck_joints:
            p.setJointMotorControl2(self.agv, j, p.VELOCITY_CONTROL, force=0,
                                    physicsClientId=self.cid)
        self.deck = DeckActuator(platform.tilt_rate_max_rad_s, platform.actuation_delay_s,
                                 platform.tilt_max_rad)
        # The chassis IMU's error from its own generator of the seed.
        self.stabiliser = DeckStabiliser(cfg.deck_stabilised, cfg.deck_stabiliser_delay_s,
                                         platform.tilt_max_rad, cfg.chassis_tilt_error_rad,
                                         np.random.default_rng([seed, 31]))
        self.quad = p.loadURDF(str(URDF_DIR / cfg.selected_airframe.urdf), [0, 0, 5],
                               flags=p.URDF_USE_INERTIA_FROM_FILE, physicsClientId=self.cid)
        self._quad_links = self._link_indices(self.quad)
        # Bullet damps every body by default (0.04 1/s, linear and angular): an air drag
        # nobody configured. The quadrotor's aerodynamics are the model's rotor drag only.
        # Bullet's contact coefficient is the product of the two bodies': the drone carries
        # 1.0, the deck the configured skid-on-deck values.
        for link in self._quad_links.values():
            p.changeDynamics(self.quad, link, linearDamping=0.0, angularDamping=0.0,
                             lateralFriction=1.0, restitution=1.0, physicsClientId=self.cid)
        p.changeDynamics(self.agv, self.deck_link, lateralFriction=cfg.skid_friction,
                         restitution=cfg.skid_restitution, physicsClientId=self.cid)
        info = p.getDynamicsInfo(self.quad, -1, physicsClientId=self.cid)
        mass = info[0]
        self.quad_mass = mass
        self.quad_inertia = np.array(info[2])
        self.model = QuadModel(cfg.selected_airframe, mass)
        self._texture(self.agv, self._agv_links["deck_tag"], deck_tag_id)
        self._texture(self.quad, self._quad_links["tag"], drone_tag_id)
        # The AGV is driven kinematically along its path (x forward, heading 0).
        self.platform_x = 0.0
        self.lane_end_m: float | None = None   # [m] route-map override of the lane's end
        self.platform_speed = 0.0
        self.platform_motion: PlatformMotion | None = None   # from the landing command on
        self.platform_heading = 0.0
        self._agv_pose_prev = None
        self._road = self.wheel_road(0.0)
        self.suspension.settle(self._road)
        self.stabiliser.measure(0.0, self.suspension.q[1:], self.suspension.q_dot[1:])
        self.wind = np.zeros(3)
        self._motor_command = np.zeros(4)
        self._place_agv(initial=True)

    # -- construction ---------------------------------------------------------------------
    def _load_ground(self) -> int:
        cfg = self.cfg
        # The extent covers the longest approach (16 m behind the start) and the rough
        # ground past the lane; its size is most of a world's memory (about 2.5 kB a point).
        xs = np.arange(-GROUND_BEHIND_M, cfg.flat_length_m + GROUND_BEYOND_M + 1e-9,
                       HEIGHTFIELD_STEP_M)
        half = cfg.flat_half_width_m + GROUND_SIDE_M
        ys = np.arange(-half, half + 1e-9, HEIGHTFIELD_STEP_M)
        X, Y = np.meshgrid(xs, ys, indexing="ij")
        H = self.terrain.height(X, Y)
        # PyBullet's heightfield data are row-major over (y, x) with x varying fastest, and
        # the shape is centred on its origin, heights included.
        data = H.T.ravel().tolist()
        shape = p.createCollisionShape(
            p.GEOM_HEIGHTFIELD, meshScale=[HEIGHTFIELD_STEP_M, HEIGHTFIELD_STEP_M, 1.0],
            heightfieldData=data, numHeightfieldRows=len(xs), numHeightfieldColumns=len(ys),
            physicsClientId=self.cid)
        centre = [(xs[0] + xs[-1]) / 2, (ys[0] + ys[-1]) / 2, (H.min() + H.max()) / 2]
        body = p.createMultiBody(0, shape, basePosition=centre, physicsClientId=self.cid)
        p.changeVisualShape(body, -1, rgbaColor=[0.45, 0.55, 0.35, 1],
                            physicsClientId=self.cid)
        p.changeDynamics(body, -1, lateralFriction=0.9, restitution=0.05,
                         physicsClientId=self.cid)
        return body

    def _link_indices(self, body: int) -> dict[str, int]:
        out = {p.getBodyInfo(body, physicsClientId=self.cid)[0].decode(): -1}
        for j in range(p.getNumJoints(body, physicsClientId=self.cid)):
            info = p.getJointInfo(body, j, physicsClientId=self.cid)
            out[info[12].decode()] = j
        return out

    def _joint_index(self, body: int, name: str) -> int:
        for j in range(p.getNumJoints(body, physicsClientId=self.cid)):
            if p.getJointInfo(body, j, physicsClientId=self.cid)[1].decode() == name:
                return j
        raise KeyError(f"joint {name} not in body {body}")

    def _texture(self, body: int, link: int, tag_id: int) -> None:
        path = self._tmp / f"tag36h11_{tag_id}.png"
        cv2.imwrite(str(path), tag_texture(tag_id, 32))
        texture = p.loadTexture(str(path), physicsClientId=self.cid)
        p.changeVisualShape(body, link, textureUniqueId=texture, rgbaColor=[1, 1, 1, 1],
                            physicsClientId=self.cid)

    # -- the AGV --------------------------------------------------------------------------
    def wheel_road(self, x: float) -> np.ndarray:
        """[m] ground height under the four wheels (front-left, front-right, rear-left,
        rear-right; sim/suspension.py's order) with the chassis centre at path position x."""
        s = self.suspension
        return self.terrain.height(x + s.wheel_x, s.wheel_y)

    def agv_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Chassis position and R_world_chassis now: along the path at platform_x, heave,
        pitch and roll from the suspension riding the ground under the wheels."""
        heave, pitch, roll = self.suspension.q
        R = rot_zyx(float(roll), float(pitch), self.platform_heading)
        return np.array([self.platform_x, 0.0, float(heave)]), R

    def _place_agv(self, initial: bool = False) -> None:
        pos, R = self.agv_pose()
        if self._agv_pose_prev is None or initial:
            lin, ang = np.array([self.platform_speed, 0, 0]), np.zeros(3)
        else:
            prev_pos, prev_R = self._agv_pose_prev
            lin = (pos - prev_pos) / self.dt
            dR = R @ prev_R.T
            ang = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0],
                            dR[1, 0] - dR[0, 1]]) / (2 * self.dt)
        self._agv_pose_prev = (pos, R)
        com = pos + R @ self._agv_com
        p.resetBasePositionAndOrientation(self.agv, com.tolist(), rot_to_quat(R).tolist(),
                                          physicsClientId=self.cid)
        p.resetBaseVelocity(self.agv, lin.tolist(), ang.tolist(), physicsClientId=self.cid)

    def landing_lane_remaining_m(self) -> float:
        """[m] flat lane left ahead of the deck's leading edge before the no-landing zone
        (what the platform knows from its route map)."""
        front = self.deck_truth().centre[0] + 0.5 * self.platform_cfg.deck_size_m
        end = self.cfg.flat_length_m if self.lane_end_m is None else self.lane_end_m
        return float(end - front)

    def scale_quad_mass(self, factor: float) -> None:
        """The quadrotor's true mass becomes factor x nominal (the stack is not told)."""
        p.changeDynamics(self.quad, -1, mass=self.quad_mass * factor,
                         physicsClientId=self.cid)

    def move_platform(self, x_m: float) -> None:
        """Put the AGV at path position x_m [m] at once, its suspension at rest there
        (scripted tests)."""
        self.platform_x = float(x_m)
        self._road = self.wheel_road(self.platform_x)
        self.suspension.settle(self._road)
        self._place_agv(initial=True)

    def set_platform_speed(self, speed_m_s: float) -> None:
        """At this speed from now on (no profile)."""
        self.platform_motion = None
        self.platform_speed = float(speed_m_s)

    def drive(self, profile: str, cruise_m_s: float) -> None:
        """Drive the speed profile (sim/platform_motion.py) from now on."""
        self.platform_motion = PlatformMotion(self.cfg.platform_motion, profile, cruise_m_s,
                                              self.t)
        self.platform_speed = self.platform_motion.speed

    def set_deck_angles_now(self, pitch: float, roll: float = 0.0) -> None:
        """Put the deck at an angle at once (scripted tests), bypassing the actuator."""
        for j, angle in zip(self.deck_joints, (pitch, roll), strict=True):
            p.resetJointState(self.agv, j, angle, 0.0, physicsClientId=self.cid)
        self.deck.reset(pitch, roll)

    # -- the quadrotor --------------------------------------------------------------------
    def place_quad(self, position, R=None, velocity=(0.0, 0.0, 0.0),
                   omega_world=(0.0, 0.0, 0.0), hover_thrust: bool = True) -> None:
        """Put the quadrotor somewhere; rotors spun up to hover thrust unless asked not to."""
        R = np.eye(3) if R is None else np.asarray(R, float)
        p.resetBasePositionAndOrientation(self.quad, list(map(float, position)),
                                          rot_to_quat(R).tolist(), physicsClientId=self.cid)
        p.resetBaseVelocity(self.quad, list(map(float, velocity)),
                            list(map(float, omega_world)), physicsClientId=self.cid)
        hover = self.quad_mass * 9.81 / 4.0 if hover_thrust else 0.0
        self.model.state.thrust_n = np.full(4, hover)
        self._motor_command = self.model.state.thrust_n.copy()

    def set_rotor_commands(self, thrust_n: np.ndarray) -> None:
        """Rotor thrust commands [N], rotors 1..4 as in quad_model.ROTOR_LAYOUT."""
        cmd = np.asarray(thrust_n, dtype=float)
        if cmd.shape != (4,) or not np.all(np.isfinite(cmd)):
            raise ValueError(f"rotor commands must be 4 finite values, got {cmd}")
        self._motor_command = cmd

    def quad_state(self) -> BodyState:
        pos, quat = p.getBasePositionAndOrientation(self.quad, physicsClientId=self.cid)
        lin, ang = p.getBaseVelocity(self.quad, physicsClientId=self.cid)
        R = quat_to_rot(quat)
        return BodyState(np.array(pos), np.array(lin), R, R.T @ np.array(ang))

    # -- the deck -------------------------------------------------------------------------
    def deck_truth(self) -> DeckTruth:
        state = p.getLinkState(self.agv, self.deck_link, computeLinkVelocity=1,
                               computeForwardKinematics=1, physicsClientId=self.cid)
        pos, quat = np.array(state[4]), state[5]
        R = quat_to_rot(quat)
        lin, ang = np.array(state[6]), np.array(state[7])
        offset = R @ np.array([0.0, 0.0, DECK_SURFACE_ABOVE_PIVOT_M])
        centre = pos + offset
        velocity = lin + np.cross(ang, offset)
        joints = p.getJointStates(self.agv, list(self.deck_joints), physicsClientId=self.cid)
        heading = np.array([math.cos(self.platform_heading),
                            math.sin(self.platform_heading), 0.0])
        v_plat = self.platform_speed * heading
        accel = 0.0 if self.platform_motion is None else self.platform_motion.accel
        # The deck's attitude in the world: its joints plus the chassis (first order, as
        # the stabiliser compensates it: sim/deck_stabiliser.py).
        q, q_dot = self.suspension.q, self.suspension.q_dot
        return DeckTruth(centre, velocity, ang, R[:, 2].copy(), R,
                         joints[0][0] + float(q[1]), joints[1][0] + float(q[2]),
                         joints[0][1] + float(q_dot[1]), joints[1][1] + float(q_dot[2]),
                         self.platform_heading, v_plat, heading * accel)

    def link_pose(self, body: int, link_name: str) -> tuple[np.ndarray, np.ndarray]:
        """World position and R_world_link of a named link (the cameras' mounts)."""
        links = self._agv_links if body == self.agv else self._quad_links
        index = links[link_name]
        if index == -1:
            pos, quat = p.getBasePositionAndOrientation(body, physicsClientId=self.cid)
        else:
            state = p.getLinkState(body, index, computeForwardKinematics=1,
                                   physicsClientId=self.cid)
            pos, quat = state[4], state[5]
        return np.array(pos), quat_to_rot(quat)

    # -- stepping -------------------------------------------------------------------------
    def contacts(self) -> Contacts:
        deck_pts, agv_body, force = [], False, 0.0
        for c in p.getContactPoints(self.quad, self.agv, physicsClientId=self.cid):
            force = max(force, c[9])
            if c[4] in (self.deck_link, self._agv_links["deck_tag"]):
                deck_pts.append(c[6])
            else:
                agv_body = True
        ground = bool(p.getContactPoints(self.quad, self.ground, physicsClientId=self.cid))
        return Contacts(bool(deck_pts), agv_body, ground,
                        np.array(deck_pts).reshape(-1, 3), force)

    def _update_wind(self) -> None:
        std, tc = self.cfg.gust_std_m_s, self.cfg.gust_time_constant_s
        if std <= 0.0:
            self.wind[:] = 0.0
            return
        a = math.exp(-self.dt / tc)
        self.wind = a * self.wind + std * math.sqrt(1 - a * a) * self.rng.normal(size=3)
        self.wind[2] *= 0.3

    def step(self) -> None:
        """One physics step of dt: rotors, drag, wind, AGV path, deck servos."""
        dt = self.dt
        self._update_wind()
        self.model.step_motors(self._motor_command, dt)
        state = self.quad_state()
        thrusts, force_body, torque_body = self.model.body_wrench(state.R, state.v, self.wind)
        pos = state.p
        for i in range(4):
            if thrusts[i] > 0.0:
                world_point = pos + state.R @ self.model.rotor_positions[i]
                p.applyExternalForce(self.quad, -1, (state.R[:, 2] * thrusts[i]).tolist(),
                                     world_point.tolist(), p.WORLD_FRAME,
                                     physicsClientId=self.cid)
        p.applyExternalForce(self.quad, -1, (state.R @ force_body).tolist(), pos.tolist(),
                             p.WORLD_FRAME, physicsClientId=self.cid)
        p.applyExternalTorque(self.quad, -1, (state.R @ torque_body).tolist(), p.WORLD_FRAME,
                              physicsClientId=self.cid)
        # The AGV moves along its path; the deck servos follow the actuator's setpoint.
        if self.platform_motion is not None:
            self.platform_speed = self.platform_motion.step(self.t + dt, dt)
        self.platform_x += self.platform_speed * dt
        road = self.wheel_road(self.platform_x)
        self.suspension.step(dt, road, (road - self._road) / dt)
        self._road = road
        self._place_agv()
        s = self.suspension
        self.stabiliser.measure(self.t + dt, s.q[1:], s.q_dot[1:])
        setpoints, rates = self.stabiliser.joints(self.deck.step(self.t + dt, dt),
                                                  self.deck.rate)
        for j, sp, rate in zip(self.deck_joints, setpoints, rates, strict=True):
            # maxVelocity holds the joint itself to the rate limit, not just its setpoint.
            p.setJointMotorControl2(self.agv, j, p.POSITION_CONTROL, targetPosition=sp,
                                    targetVelocity=rate, positionGain=0.6, velocityGain=1.0,
                                    force=self.cfg.deck_joint_max_torque_nm,
                                    maxVelocity=self.platform_cfg.tilt_rate_max_rad_s,
                                    physicsClientId=self.cid)
        p.stepSimulation(physicsClientId=self.cid)
        self.t += dt

    def close(self) -> None:
        if self.cid >= 0:
            p.disconnect(physicsClientId=self.cid)
            self.cid = -1
        shutil.rmtree(self._tmp, ignore_errors=True)

    def __enter__(self) -> World:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
