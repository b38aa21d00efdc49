"""What a plan is, without the solvers that make one: the plan (a piecewise-quintic
trajectory with its terminal state), the drone and platform states it starts from, and the
feasibility verdict. Light (numpy only): the ROS nodes that only read plans import this."""
from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from coop_landing.planning.terminal import TerminalSolution


class Feasibility(enum.IntEnum):
    """Result of the input-feasibility test for one primitive."""

    FEASIBLE = 0
    INDETERMINABLE = 1
    INFEASIBLE_THRUST_HIGH = 2
    INFEASIBLE_THRUST_LOW = 3
    INFEASIBLE_RATES = 4


class PlanKind(enum.Enum):
    """What a Plan is: a fresh cooperative plan, the previous one kept, or a safe hold."""

    COOPERATIVE = "cooperative"
    PREVIOUS = "previous"
    HOLD = "hold"


class PlanStatus(enum.Enum):
    """Why a plan is what it is: OK for a fresh cooperative plan, otherwise the cause of a
    fallback (a PREVIOUS plan kept, or a HOLD). The first five are stage one's own
    statuses (planning/terminal.py's TerminalStatus, same values);
    DYNAMICALLY_INFEASIBLE: stage one solved, but no stage-two curve meets every limit and
    stage one's own (K = N, the one flown then) fails Mueller's thrust and body-rate test,
    so none is flown; GO_AROUND: the sequencer's climb-away hold; ACQUIRE: the hold to
    where the cameras can find the deck, before they have; HOLD: a hold for another
    reason."""

    OK = "ok"
    INFEASIBLE = "infeasible"
    WINDOW_MISSED = "window_missed"
    SOLVER_FAILED = "solver_failed"
    INVALID_INPUT = "invalid_input"
    DYNAMICALLY_INFEASIBLE = "dynamically_infeasible"
    GO_AROUND = "go_around"
    HOLD = "hold"
    ACQUIRE = "acquire"


@dataclass(frozen=True)
class DroneState:
    """Quadrotor state in the world frame (ENU): [m], [m/s], [m/s**2]."""

    p_world: np.ndarray
    v_world: np.ndarray
    a_world: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass(frozen=True)
class PlatformState:
    """Deck centre (top surface) and platform motion in the world frame (ENU).

    heading_rad: yaw of the plane of travel [rad]; deck_pitch_rad: current deck pitch
    about the platform's y axis, FLU sign convention [rad].
    """

    p_deck_world: np.ndarray
    v_world: np.ndarray
    a_world: np.ndarray = field(default_factory=lambda: np.zeros(3))
    heading_rad: float = 0.0
    deck_pitch_rad: float = 0.0


def plane_rotation(heading_rad: float) -> np.ndarray:
    """R_world_plane: columns are the plane's x (heading), y (left) and z (up) axes."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Plan:
    """A piecewise-quintic trajectory in the world frame (ENU): on segment k,
    p(t) = sum_i coeffs[k, i] (t - t0 - knots[k])^i for knots[k] <= t - t0 <= knots[k+1],
    knots[0] = 0 and knots[-1] = t_f."""

    kind: PlanKind
    reason: str
    sequence: int
    t0: float                      # [s] start time (clock of the caller)
    t_f: float                     # [s] duration to touchdown
    phi_opt: float                 # [rad] FLU pitch at touchdown of Eq. 2 (drag-free)
    heading_rad: float             # [rad] plane of travel
    knots: np.ndarray              # (K + 1,) [s] segment boundaries from t0
    coeffs: np.ndarray             # (K, 6, 3) power-basis coefficients per segment
    touchdown_point: np.ndarray    # [m] predicted deck centre at t0 + t_f
    terminal_velocity: np.ndarray  # [m/s] world
    terminal_acceleration: np.ndarray  # [m/s**2] world
    feasibility: Feasibility
    stage_one: TerminalSolution | None = None
    t_f_time_optimal: float | None = None   # [s] the physical bound, when computed
    stage_two_margins: dict = field(default_factory=dict)
    # [rad] the deck's target: the pitch the controller will command at touchdown, phi_opt
    # plus the tilt of the rotor-drag compensation at the terminal velocity
    deck_target_rad: float = 0.0
    status: PlanStatus = PlanStatus.OK
    # The platform the plan was made for: its velocity at touchdown [m/s] (world). None:
    # not known (a hold, or a plan from a bag recorded before session 20)
    platform_velocity: np.ndarray | None = None

    @property
    def touchdown_time(self) -> float:
        return self.t0 + self.t_f

    def summary_fields(self) -> dict:
        """The fields of the PLAN_SUMMARY frame (link/radio.py) that tells the platform of
        this plan; landing: it ends on the deck (a hold's touchdown_time is only its end)."""
        return {"plan_sequence": self.sequence, "phi_opt": self.deck_target_rad,
                "t_f": self.t_f, "touchdown_time": self.touchdown_time,
                "touchdown_point": self.touchdown_point,
                "landing": self.kind is not PlanKind.HOLD}

    def sample(self, t: float | np.ndarray):
        """(p, v, a, j) at absolute times t, clamped to [t0, t0 + t_f]; arrays (..., 3)."""
        rel = np.clip(np.asarray(t, dtype=float) - self.t0, 0.0, self.t_f)
        k = np.clip(np.searchsorted(self.knots, rel, side="right") - 1, 0,
                    len(self.knots) - 2)
        tau = (rel - self.knots[k])[..., None]
        c = np.moveaxis(self.coeffs[k], -2, 0)       # (6, ..., 3)
        p = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))))
        v = c[1] + tau * (2 * c[2] + tau * (3 * c[3] + tau * (4 * c[4] + tau * 5 * c[5])))
        a = 2 * c[2] + tau * (6 * c[3] + tau * (12 * c[4] + tau * 20 * c[5]))
        j = 6 * c[3] + tau * (24 * c[4] + tau * 60 * c[5])
        return p, v, a, j
