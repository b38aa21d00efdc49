"""How the AGV drives from the landing command on (config/sim.yaml `platform_profile`,
`platform_motion`): a speed setpoint per profile, followed by the AGV's own speed
controller - a first-order lag of `speed_time_constant_s` whose acceleration is held to
[-brake_m_s2, accel_m_s2]:

    constant     at the cruise speed from the command on (already at speed: the paper's
                 Gazebo runs)
    accelerate   from rest at the command to the cruise speed (a heavy UGV starting, the
                 paper's outdoor experiments)
    stop-and-go  at the cruise speed, setpoint 0 from `stop_after_s` after the command for
                 `stop_duration_s`, then the cruise speed again

    v' = clip((v_set(t) - v) / tau, -brake, accel)        stepped at the physics rate

The path stays the straight lane (heading 0). Pure.
"""
from __future__ import annotations

from coop_landing.config import PlatformMotionConfig


class PlatformMotion:
    def __init__(self, cfg: PlatformMotionConfig, profile: str, cruise_m_s: float,
                 t_command: float) -> None:
        self.cfg, self.profile = cfg, profile
        self.cruise, self.t_command = cruise_m_s, t_command
        self.speed = 0.0 if profile == "accelerate" else cruise_m_s      # [m/s]
        self.accel = 0.0                                                  # [m/s**2]

    def setpoint(self, t: float) -> float:
        """[m/s] the speed the profile asks for at t [s]."""
        if self.profile == "stop-and-go":
            since = t - self.t_command - self.cfg.stop_after_s
            if 0.0 <= since < self.cfg.stop_duration_s:
                return 0.0
        return self.cruise

    def step(self, t: float, dt: float) -> float:
        """The speed [m/s] after a step of dt [s] ending at t."""
        cfg = self.cfg
        wanted = (self.setpoint(t) - self.speed) / cfg.speed_time_constant_s
        self.accel = max(-cfg.brake_m_s2, min(cfg.accel_m_s2, wanted))
        self.speed = max(0.0, self.speed + self.accel * dt)
        return self.speed
