"""Stage one (Eq. 2): every constraint holds at every node, on the paper's scenarios and
on variants where each constraint binds."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import load_config
from coop_landing.planning.terminal import (
    TerminalProblem,
    TerminalStateSolver,
    TerminalStatus,
    step_numpy,
)

CONFIG = load_config()
PAPER = [(0.8, (-5.0, 5.0)), (1.0, (-5.0, 5.0)), (1.3, (-5.0, 5.0)), (1.5, (-5.0, 5.0)),
         (2.0, (-16.0, 3.0))]
TOL = 1e-6


def scenario(speed, start, **kw):
    return TerminalProblem(x0=np.array([start[0], start[1], 0, 0, 0, 0.0]),
                           target_p=np.zeros(2), target_v=np.array([speed, 0.0]), **kw)


@pytest.fixture(scope="module")
def solver():
    return TerminalStateSolver(CONFIG.planner, CONFIG.platform)


@pytest.fixture(scope="module")
def bound_solver():
    return TerminalStateSolver(CONFIG.planner, CONFIG.platform, time_optimal=True)


def assert_eq2_holds(sol, problem, planner=CONFIG.planner, platform=CONFIG.platform):
    """Recompute every constraint of Eq. 2 from the returned nodes (not the solver's
    own margins)."""
    g = planner.gravity_m_s2
    X, U, T = sol.states, sol.jerks, sol.t_f
    n = U.shape[0]
    np.testing.assert_allclose(X[0], problem.x0, atol=TOL)                         # (2c)
    np.testing.assert_allclose(step_numpy(X[:-1], U, T / n), X[1:], atol=TOL)       # (2b)
    ax, az = X[-1, 4], X[-1, 5]
    phi = math.atan2(ax, az + g)
    assert phi == pytest.approx(sol.phi_opt, abs=1e-12)
    normal = np.array([math.sin(phi), math.cos(phi)])
    p_goal = problem.target_p + problem.target_v * T + problem.target_a * T**2 / 2 \
        + problem.contact_offset_m * normal
    np.testing.assert_allclose(X[-1, 0:2], p_goal, atol=TOL)                        # (2d)
    v_goal = problem.target_v + problem.target_a * T - planner.touchdown_speed_m_s * normal
    np.testing.assert_allclose(X[-1, 2:4], v_goal, atol=TOL)                        # (2e)
    assert np.all(np.linalg.norm(X[:, 2:4], axis=1) <= planner.v_max_m_s + TOL)     # (2f)
    assert np.all(np.linalg.norm(X[:, 4:6], axis=1) <= planner.a_max_m_s2 + TOL)    # (2g)
    assert abs(ax / (az + g)) <= math.tan(platform.tilt_max_rad) + TOL              # (2h)
    assert abs(phi - problem.deck_pitch_rad) / platform.tilt_rate_max_rad_s \
        + platform.actuation_delay_s - TOL <= T                                          # (2i)
    assert problem.window_s + TOL >= T
    brake = (X[-1, 4:6] - problem.target_a) @ normal                  # touchdown brake
    assert abs(brake) <= planner.touchdown_brake_max_m_s2 + TOL
    assert min(sol.margins.values()) >= -TOL, sol.margins


@pytest.mark.parametrize("speed, start", PAPER)
def test_paper_scenarios_feasible_and_every_constraint_holds(solver, speed, start):
    problem = scenario(speed, start)
    sol = solver.solve(problem, warm_start=False)
    assert sol.ok, sol.reason
    assert_eq2_holds(sol, problem)
    # Landing braking: the drone pitches nose-up (negative FLU pitch) at touchdown.
    assert -math.radians(30) < sol.phi_opt < -math.radians(10)


@pytest.mark.parametrize("speed, start", PAPER)
def test_planned_time_within_10_percent_of_the_time_optimal_bound(solver, bound_solver,
                                                                  speed, start):
    problem = scenario(speed, start)
    sol = solver.solve(problem, warm_start=False)
    bound = bound_solver.solve(problem, warm_start=False)
    assert sol.ok and bound.ok, (sol.reason, bound.reason)
    assert_eq2_holds(bound, problem)
    assert bound.t_f <= sol.t_f + 1e-6
    assert sol.t_f <= 1.10 * bound.t_f


def test_actuation_time_bound_binds_for_a_slow_deck():
    platform = dataclasses.replace(CONFIG.platform, tilt_rate_max_rad_s=0.05,
                                   actuation_delay_s=0.5)
    solver = TerminalStateSolver(CONFIG.planner, platform)
    problem = scenario(1.0, (-2.0, 2.0))
    sol = solver.solve(problem, warm_start=False)
    assert sol.ok, sol.reason
    assert_eq2_holds(sol, problem, platform=platform)
    # Binding: equality within tolerance, and much later than with the default deck.
    assert sol.t_f == pytest.approx(abs(sol.phi_opt) / 0.05 + 0.5, abs=1e-4)


def test_touchdown_brake_bound_binds_and_a_loose_one_is_eq2():
    """The default time-optimal landing brakes into the deck at its bound; with the
    bound out of reach the solution brakes harder along the normal (Eq. 2 alone) and
    lands sooner."""
    problem = scenario(1.0, (-5.0, 5.0))
    tight = TerminalStateSolver(CONFIG.planner, CONFIG.platform, time_optimal=True)
    sol = tight.solve(problem, warm_start=False)
    assert sol.ok, sol.reason
    assert_eq2_holds(sol, problem)
    normal = np.array([math.sin(sol.phi_opt), math.cos(sol.phi_opt)])
    limit = CONFIG.planner.touchdown_brake_max_m_s2
    assert sol.states[-1, 4:6] @ normal == pytest.approx(limit, abs=1e-6)
    loose = dataclasses.replace(CONFIG.planner, touchdown_brake_max_m_s2=100.0)
    free = TerminalStateSolver(loose, CONFIG.platform, time_optimal=True).solve(
        problem, warm_start=False)
    assert free.ok, free.reason
    assert_eq2_holds(free, problem, planner=loose)
    free_normal = np.array([math.sin(free.phi_opt), math.cos(free.phi_opt)])
    assert free.states[-1, 4:6] @ free_normal > limit + 0.5
    assert free.t_f < sol.t_f - 0.05


def test_tilt_limit_binds_for_a_stiff_deck():
    platform = dataclasses.replace(CONFIG.platform, tilt_max_rad=math.radians(8))
    solver = TerminalStateSolver(CONFIG.planner, platform)
    problem = scenario(1.0, (-5.0, 5.0))
    sol = solver.solve(problem, warm_start=False)
    assert sol.ok, sol.reason
    assert_eq2_holds(sol, problem, platform=platform)
    assert abs(sol.phi_opt) == pytest.approx(math.radians(8), abs=1e-6)


def test_deck_already_tilted_shortens_the_actuation_bound():
    platform = dataclasses.replace(CONFIG.platform, tilt_rate_max_rad_s=0.05,
                                   actuation_delay_s=0.5)
    solver = TerminalStateSolver(CONFIG.planner, platform)
    level = solver.solve(scenario(1.0, (-2.0, 2.0)), warm_start=False)
    tilted_problem = scenario(1.0, (-2.0, 2.0), deck_pitch_rad=level.phi_opt)
    tilted = solver.solve(tilted_problem, warm_start=False)
    assert tilted.ok
    assert_eq2_holds(tilted, tilted_problem, platform=platform)
    # The level deck forced a compromise between tilt and time; a pre-tilted deck frees it.
    assert tilted.t_f < level.t_f - 0.01


def test_contact_offset_and_platform_acceleration(solver):
    problem = scenario(1.0, (-5.0, 5.0), contact_offset_m=0.12,
                       target_a=np.array([0.3, 0.0]))
    sol = solver.solve(problem, warm_start=False)
    assert sol.ok
    assert_eq2_holds(sol, problem)


def test_landing_window(solver, bound_solver):
    base = scenario(1.0, (-5.0, 5.0))
    free = solver.solve(base, warm_start=False)
    bound = bound_solver.solve(base, warm_start=False)
    # A window between the bound and the free optimum binds: touchdown at its end.
    window = (bound.t_f + free.t_f) / 2
    limited = dataclasses.replace(base, window_s=window)
    sol = solver.solve(limited, warm_start=False)
    assert sol.ok, sol.reason
    assert_eq2_holds(sol, limited)
    assert sol.t_f == pytest.approx(window, abs=1e-5)
    # A window shorter than the physical bound cannot be met, and the status says so.
    short = solver.solve(dataclasses.replace(base, window_s=0.8 * bound.t_f),
                         warm_start=False)
    assert short.status is TerminalStatus.WINDOW_MISSED, short.reason
    assert "landing window" in short.reason
    assert short.t_f == 0.0 and np.all(np.isfinite(short.a_opt))


def test_a_failure_under_a_window_that_does_not_bind_is_not_a_missed_window(solver):
    """A platform nearly standing has a window of minutes: when the solver fails on such a
    problem (a bad warm start) and the same problem without the window lands well inside
    it, the cause is the solver, not the window (which would abort the landing)."""
    long = dataclasses.replace(scenario(0.05, (-5.0, 5.0)), window_s=133.5)
    status, reason = solver._classify_infeasible(long, {"window": 133.0}, "Restoration_Failed")
    assert status is TerminalStatus.SOLVER_FAILED, reason
    assert "133.500 s" in reason and "fits" in reason


def test_warm_start_reaches_the_cold_solution():
    solver = TerminalStateSolver(CONFIG.planner, CONFIG.platform)
    first = solver.solve(scenario(1.0, (-5.0, 5.0)), warm_start=False)
    t = 0.3
    x = np.array([np.interp(t, first.times, first.states[:, i]) for i in range(6)])
    problem = TerminalProblem(x0=x, target_p=np.array([1.0 * t, 0.0]),
                              target_v=np.array([1.0, 0.0]))
    warm = solver.solve(problem, warm_start=True, elapsed_s=t)
    cold = TerminalStateSolver(CONFIG.planner, CONFIG.platform).solve(problem,
                                                                      warm_start=False)
    assert warm.ok and cold.ok
    assert warm.t_f == pytest.approx(cold.t_f, abs=1e-5)
    assert warm.phi_opt == pytest.approx(cold.phi_opt, abs=1e-5)
    assert warm.iterations < cold.iterations
    assert_eq2_holds(warm, problem)


@pytest.mark.parametrize("field, value", [
    ("x0", np.array([np.nan, 0, 0, 0, 0, 0])),
    ("target_v", np.array([np.inf, 0.0])),
    ("target_p", np.zeros(3)),
    ("deck_pitch_rad", float("nan")),
    ("window_s", -1.0),
])
def test_bad_input_gets_a_named_status_not_an_exception(solver, field, value):
    problem = dataclasses.replace(scenario(1.0, (-5.0, 5.0)), **{field: value})
    sol = solver.solve(problem)
    assert sol.status is TerminalStatus.INVALID_INPUT
    assert field in sol.reason
    assert math.isfinite(sol.t_f) and math.isfinite(sol.phi_opt)


def test_unreachable_speed_is_infeasible():
    # The platform outruns the drone's speed limit: no plan can catch it.
    solver = TerminalStateSolver(CONFIG.planner, CONFIG.platform)
    sol = solver.solve(scenario(6.0, (-5.0, 5.0)), warm_start=False)
    assert sol.status in (TerminalStatus.INFEASIBLE, TerminalStatus.SOLVER_FAILED)
    assert not sol.ok and sol.reason
