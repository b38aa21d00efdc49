"""What every guidance law sees each control tick and what it returns.

All methods share the world, perception, estimator and controller; only guidance differs.
A baseline sees the platform only through its own camera (drone-only EKF): `GuidanceInput`
holds that estimate, its uncertainty and the latest tag sighting.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from coop_landing.config import BaselinesConfig
from coop_landing.control.offboard import Reference


@dataclass(frozen=True)
class TagSighting:
    """The drone camera's latest detection of the deck tag."""

    stamp: float                 # [s]
    center_px: np.ndarray        # (2,) [px]
    p_cam_tag: np.ndarray        # (3,) tag centre in the optical frame [m]
    K: np.ndarray                # camera matrix
    R_world_cam: np.ndarray      # camera attitude at the exposure (from odometry)


@dataclass(frozen=True)
class GuidanceInput:
    t: float                     # [s]
    p: np.ndarray                # drone position (odometry, world ENU) [m]
    v: np.ndarray                # [m/s]
    deck_p: np.ndarray           # estimated deck centre now [m]
    deck_v: np.ndarray           # estimated platform velocity [m/s]
    heading: float               # [rad] plane of travel
    relative_sigma_m: float      # worst-axis 1-sigma of the relative position [m]
    velocity_sigma_m_s: float    # worst-axis 1-sigma of the platform velocity [m/s]
    tag: TagSighting | None
    R: np.ndarray = dataclasses.field(default_factory=lambda: np.eye(3))  # R_world_body


@dataclass(frozen=True)
class Command:
    """The reference to fly; or, with `abort`, the reason the attempt ends."""

    reference: Reference | None
    abort: str | None = None
    lost: bool = False           # the abort is a lost target (Outcome.TARGET_LOST)


def along(heading: float) -> np.ndarray:
    return np.array([math.cos(heading), math.sin(heading), 0.0])


class UnilateralWatch:
    """Drone-only sensing: wait (hover) until the platform velocity is known well enough,
    and declare the target lost when the relative position becomes too uncertain."""

    def __init__(self, cfg: BaselinesConfig) -> None:
        self.cfg = cfg
        self.acquired = False

    def check(self, g: GuidanceInput) -> str | None:
        """None to go on; 'wait' before acquisition; a reason when the target is lost."""
        if not self.acquired:
            if g.velocity_sigma_m_s > self.cfg.acquired_velocity_sigma_m_s:
                return "wait"
            self.acquired = True
        if g.relative_sigma_m > self.cfg.lost_position_sigma_m:
            return (f"tag out of view: relative position sigma {g.relative_sigma_m:.2f} m > "
                    f"{self.cfg.lost_position_sigma_m} m")
        return None


class RelativeMover:
    """A reference point kept relative to the (estimated) deck and moved towards a goal
    relative to it at a bounded speed: the reference then moves with the platform plus
    the bounded closing velocity."""

    def __init__(self) -> None:
        self.rel: np.ndarray | None = None
        self._t: float | None = None

    def step(self, g: GuidanceInput, goal: np.ndarray, speed: float) -> Reference:
        if self.rel is None:
            self.rel = g.p - g.deck_p
        dt = 0.0 if self._t is None else max(g.t - self._t, 0.0)
        self._t = g.t
        delta = np.asarray(goal, float) - self.rel
        dist = float(np.linalg.norm(delta))
        step = delta if dist <= speed * dt else delta * (speed * dt / dist)
        self.rel = self.rel + step
        rate = step / dt if dt > 0 and dist > speed * dt else np.zeros(3)
        return Reference(g.deck_p + self.rel, g.deck_v + rate, np.zeros(3), np.zeros(3),
                         yaw=g.heading)

    def at(self, goal: np.ndarray, tol: float = 1e-3) -> bool:
        return self.rel is not None and float(np.linalg.norm(self.rel - goal)) < tol
