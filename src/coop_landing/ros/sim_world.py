"""Node `sim_world`: the PyBullet world standing in for the hardware of both vehicles.

It steps the physics at its rate and publishes `/clock`. In lockstep (`/lockstep`, the
default of sim.launch and every rostest) it steps on only once the control path has
answered (ros/lockstep_link.py), never faster than `~real_time_factor`: a run is the same
on any machine, only slower on a slow one. In real time (`lockstep:=false`: the demo, the
GUI) it keeps the wall clock at `~real_time_factor`; after a stall it catches up at up to
twice that, and only a lag beyond 0.1 s is forgiven. The achieved factor, the forgiven lag
and the lockstep's waits are on ~diagnostics and in the touchdown report's log line.
What each side's hardware would give goes into that side's namespace:

- drone: the simulated flight controller's MAVLink endpoint (UDP `~mavlink_port`), the
  downward camera (`/drone/camera/image_raw`, `camera_info`);
- platform: the upward camera (`/platform/camera/image_raw`, `camera_info`, `pose`), the
  deck and AGV state from its encoders and odometry (`/platform/deck/state`, 100 Hz), the
  deck joint command in (`/platform/deck/command`);
- evaluation only (no landing node reads it): ground truth `/sim/quad/odometry` (every
  physics step), `/sim/deck/state`, TF, and `/sim/touchdown` (the touchdown monitor's).

The operator's landing command (`~landing_command`: ros/operator.py); accepted, the platform
is set at speed (sim/harness.py, as in the in-process runner) and landing times run from
the command's stamp.
"""
from __future__ import annotations

import math
import time
from collections import deque
from pathlib import Path

import rospy
from std_msgs.msg import String

from coop_landing.config import (
    CONFIG_DIR,
    LANES,
    PLATFORM_PROFILES,
    ConfigError,
    load_sim_config,
    with_world,
)
from coop_landing.msg import DeckCommand
from coop_landing.ros import node
from coop_landing.ros.convert import MessageError, deck_command_from_msg
from coop_landing.ros.lockstep_link import LockstepLink
from coop_landing.ros.operator import LandingOperator
from coop_landing.ros.sim_messages import (
    touchdown_report_msg,
)
from coop_landing.ros.sim_sensors import CLOCK_EVERY, SimSensors
from coop_landing.sim.camera_mode import CameraMode
from coop_landing.sim.flight_controller import FCMode
from coop_landing.sim.harness import SimHarness
from coop_landing.sim.pacer import pacer_for
from coop_landing.sim.touchdown import Outcome

# Faults the graph injects (each where the hardware would fail: world, radio_link,
# mavlink_bridge, tilt_servo, the drone's tag_detector): the whole catalogue.
GRAPH_FAULTS = ("deck_delay", "deck_stuck", "deck_slow", "tag_occluded", "tag_flip",
                "tag_jump", "radio_loss", "radio_latency", "radio_dead", "mavlink_stall",
                "odom_jump", "gust", "mass_error", "camera_noise", "window")


