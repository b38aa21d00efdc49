"""World benchmark: physics steps per second, camera frames per second per mode, and the
real-time factor of the whole simulated vehicle (physics, flight controller, MAVLink,
controller at its rate, both cameras in fast mode at their frame rate) hovering."""
from __future__ import annotations

import statistics
import time

import numpy as np

from coop_landing.config import Config, SimConfig
from coop_landing.control.geometric import GeometricController
from coop_landing.control.offboard import OffboardLoop, Reference
from coop_landing.link.frames import rot_zyx
from coop_landing.link.mavlink import MavlinkClient
from coop_landing.sim.cameras import CameraMode, CameraRig
from coop_landing.sim.vehicle import SimulatedVehicle
from coop_landing.sim.world import World

START = np.array([-3.0, 0.0, 3.0])


def bench_physics(config: Config, sim: SimConfig, seconds: float) -> dict:
    with World(sim.sim, config.platform) as world:
        world.place_quad(START)
        world.set_platform_speed(1.0)
        steps = int(seconds * sim.sim.physics_rate_hz)
        started = time.perf_counter()
        for _ in range(steps):
            world.step()
        elapsed = time.perf_counter() - started
    return {"steps": steps, "steps_per_s": steps / elapsed,
            "physics_rate_hz": sim.sim.physics_rate_hz}


# Where the drone is while each camera is timed: its tag target in view.
CAMERA_POSES = {"drone": np.array([-0.4, 0.1, 3.0]), "platform": np.array([-3.0, 0.0, 2.3])}


def bench_cameras(config: Config, sim: SimConfig, frames: int) -> dict:
    import apriltag

    detector = apriltag.apriltag("tag36h11")
    out = {}
    with World(sim.sim, config.platform) as world:
        for mode in (CameraMode.RENDER, CameraMode.FAST):
            rig = CameraRig(world, config.camera, mode, config.platform.tag_id)
            for name in ("drone", "platform"):
                times, seen = [], 0
                # Pitched by the drone camera's forward tilt, it looks straight down.
                R = rot_zyx(0.0, config.camera.drone_camera_tilt_rad if name == "drone"
                            else 0.0, 0.0)
                for k in range(frames):
                    world.place_quad(CAMERA_POSES[name] + [0.02 * k, 0.0, 0.0], R)
                    started = time.perf_counter()
                    frame = rig.capture(name)
                    times.append(time.perf_counter() - started)
                    seen += bool(detector.detect(frame.image))
                out[f"{mode.value}_{name}"] = {"median_ms": 1e3 * statistics.median(times),
                                               "frames_per_s": 1.0 / statistics.median(times),
                                               "tag_detected": seen / frames}
    for name in ("drone", "platform"):
        out[f"render_over_fast_{name}"] = (out[f"render_{name}"]["median_ms"]
                                           / out[f"fast_{name}"]["median_ms"])
    return out


def bench_real_time_factor(config: Config, sim: SimConfig, seconds: float) -> dict:
    world = World(sim.sim, config.platform)
    vehicle = SimulatedVehicle(world, sim.flight_controller)
    vehicle.spawn_hovering(START)
    world.set_platform_speed(1.0)
    client = MavlinkClient(f"udpout:127.0.0.1:{vehicle.fc.port}",
                           config.quadrotor.thrust_to_weight * 9.81)
    loop = OffboardLoop(client, GeometricController(config.controller),
                        odometry_rate_hz=config.controller.odometry_rate_hz)
    rig = CameraRig(world, config.camera, CameraMode.FAST, config.platform.tag_id)
    dt = 1.0 / config.controller.rate_hz
    frame_period = 1.0 / config.camera.drone.rate_hz
    next_frame = 0.0
    frames = 0
    loop.start(0.0)
    started = time.perf_counter()
    ticks = 0
    try:
        while vehicle.t < seconds:
            t = vehicle.t
            loop.tick(t, Reference.hold(START))
            if t >= next_frame:
                rig.capture("drone")
                rig.capture("platform")
                frames += 2
                next_frame += frame_period
            ticks += 1
            vehicle.advance_until(ticks * dt)
        elapsed = time.perf_counter() - started
    finally:
        client.close()
        vehicle.close()
    return {"sim_seconds": seconds, "wall_seconds": elapsed,
            "real_time_factor": seconds / elapsed, "frames": frames}


def run(config: Config, sim: SimConfig, quick: bool = False) -> dict:
    return {
        "physics": bench_physics(config, sim, 2.0 if quick else 10.0),
        "cameras": bench_cameras(config, sim, 3 if quick else 15),
        "whole_world_fast_camera": bench_real_time_factor(config, sim, 3.0 if quick else 20.0),
    }
