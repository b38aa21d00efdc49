"""The hover-then-descend baseline (after Wang et al. / Rabelo et al.): fly to a hover
point above the platform, align within thresholds for a hold time, then descend while
aligned; the descent stops and alignment restarts when the error grows.

The baselines' drone camera looks 40 deg forward of straight down (baselines.yaml):
straight above the deck the tag is out of view. The hover point is therefore on the
camera's line of sight through the deck, h tan(tilt) behind it at height h, and the
descent follows that line, keeping the tag centred. Below `final_height_m` the last step
onto the deck flies on the estimate alone (the tag leaves the view).
"""
from __future__ import annotations

import enum
import math

import numpy as np

from coop_landing.config import BaselinesConfig
from coop_landing.guidance.common import Command, GuidanceInput, RelativeMover, along

INTO_DECK_M = 0.05   # [m] the last step aims this far below the touchdown height


class Phase(enum.Enum):
    APPROACH = "approach"
    ALIGN = "align"
    DESCEND = "descend"
    FINAL = "final"


class HoverDescend:
    def __init__(self, cfg: BaselinesConfig, camera_tilt_rad: float, gear_height_m: float
                 ) -> None:
        self.cfg = cfg
        self.tan_tilt = math.tan(camera_tilt_rad)
        self.gear = gear_height_m
        self.mover = RelativeMover()
        self.phase = Phase.APPROACH
        self.height = cfg.hover_height_m
        self.aligned_since: float | None = None
        self.realignments = 0
        self._t: float | None = None

    def line_of_sight(self, heading: float, height: float) -> np.ndarray:
        """Goal relative to the deck centre at `height` [m] above the deck."""
        return -along(heading) * height * self.tan_tilt + np.array([0.0, 0.0,
                                                                    height + self.gear])

    def step(self, g: GuidanceInput) -> Command:
        cfg = self.cfg
        dt = 0.0 if self._t is None else max(g.t - self._t, 0.0)
        self._t = g.t
        goal = self.line_of_sight(g.heading, self.height)
        error = (g.p - g.deck_p) - goal
        horizontal = float(np.linalg.norm(error[:2]))
        rel_speed = float(np.linalg.norm(g.v - g.deck_v))
        if self.phase is Phase.APPROACH:
            if self.mover.at(goal):
                self.phase = Phase.ALIGN
        elif self.phase is Phase.ALIGN:
            if horizontal < cfg.align_position_m and rel_speed < cfg.align_velocity_m_s:
                if self.aligned_since is None:
                    self.aligned_since = g.t
                if g.t - self.aligned_since >= cfg.align_hold_s:
                    self.phase = Phase.DESCEND
            else:
                self.aligned_since = None
        elif self.phase is Phase.DESCEND:
            if horizontal > cfg.realign_position_m:
                self.phase, self.aligned_since = Phase.ALIGN, None
                self.realignments += 1
            else:
                self.height = max(self.height - cfg.descent_speed_m_s * dt, cfg.final_height_m)
                if self.height <= cfg.final_height_m:
                    self.phase = Phase.FINAL
        if self.phase is Phase.FINAL:
            final = np.array([0.0, 0.0, self.gear - INTO_DECK_M])
            return Command(self.mover.step(g, final, cfg.final_speed_m_s))
        goal = self.line_of_sight(g.heading, self.height)
        speed = cfg.approach_speed_m_s if self.phase is Phase.APPROACH else \
            cfg.descent_speed_m_s * math.hypot(1.0, self.tan_tilt) + 1e-3
        return Command(self.mover.step(g, goal, speed))