class SimWorldNode:
    def __init__(self) -> None:
        self.cfg = node.start("sim_world")
        config_dir = node.param("config_dir", str(CONFIG_DIR), str)
        try:
            sim = load_sim_config(Path(config_dir))
        except (ConfigError, OSError) as exc:
            node.fail_start(str(exc))
        self.faults = node.faults_param()
        unsupported = [f.name for f in self.faults.faults if f.name not in GRAPH_FAULTS]
        if unsupported:
            node.fail_start(f"parameter ~faults: {', '.join(unsupported)} not injected in the "
                            f"ROS graph (in-process: coop-landing simulate --fault); the graph "
                            f"has {', '.join(GRAPH_FAULTS)}")
        self.speed = node.param("platform_speed", 1.0, float, lambda v: 0.0 <= v <= 10.0,
                                "in [0, 10] m/s")
        start = node.param("start", [-5.0, 0.0, 5.0], list,
                           lambda v: len(v) == 3 and all(isinstance(c, int | float)
                                                         and math.isfinite(c) for c in v),
                           "three finite numbers [m]")
        camera = node.param("camera", "fast", str, lambda v: v in ("fast", "render"),
                            "fast or render (the graph needs images)")
        seed = node.param("seed", 0, int, lambda v: v >= 0, "a non-negative integer")
        lane = node.param("lane", "", str, lambda v: v in ("", *LANES),
                          f"empty (config/sim.yaml lane) or one of {', '.join(LANES)}")
        profile = node.param("platform_profile", "", str,
                             lambda v: v in ("", *PLATFORM_PROFILES),
                             f"empty (config/sim.yaml platform_profile) or one of "
                             f"{', '.join(PLATFORM_PROFILES)}")
        sim = with_world(sim, lane, profile)
        yaw = node.param("start_yaw", 0.0, float, lambda v: abs(v) <= math.pi, "in [-pi, pi] rad")
        self.auto_command = node.param("landing_command", True, bool)
        # The run ends with the touchdown report: the world stops stepping (its clock
        # stops; the rostests evaluate and replay the bag on cores left free).
        self.stop_after_report = node.param("stop_after_report", False, bool)
        self.time_limit = node.param("time_limit", 20.0, float, lambda v: v > 0, "> 0 s")
        self.rtf = node.param("real_time_factor", 1.0, float, lambda v: 0.05 <= v <= 20.0,
                              "in [0.05, 20]")
        port = node.param("mavlink_port", 14580, int, lambda v: 1024 <= v <= 65535,
                          "a UDP port in 1024..65535")
        gui = node.param("gui", False, bool)
        node.param("method", "proposed", str, lambda v: v == "proposed",
                   "proposed: the graph flies the cooperative method; the baselines run in "
                   "process (coop-landing simulate --method falanga|hover_descend|ibvs)")
        self.harness = SimHarness(self.cfg, sim, self.faults, CameraMode(camera), seed=seed,
                                  gui=gui, url=f"udpin:127.0.0.1:{port}")
        self.cfg, self.sim = self.harness.config, self.harness.sim
        self.world, self.vehicle = self.harness.world, self.harness.vehicle
        self.rig, self.monitor = self.harness.rig, self.harness.monitor
        self.start = self.harness.spawn(start, yaw)
        self.t_command: float | None = None
        self.forgiven_at_command = 0.0
        self.wall_at_command = 0.0
        self._deck_commands: deque = deque(maxlen=16)     # checked commands, oldest first
        self._report_sent = False
        self.guard = node.InputGuard()
        rospy.Subscriber("/platform/deck/command", DeckCommand,
                         self.guard.wrap("/platform/deck/command", self.on_deck_command),
                         **node.FAST)
        # The pilot's RC mode switch (std_msgs/String: OFFBOARD, HOLD, LAND), as a pilot who
        # took off in another mode flips to OFFBOARD (with sim.launch auto_offboard:=false).
        self._pilot_mode: FCMode | None = None
        rospy.Subscriber("/sim/pilot/mode", String,
                         self.guard.wrap("/sim/pilot/mode", self.on_pilot_mode), queue_size=1)
        self.link = (LockstepLink(self.vehicle.fc, self.sim.sim, self.world.dt, self.guard)
                     if node.lockstep() else None)
        frame_steps = max(1, round(1.0 / (self.cfg.camera.drone.rate_hz * self.world.dt)))
        self.operator = LandingOperator(frame_steps if self.link else None)
        self.out = SimSensors(self.harness, self.link)

    # -- inputs (subscriber threads: stored, applied in the physics loop) ---------------------
    def on_deck_command(self, msg) -> None:
        if self.link:      # the tilt servo's answer, whether or not the command is good
            self.link.deck_command(msg.header.stamp.to_sec())
        command = deck_command_from_msg(msg)
        for name in ("pitch_target", "roll_target"):
            if abs(command[name]) > self.cfg.platform.tilt_max_rad + 1e-9:
                raise MessageError(f"DeckCommand.{name}: {command[name]:.3f} rad "
                                   f"beyond the deck's {self.cfg.platform.tilt_max_rad} rad")
        self._deck_commands.append(command)

    def on_pilot_mode(self, msg) -> None:
        modes = {"OFFBOARD": FCMode.OFFBOARD, "HOLD": FCMode.HOLD, "LAND": FCMode.LAND}
        if msg.data not in modes:
            raise MessageError(f"String.data: {msg.data!r} is not a pilot mode "
                               f"({', '.join(modes)})")
        self._pilot_mode = modes[msg.data]

    # -- the loop ---------------------------------------------------------------------------
    def run(self) -> None:
        world, vehicle = self.world, self.vehicle
        t0 = world.t
        wall_start = time.perf_counter()
        pacer = self.pacer = pacer_for(world.dt, self.rtf, self.link is not None, wall_start)
        steps = 0
        self.out.clock(world.t)
        while not rospy.is_shutdown():
            if self._report_sent and self.stop_after_report:
                rospy.loginfo("sim_world: the run is over (touchdown report sent): the world "
                              "stops stepping")
                rospy.spin()
                break
            if self.link:
                self.link.before_step(world.t)
            step_start = time.perf_counter()
            self.apply_inputs()
            vehicle.advance(world.dt)
            if self.link:
                self.link.after_step()
            steps += 1
            t = world.t
            if steps % CLOCK_EVERY == 0:
                self.out.clock(world.t)
            self.landing_command(t)
            self.out.publish(t)
            self.report(t)
            pause = pacer.pause(t - t0, step_start, time.perf_counter())
            if pause > 0:
                time.sleep(pause)
            if steps % 240 == 0:
                wall = time.perf_counter() - wall_start
                self.guard.values["real_time_factor"] = f"{(t - t0) / max(wall, 1e-9):.3f}"
                self.guard.values["sim_time_s"] = f"{t:.2f}"
                self.guard.values["steps_behind_wall_clock"] = str(pacer.lag_events)
                self.guard.values["lag_forgiven_s"] = f"{pacer.forgiven_s:.3f}"
                if self.link:
                    self.guard.values["lockstep"] = self.link.lockstep.summary()
        vehicle.close()

    def apply_inputs(self) -> None:
        mode, self._pilot_mode = self._pilot_mode, None
        if mode is not None:
            taken = self.vehicle.fc.pilot_switch(mode)
            rospy.loginfo(f"sim_world: pilot switch to {mode.name}: "
                          f"{'taken' if taken else 'refused (no setpoint stream)'}")
        # In lockstep a deck command takes effect the latency after the state it answers.
        command = None
        while self._deck_commands and (self.link is None or self.link.due(
                self._deck_commands[0]["t"], self.world.t)):
            command = self._deck_commands.popleft()
        if command is not None:
            self.harness.command_deck(command["mode"], command["pitch_target"],
                                      command["roll_target"])

    def landing_command(self, t: float) -> None:
        if self.auto_command and self.t_command is None and self.operator.command(
                t, round(t / self.world.dt), self.vehicle.fc.mode is FCMode.OFFBOARD):
            self.t_command = t
            self.forgiven_at_command = self.pacer.forgiven_s
            self.wall_at_command = time.perf_counter()
            self.harness.command(t, self.speed)
            rospy.loginfo(f"sim_world: landing command at {t:.3f} s (drone in OFFBOARD, "
                          f"planner ready), platform at {self.speed} m/s")
        self.harness.faults_in_flight(t)

    def report(self, t: float) -> None:
        if self._report_sent or self.t_command is None:
            return
        m = self.monitor
        if not m.done and t - self.t_command < self.time_limit:
            return
        outcome = m.outcome if m.done else Outcome.TIMEOUT
        h = self.harness
        msg = touchdown_report_msg(t, outcome, m.reason or "no touchdown within the time limit",
                                   m.figures, self.t_command, h.target_at_contact
                                   if h.target_at_contact is not None else h.deck_target)
        self.out.pub["touchdown"].publish(msg)
        self._report_sent = True
        fc = self.vehicle.fc
        wall = time.perf_counter() - self.wall_at_command
        pacing = (f"lockstep: {self.link.lockstep.summary()}" if self.link else
                  f"lag forgiven since the landing command (sim time behind the wall clock): "
                  f"{self.pacer.forgiven_s - self.forgiven_at_command:.3f} s")
        rospy.loginfo(f"sim_world: touchdown report: {outcome.value} ({msg.reason}); oldest "
                      f"setpoint the FC flew in OFFBOARD: {fc.max_setpoint_age_s:.3f} s "
                      f"(at {fc.max_setpoint_age_at_s - self.t_command:.2f} s); "
                      f"{t - self.t_command:.3f} s of sim time in {wall:.3f} s wall "
                      f"(factor {(t - self.t_command) / max(wall, 1e-9):.3f}); {pacing}")


def main() -> None:
    node.quiet_at_shutdown(lambda: SimWorldNode().run())()
