"""The drone camera's detection fault hooks (tag_flip, tag_jump), on its deck-tag detections:
where a detector's pose ambiguity or a false corner would act."""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from coop_landing.faults.spec import FaultSet


class DetectionFaults:
    """tag_flip and tag_jump on the drone camera's deck-tag detections (the in-process
    runner and the drone's tag_detector node share it). tag_flip: every other detection
    takes the other pose of the planar ambiguity (the tag normal mirrored about the line
    of sight; the position is the same, so only consumers of the rotation could be misled
    - the EKF uses the position). tag_jump=M: the first detection in each second of sim
    time displaced M metres sideways in the image."""

    def __init__(self, faults: FaultSet) -> None:
        self.flip = bool(faults.get("tag_flip"))
        self.jump_m = faults.get("tag_jump")
        self.seen = 0
        self._last_jump_s = -math.inf

    def apply(self, t: float, obs):
        """The detection (perception.tags.TagObservation) at sim time t [s] as the fault
        makes it."""
        if self.flip and self.seen % 2:
            sight = obs.p_cam_tag / np.linalg.norm(obs.p_cam_tag)
            mirror = 2.0 * np.outer(sight, sight) - np.eye(3)
            obs = dataclasses.replace(obs, R_cam_tag=mirror @ obs.R_cam_tag @ np.diag(
                [1.0, -1.0, -1.0]))
        if self.jump_m is not None and math.floor(t) > self._last_jump_s:
            self._last_jump_s = math.floor(t)
            obs = dataclasses.replace(obs, p_cam_tag=obs.p_cam_tag
                                      + np.array([self.jump_m, 0.0, 0.0]))
        self.seen += 1
        return obs
