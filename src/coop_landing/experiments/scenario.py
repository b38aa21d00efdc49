"""A landing scenario and its result: light (numpy only), so that processes that only
dispatch runs and collect results (Monte Carlo's parent) never import the simulator."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from coop_landing.sim.camera_mode import CameraMode
from coop_landing.sim.touchdown import Outcome


@dataclass(frozen=True)
class Scenario:
    platform_speed_mps: float
    start: tuple[float, float, float]      # drone relative to the deck centre [m]
    camera: CameraMode = CameraMode.TRUTH
    seed: int = 0
    time_limit_s: float = 20.0
    method: str = "proposed"
    faults: tuple[str, ...] = ()          # NAME[=VALUE] specs (faults/spec.py)


@dataclass
class Result:
    outcome: Outcome
    reason: str
    landing_time_s: float | None
    desired_pitch_deg: float | None
    quad_pitch_deg: float | None
    deck_pitch_deg: float | None
    pitch_error_deg: float | None
    touchdown_normal_speed_mps: float | None
    touchdown_tangential_speed_mps: float | None
    touchdown_offset_m: float | None
    replans: int
    detections: int = 0
    trace: dict = field(default_factory=dict)
    phases: list[str] = field(default_factory=list)   # supervisor transitions, with reasons
    detector_searches: dict = field(default_factory=dict)   # drone camera: roi/fallback/full
    touchdown_footprint_margin_m: float | None = None   # the gear outline inside the deck
    estimate_error_m: float | None = None     # |relative position estimate - truth| then
    estimate_sigma_m: float | None = None     # the estimate's relative sigma then
    nees_mean: float | None = None            # the EKF's relative NEES over the approach (3 dof)
    nees_within_95: float | None = None       # share of its samples <= chi2_3(0.95) = 7.815
    # the drone camera's frames after the landing command (truth, for scoring): CameraSample
    camera_log: list = field(default_factory=list)

    @property
    def success(self) -> bool:
        return self.outcome is Outcome.LANDED


def _failed(outcome: Outcome, reason: str) -> Result:
    return Result(outcome, reason, None, None, None, None, None, None, None, None, 0)


def failed_result(reason: str) -> Result:
    """A run that raised (a bug, not a landing outcome): Outcome.ERROR with the reason."""
    return _failed(Outcome.ERROR, reason)


def result_dict(result: Result, scenario: Scenario, method: str) -> dict:
    """The DESIGN.md `simulate --json` object."""
    out = {k: v for k, v in dataclasses.asdict(result).items()
           if k not in ("trace", "camera_log")}
    out.update(success=result.success, outcome=result.outcome.value, method=method,
               platform_speed_mps=scenario.platform_speed_mps, start=list(scenario.start),
               seed=scenario.seed, camera=scenario.camera.value,
               faults=list(scenario.faults))
    return out


