"""The baselines' own step (Table II), hosted by the in-process runner beside the landing
sequencer: what each sees (drone-only sensing: the drone-only EKF and its latest tag
sighting) and what it adds to the sequencer's rules.

- falanga: the cooperative planner on a level deck (`plans`); the unilateral watch hovers
  until the platform's velocity is known and ends the attempt when the tag is lost;
- hover_descend, ibvs: their guidance law gives the reference (guidance/hover_descend.py,
  guidance/ibvs.py), behind the same watch.
Aborts go through the sequencer (its ABORT: climb and hold).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from coop_landing.config import Config
from coop_landing.control.offboard import Reference
from coop_landing.estimation.estimate import Estimate
from coop_landing.guidance.ablations import cooperative
from coop_landing.guidance.common import GuidanceInput, TagSighting, UnilateralWatch
from coop_landing.guidance.hover_descend import HoverDescend
from coop_landing.guidance.ibvs import Ibvs
from coop_landing.guidance.sequencer import ABORTED, TARGET_LOST
from coop_landing.perception.extrinsics import drone_camera_rotation


def with_method_camera(config: Config, method: str) -> Config:
    """The configuration a method flies with: the baselines' papers look (nearly) straight
    down (baselines.yaml drone_camera_tilt_rad), the proposed method forward (camera.yaml)."""
    if cooperative(method):
        return config
    camera = dataclasses.replace(config.camera,
                                 drone_camera_tilt_rad=config.baselines.drone_camera_tilt_rad)
    return dataclasses.replace(config, camera=camera)


class BaselineStep:
    def __init__(self, watch: UnilateralWatch | None, guidance, plans: bool) -> None:
        self.watch, self.guidance, self.plans = watch, guidance, plans
        self.tag: TagSighting | None = None

    @classmethod
    def for_method(cls, method: str, config: Config, truth: bool) -> BaselineStep | None:
        """None for the proposed method and its ablations (the sequencer and the planner
        alone)."""
        if cooperative(method):
            return None
        tilt, gear = config.camera.drone_camera_tilt_rad, config.quadrotor.gear_height_m
        watch = None if truth else UnilateralWatch(config.baselines)
        if method == "falanga":
            return cls(watch, None, plans=True)
        if method == "hover_descend":
            return cls(watch, HoverDescend(config.baselines, tilt, gear), plans=False)
        if truth:
            raise ValueError("ibvs needs camera images: use camera fast or render")
        return cls(watch, Ibvs(config.baselines, tilt, gear, drone_camera_rotation(tilt)),
                   plans=False)

    def sighted(self, frame, obs, od, R_body_optical: np.ndarray) -> None:
        """A deck-tag detection; the camera's attitude from the drone's own odometry."""
        self.tag = TagSighting(frame.stamp, obs.center_px, obs.p_cam_tag, frame.camera.K,
                               od.R @ R_body_optical)

    def step(self, t: float, od, est: Estimate, seq, hold: Reference) -> Reference | None:
        """The reference to fly (`hold` while watching the platform), or None: the
        sequencer's flight rules (the plan; after an abort, the climb)."""
        platform = est.platform_at(t)
        g = GuidanceInput(t, od.p, od.v, np.asarray(platform.p_deck_world, float), est.v,
                          est.heading, est.sigma_relative, est.sigma_velocity, self.tag, od.R)
        if self.watch is not None:
            verdict = self.watch.check(g)
            if verdict == "wait":
                return hold                            # hover and watch the platform
            if verdict is not None:
                seq.abort(t, TARGET_LOST, verdict)
                return None
        if self.guidance is None:
            return None
        command = self.guidance.step(g)
        if command.abort is not None:
            seq.abort(t, TARGET_LOST if command.lost else ABORTED, command.abort)
            return None
        return command.reference
