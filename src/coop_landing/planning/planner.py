"""The two-stage cooperative planner: Eq. 2 terminal state, then a 3-D min-jerk trajectory.

Stage one (`terminal.py`) runs in the platform's vertical plane of travel: x along the
platform heading psi, z up, origin at the drone. Its terminal accelerations (a_x, a_z) and
T_f fix the end state of stage two (Eq. 7): per axis a closed-form min-jerk primitive, x and
z ending at stage one's position, velocity and a_opt, the lateral axis y ending on the deck
centre line with the platform's lateral velocity and a_y(T_f) = 0. The plane-frame
polynomial is rotated into the world (ENU) by psi.

Replanning starts from the current state, warm-starting stage one from the previous
solution. If stage one fails, or no stage-two curve meets every limit and stage one's own
fails Mueller's thrust and body-rate test (status DYNAMICALLY_INFEASIBLE: such a plan is
never flown), the previous plan is kept while it has not expired, otherwise a safe hold
(brake to rest, never lower) is returned; the status (plan.py's PlanStatus) names the cause.
No plan ever contains NaN.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from coop_landing.config import Config
from coop_landing.control.geometric import GeometricController, touchdown_pitch
from coop_landing.planning.plan import (  # noqa: F401 (re-exported)
    DroneState,
    Feasibility,
    Plan,
    PlanKind,
    PlanStatus,
    PlatformState,
    plane_rotation,
)
from coop_landing.planning.primitives import Primitives, check_feasibility, generate
from coop_landing.planning.terminal import (
    NO_WINDOW,
    TerminalProblem,
    TerminalStateSolver,
)

# Segment counts tried by stage two, smoothest first (1 = the paper's single quintic).
SEGMENT_COUNTS = (1, 2, 3, 5, 6, 10, 15)
# Stage one bounds the speed at its nodes only; its curve may pass a node's limit by this
# much in between ([m/s], [m/s**2]) and still count as meeting the limit in stage two.
STAGE_TWO_SLACK = 0.05
# Stage two checks this many of the smoothest candidates before the others.
CANDIDATES_FIRST_BATCH = 3


def _candidate_batches(count: int) -> tuple[tuple[int, ...], ...]:
    """Indices of stage two's candidates (SEGMENT_COUNTS order, then K = N) in the batches
    they are checked in: the three smoothest first (the usual choice), then the rest."""
    first = tuple(range(min(CANDIDATES_FIRST_BATCH, count)))
    return (first, tuple(range(len(first), count))) if count > len(first) else (first,)


def _finite(*arrays) -> bool:
    return all(np.all(np.isfinite(np.asarray(a, dtype=float))) for a in arrays)


class CooperativePlanner:
    """Stage one + stage two, with replanning and the fallbacks described above.

    contact_offset_m: height of the drone's reference point above the bottom of its gear
    [m]; the plan puts the reference point that far along the deck normal at touchdown.
    """

    def __init__(self, config: Config, contact_offset_m: float = 0.0) -> None:
        self.config = config
        self.contact_offset_m = contact_offset_m
        self.stage_one = TerminalStateSolver(config.planner, config.platform)
        self.controller_model = GeometricController(config.controller,
                                                    config.planner.gravity_m_s2)
        self._bound_solver: TerminalStateSolver | None = None
        self.previous: Plan | None = None
        self.sequence = 0
        self._stage_one_t0: float | None = None   # [s] time of the last stage-one solution

    @property
    def bound_solver(self) -> TerminalStateSolver:
        """Eq. 2 with w_a = w_j = 0: the time-optimal bound (built on first use)."""
        if self._bound_solver is None:
            self._bound_solver = TerminalStateSolver(self.config.planner, self.config.platform,
                                                     time_optimal=True)
        return self._bound_solver

    def problem(self, drone: DroneState, platform: PlatformState,
                window_s: float = NO_WINDOW) -> TerminalProblem:
        """The stage-one problem in the plane of travel, origin at the drone."""
        R = plane_rotation(platform.heading_rad)
        rel = R.T @ (np.asarray(platform.p_deck_world, float) - np.asarray(drone.p_world, float))
        v_d = R.T @ np.asarray(drone.v_world, float)
        a_d = R.T @ np.asarray(drone.a_world, float)
        v_p = R.T @ np.asarray(platform.v_world, float)
        a_p = R.T @ np.asarray(platform.a_world, float)
        return TerminalProblem(
            x0=np.array([0.0, 0.0, v_d[0], v_d[2], a_d[0], a_d[2]]),
            target_p=rel[[0, 2]], target_v=v_p[[0, 2]], target_a=a_p[[0, 2]],
            deck_pitch_rad=platform.deck_pitch_rad, window_s=window_s,
            contact_offset_m=self.contact_offset_m)

    def plan(self, now_s: float, drone: DroneState, platform: PlatformState,
             window_end_s: float | None = None, with_bound: bool = False,
             force_bias_m_s2: np.ndarray | None = None) -> Plan:
        """(Re)plan from the current state at time now_s [s].

        force_bias_m_s2: the tracking controller's persistent feedback effort (forces the
        model leaves out); it tilts the thrust at touchdown too, so the deck's target
        (Plan.deck_target_rad) includes it.

        window_end_s: absolute latest touchdown time (the platform reaches a no-landing
        zone), or None. with_bound: also solve the time-optimal bound.
        """
        if not _finite(drone.p_world, drone.v_world, drone.a_world, platform.p_deck_world,
                       platform.v_world, platform.a_world, platform.heading_rad,
                       platform.deck_pitch_rad, now_s):
            return self._fallback(now_s, drone, "non-finite state given to the planner",
                                  PlanStatus.INVALID_INPUT)
        window_s = NO_WINDOW if window_end_s is None else window_end_s - now_s
        if window_s <= 0.0:
            return self._fallback(now_s, drone, "landing window already closed",
                                  PlanStatus.WINDOW_MISSED)
        problem = self.problem(drone, platform, window_s)
        # Warm from the last stage-one solution (which a dynamically infeasible plan also
        # leaves), shifted by the time since it; cold after a hold.
        warm = self.previous is not None and self._stage_one_t0 is not None
        elapsed = now_s - self._stage_one_t0 if warm else 0.0
        solution = self.stage_one.solve(problem, warm_start=warm,
                                        elapsed_s=max(elapsed, 0.0))
        if not solution.ok:
            return self._fallback(now_s, drone, f"stage one {solution.status.value}: "
                                  f"{solution.reason}", PlanStatus(solution.status.value))
        self._stage_one_t0 = now_s
        bound = None
        if with_bound:
            bound_solution = self.bound_solver.solve(problem, warm_start=False)
            bound = bound_solution.t_f if bound_solution.ok else None
        bias = np.zeros(3) if force_bias_m_s2 is None else np.asarray(force_bias_m_s2, float)
        if not _finite(bias):
            bias = np.zeros(3)
        plan = self._stage_two(now_s, drone, platform, problem, solution, bound, bias)
        if plan.kind is PlanKind.COOPERATIVE:
            self.previous = plan
        return plan

    def _stage_two(self, now_s, drone, platform, problem, solution, bound, bias) -> Plan:
        """Eq. 5-7 from stage one's terminal state, in K closed-form segments.

        K = 1 is the paper's single quintic per axis. It is not stage one's curve and can
        break the speed or acceleration limit that stage one respects; then the smallest
        K among SEGMENT_COUNTS whose curve meets every limit is used, with x and z knots
        on stage one's nodes (K = N reproduces stage one exactly: its cubic pieces are
        the min-jerk solutions between their own end states) and y from the single
        lateral quintic. The end state and T_f are those of stage one in every case. When no
        K meets every limit, K = N is flown if Mueller's test finds it flyable; otherwise
        the answer is the fallback with status DYNAMICALLY_INFEASIBLE.
        """
        R = plane_rotation(platform.heading_rad)
        p0_w = np.asarray(drone.p_world, float)
        T = solution.t_f
        v0 = R.T @ np.asarray(drone.v_world, float)
        a0 = R.T @ np.asarray(drone.a_world, float)
        deck_at_T = (np.asarray(platform.p_deck_world, float)
                     + np.asarray(platform.v_world, float) * T
                     + np.asarray(platform.a_world, float) * T**2 / 2)
        v_deck_T = R.T @ (np.asarray(platform.v_world, float)
                          + np.asarray(platform.a_world, float) * T)
        end = solution.states[-1]                       # [px, pz, vx, vz, ax, az], plane
        y_f = (R.T @ (deck_at_T - p0_w))[1]
        lateral = generate(np.zeros(3), v0, a0, [end[0], y_f, end[1]],
                           [end[2], v_deck_T[1], end[3]], [end[4], 0.0, end[5]], T)
        n = self.stage_one.n
        options = [k for k in SEGMENT_COUNTS if k < n] + [n]
        # Stage one's terminal hold (zero jerk on its last intervals) starts at a knot in
        # every candidate, so the last segment is the hold's constant acceleration exactly
        # (the min-jerk curve between two states of a zero-jerk curve is that curve).
        moving = np.flatnonzero(np.any(np.abs(solution.jerks) > 1e-9, axis=1))
        hold_start = int(moving[-1]) + 1 if moving.size else 0
        knot_sets = [np.unique(np.append(np.round(np.linspace(0, n, k + 1)).astype(int),
                                         hold_start)) for k in options]
        t_all = solution.times
        y_p, y_v, y_a = (f(t_all)[0, :, 1] for f in
                         (lateral.position, lateral.velocity, lateral.acceleration))
        X = solution.states

        def knot_state(idx):
            return (np.column_stack([X[idx, 0], y_p[idx], X[idx, 1]]),
                    np.column_stack([X[idx, 2], y_v[idx], X[idx, 3]]),
                    np.column_stack([X[idx, 4], y_a[idx], X[idx, 5]]))

        # Candidates in batches, smoothest first: one generate and one limits check per
        # batch; the first batch with a passing candidate ends the search (the smallest
        # passing K, as if all were checked at once, for a fraction of the segments).
        chosen = None
        for batch_options in _candidate_batches(len(options)):
            starts = np.concatenate([knot_sets[i][:-1] for i in batch_options])
            ends = np.concatenate([knot_sets[i][1:] for i in batch_options])
            owner = np.concatenate([np.full(len(knot_sets[i]) - 1, i)
                                    for i in batch_options])
            (p_s, v_s, a_s), (p_e, v_e, a_e) = knot_state(starts), knot_state(ends)
            batch = generate(p_s, v_s, a_s, p_e, v_e, a_e, t_all[ends] - t_all[starts])
            ok, verdict, speed, accel = self._limits(batch)
            passing = [i for i in batch_options if ok[owner == i].all()]
            if passing:
                chosen = passing[0]
                break
        if chosen is None:
            # No candidate meets every limit. Stage one's own curve (K = N) meets the speed
            # and acceleration limits at its nodes and may pass them between them (the
            # lateral quintic, the same in every candidate, too): it is flown, as it always
            # was, unless Mueller's test shows that the vehicle cannot fly it (thrust, body
            # rates) - then no curve is flown.
            chosen = len(options) - 1
            worst = Feasibility(int(verdict[owner == chosen].max()))
            if worst >= Feasibility.INFEASIBLE_THRUST_HIGH:
                return self._fallback(
                    now_s, drone, f"stage two: no curve of {', '.join(map(str, options))} "
                    f"segments meets the limits and stage one's own (K = {n}) fails Mueller's "
                    f"test: {worst.name}", PlanStatus.DYNAMICALLY_INFEASIBLE)
        mine = owner == chosen
        segments = Primitives(*(getattr(batch, name)[mine] for name in
                                ("p0", "v0", "a0", "alpha", "beta", "gamma", "T")))
        coeffs = segments.coefficients() @ R.T       # (K, 6, 3), rows rotated into world
        coeffs[:, 0] += p0_w
        cfg = self.config.planner
        margins = {"stage_two_speed": float(cfg.v_max_m_s - speed[mine].max()),
                   "stage_two_acceleration": float(cfg.a_max_m_s2 - accel[mine].max()),
                   "stage_two_segments": float(segments.size)}
        self.sequence += 1
        phi = solution.phi_opt
        v_T = R @ np.array([end[2], v_deck_T[1], end[3]])
        a_T = R @ np.array([end[4], 0.0, end[5]])
        return Plan(
            kind=PlanKind.COOPERATIVE, reason="ok", sequence=self.sequence, t0=now_s, t_f=T,
            phi_opt=phi, heading_rad=platform.heading_rad, knots=t_all[knot_sets[chosen]],
            coeffs=coeffs, touchdown_point=deck_at_T,
            terminal_velocity=v_T, terminal_acceleration=a_T,
            platform_velocity=np.asarray(platform.v_world, float)
            + np.asarray(platform.a_world, float) * T,
            feasibility=Feasibility(int(verdict[mine].max())), stage_one=solution,
            t_f_time_optimal=bound, stage_two_margins=margins,
            deck_target_rad=self._deck_target(v_T, a_T + bias, platform.heading_rad))

    def _deck_target(self, v_T: np.ndarray, a_T: np.ndarray, heading_rad: float) -> float:
        """The deck's target [rad]: the attitude the drone will fly at touchdown, within the
        deck's tilt limit (a level deck, tilt_max_rad 0, is asked for level)."""
        limit = self.config.platform.tilt_max_rad
        return float(np.clip(touchdown_pitch(self.controller_model, v_T, a_T, heading_rad),
                             -limit, limit))

    def _limits(self, prims: Primitives, samples: int = 40):
        """Per primitive: (meets every limit, Mueller verdict, peak speed, peak accel).

        Speed and acceleration are Eq. 2's limits, sampled densely; thrust and body rates
        are the quadrotor's, by Mueller's test."""
        cfg = self.config.planner
        t = prims.T[:, None] * np.linspace(0.0, 1.0, samples)[None, :]
        speed = np.sqrt(np.max(np.sum(prims.velocity(t)**2, axis=-1), axis=1))
        accel = np.sqrt(np.max(np.sum(prims.acceleration(t)**2, axis=-1), axis=1))
        quad = self.config.quadrotor
        verdict = check_feasibility(prims, quad.thrust_min_m_s2, quad.thrust_max_m_s2,
                                    quad.body_rate_max_rad_s, g=cfg.gravity_m_s2)
        ok = ((speed <= cfg.v_max_m_s + STAGE_TWO_SLACK)
              & (accel <= cfg.a_max_m_s2 + STAGE_TWO_SLACK)
              & (verdict == Feasibility.FEASIBLE))
        return ok, verdict, speed, accel

    def _check(self, prims: Primitives) -> Feasibility:
        """Mueller's test over all segments: the worst verdict."""
        quad = self.config.quadrotor
        return Feasibility(int(np.max(check_feasibility(
            prims, quad.thrust_min_m_s2, quad.thrust_max_m_s2, quad.body_rate_max_rad_s,
            g=self.config.planner.gravity_m_s2))))

    def _fallback(self, now_s: float, drone: DroneState, reason: str,
                  status: PlanStatus) -> Plan:
        """The previous cooperative plan while it has not expired (not when the window
        closed), else a hold; either way with `status`, the cause."""
        prev = self.previous
        if (prev is not None and prev.kind is PlanKind.COOPERATIVE
                and now_s < prev.touchdown_time and status is not PlanStatus.WINDOW_MISSED):
            return dataclasses.replace(prev, kind=PlanKind.PREVIOUS, status=status,
                                       reason=f"{reason}; keeping plan {prev.sequence}")
        return dataclasses.replace(self.hold(now_s, drone, reason), status=status)

    def go_around(self, now_s: float, drone: DroneState, target_p: np.ndarray,
                  target_v: np.ndarray, duration_s: float, reason: str) -> Plan:
        """Leave the approach: one min-jerk primitive to target_p (world, never below the
        current height) in duration_s, ending at target_v (the platform's velocity, so the
        next plan starts from a steady pursuit). Kind HOLD: the caller replans after it."""
        p = np.asarray(drone.p_world, float)
        v = np.asarray(drone.v_world, float)
        a = np.asarray(drone.a_world, float)
        vp = np.asarray(target_v, float).copy()
        vp[2] = 0.0
        pf = np.asarray(target_p, float).copy()
        if not _finite(p, v, a, vp, pf, duration_s):
            return dataclasses.replace(self.hold(now_s, drone, f"{reason} (non-finite "
                                                 "state: hold)"), status=PlanStatus.GO_AROUND)
        T = duration_s
        pf[2] = max(pf[2], p[2])
        prim = generate(p, v, a, pf, vp, np.zeros(3), T)
        self.sequence += 1
        plan = Plan(kind=PlanKind.HOLD, reason=reason, sequence=self.sequence, t0=now_s,
                    t_f=T, phi_opt=0.0, heading_rad=0.0, knots=np.array([0.0, T]),
                    coeffs=prim.coefficients(), touchdown_point=pf, terminal_velocity=vp,
                    terminal_acceleration=np.zeros(3), feasibility=self._check(prim),
                    status=PlanStatus.GO_AROUND)
        self.previous = None
        return plan

    def hold(self, now_s: float, drone: DroneState, reason: str) -> Plan:
        """Brake to rest at the current height or above: a min-jerk primitive to a point
        half the stopping distance ahead, zero end velocity and acceleration."""
        p = np.asarray(drone.p_world, float)
        v = np.asarray(drone.v_world, float)
        a = np.asarray(drone.a_world, float)
        if not _finite(p):
            p = np.zeros(3)   # nothing better is known; the caller has lost its state
        v = v if _finite(v) else np.zeros(3)
        a = a if _finite(a) else np.zeros(3)
        if not math.isfinite(now_s):
            now_s = 0.0
        a_max = self.config.planner.a_max_m_s2
        T = max(1.0, 3.0 * float(np.linalg.norm(v)) / a_max)
        pf = p + v * T / 2
        pf[2] = max(pf[2], p[2])
        prim = generate(p, v, a, pf, np.zeros(3), np.zeros(3), T)
        self.sequence += 1
        plan = Plan(kind=PlanKind.HOLD, reason=reason, sequence=self.sequence, t0=now_s,
                    t_f=T, phi_opt=0.0, heading_rad=0.0, knots=np.array([0.0, T]),
                    coeffs=prim.coefficients(), touchdown_point=pf,
                    terminal_velocity=np.zeros(3), terminal_acceleration=np.zeros(3),
                    feasibility=self._check(prim), status=PlanStatus.HOLD)
        self.previous = None
        return plan


def warm_up(planners) -> None:
    """One plan of each planner before a landing, then back to its fresh state: the first
    call costs far more than a replan (CasADi/IPOPT set-up, the feasibility check's compiled
    code)."""
    drone = DroneState(np.array([-5.0, 0.0, 5.7]), np.zeros(3), np.zeros(3))
    platform = PlatformState(np.array([0.0, 0.0, 0.7]), np.array([1.0, 0.0, 0.0]))
    for planner in planners:
        planner.plan(0.0, drone, platform)
        planner.sequence = 0
        planner.previous = None

