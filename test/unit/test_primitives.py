"""Stage-two primitives: boundary conditions, optimality, and the feasibility test
against dense sampling."""
import numpy as np
import pytest

from coop_landing.planning.plan import Feasibility
from coop_landing.planning.primitives import check_feasibility, generate

RNG = np.random.default_rng(7)


def random_batch(n, spread=3.0):
    p0, v0, a0 = (RNG.normal(0, spread, (n, 3)) for _ in range(3))
    pf, vf, af = (RNG.normal(0, spread, (n, 3)) for _ in range(3))
    T = RNG.uniform(0.5, 5.0, n)
    return p0, v0, a0, pf, vf, af, T


def test_fixed_end_state_boundary_conditions_hold_to_1e9():
    p0, v0, a0, pf, vf, af, T = random_batch(500)
    prims = generate(p0, v0, a0, pf, vf, af, T)
    ends = T[:, None]
    np.testing.assert_allclose(prims.position(0.0)[:, 0], p0, atol=1e-9)
    np.testing.assert_allclose(prims.velocity(0.0)[:, 0], v0, atol=1e-9)
    np.testing.assert_allclose(prims.acceleration(0.0)[:, 0], a0, atol=1e-9)
    np.testing.assert_allclose(prims.position(ends)[:, 0], pf, atol=1e-9)
    np.testing.assert_allclose(prims.velocity(ends)[:, 0], vf, atol=1e-9)
    np.testing.assert_allclose(prims.acceleration(ends)[:, 0], af, atol=1e-9)


def test_free_end_acceleration_has_zero_end_jerk():
    p0, v0, a0, pf, vf, af, T = random_batch(500)
    free = np.array([True, False, True])
    prims = generate(p0, v0, a0, pf, vf, af, T, free_acceleration=free)
    ends = T[:, None]
    np.testing.assert_allclose(prims.position(ends)[:, 0], pf, atol=1e-9)
    np.testing.assert_allclose(prims.velocity(ends)[:, 0], vf, atol=1e-9)
    np.testing.assert_allclose(prims.acceleration(ends)[:, 0, 1], af[:, 1], atol=1e-9)
    # Optimality condition of the free end: the jerk vanishes at T on free axes.
    np.testing.assert_allclose(prims.jerk(ends)[:, 0][:, free], 0.0, atol=1e-9)


def test_rest_to_rest_is_the_classic_min_jerk_profile():
    prims = generate(np.zeros(3), np.zeros(3), np.zeros(3), [1.0, 0, 0], np.zeros(3),
                     np.zeros(3), 1.0)
    t = np.linspace(0, 1, 11)
    expected = 10 * t**3 - 15 * t**4 + 6 * t**5
    np.testing.assert_allclose(prims.position(t)[0, :, 0], expected, atol=1e-12)


def test_min_jerk_beats_perturbed_polynomials():
    """The closed form is the minimum of the jerk cost among quintics with the same
    boundary conditions: adding any admissible perturbation raises the cost."""
    prims = generate([0, 0, 0], [1, 0, 0], [0, 0, 1], [4, 1, -2], [0, 1, 0], [1, 0, 0], 2.0)
    t = np.linspace(0, 2.0, 4001)
    jerk = prims.jerk(t)[0]
    base = np.trapz(np.sum(jerk**2, axis=1), t)
    # t^3 (t - T)^3 vanishes with its first two derivatives at both ends.
    bump_jerk = np.gradient(np.gradient(np.gradient(t**3 * (t - 2.0)**3, t), t), t)
    for eps in (1e-2, -1e-2, 0.3):
        perturbed = jerk + eps * bump_jerk[:, None]
        assert np.trapz(np.sum(perturbed**2, axis=1), t) > base


def test_thrust_and_rates_hover_and_hand_case():
    hover = generate(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3),
                     np.zeros(3), 1.0)
    np.testing.assert_allclose(hover.thrust([0.0, 0.5]), 9.81, atol=1e-12)
    np.testing.assert_allclose(hover.body_rates([0.3]), 0.0, atol=1e-12)
    # Constant jerk j_x from hover: at t = 0, f = g and |omega| = |j_x| / g.
    from coop_landing.planning.primitives import Primitives
    prim = Primitives(*(np.zeros((1, 3)) for _ in range(5)), np.array([[2.0, 0, 0]]),
                      np.array([1.0]))
    rates = prim.body_rates(0.0)[0, 0]
    np.testing.assert_allclose(np.linalg.norm(rates), 2.0 / 9.81, rtol=1e-12)
    # Tilting forward (thrust towards +x) is a positive rotation about +y.
    assert rates[1] > 0


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_feasibility_agrees_with_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    n = 1500
    p0 = np.zeros((n, 3))
    v0, a0 = rng.normal(0, 1.5, (n, 3)), rng.normal(0, 2.0, (n, 3))
    pf = rng.normal(0, 4.0, (n, 3))
    vf, af = rng.normal(0, 1.5, (n, 3)), rng.normal(0, 2.0, (n, 3))
    T = rng.uniform(0.8, 4.0, n)
    prims = generate(p0, v0, a0, pf, vf, af, T)
    f_min, f_max, w_max = 2.0, 22.9, 6.0
    verdict = check_feasibility(prims, f_min, f_max, w_max)
    s = np.linspace(0.0, 1.0, 1001)
    times = T[:, None] * s[None, :]
    thrust = prims.thrust(times)
    rates = np.linalg.norm(prims.body_rates(times), axis=-1)
    sampled_ok = ((thrust <= f_max) & (thrust >= f_min) & (rates <= w_max)).all(axis=1)
    feasible = verdict == Feasibility.FEASIBLE
    infeasible = verdict >= Feasibility.INFEASIBLE_THRUST_HIGH
    # A feasible verdict is a guarantee: dense sampling never finds a violation.
    assert not np.any(feasible & ~sampled_ok)
    # An infeasible verdict is always backed by a real violation.
    assert not np.any(infeasible & sampled_ok)
    # The test decides nearly everything (both classes present in this batch).
    assert feasible.sum() > 0.1 * n and infeasible.sum() > 0.1 * n
    # Indeterminable only where Mueller's conservative rate bound |j| / f (or the thrust)
    # comes within 5 % of its limit: the bisection cannot decide those, by construction.
    unsure = verdict == Feasibility.INDETERMINABLE
    bound = np.linalg.norm(prims.jerk(times), axis=-1) / thrust
    near = ((bound[unsure].max(axis=1) > 0.95 * w_max)
            | (thrust[unsure].max(axis=1) > 0.95 * f_max)
            | (thrust[unsure].min(axis=1) < 1.05 * f_min))
    assert near.all()
    assert unsure.mean() < 0.05
    # The named cause is a real one.
    high = verdict == Feasibility.INFEASIBLE_THRUST_HIGH
    assert np.all(thrust[high].max(axis=1) > f_max)
    rate_bad = verdict == Feasibility.INFEASIBLE_RATES
    assert np.all(rates[rate_bad].max(axis=1) > w_max)


def test_power_basis_coefficients_match_evaluation():
    p0, v0, a0, pf, vf, af, T = random_batch(20)
    prims = generate(p0, v0, a0, pf, vf, af, T)
    c = prims.coefficients()
    t = 0.37
    powers = t ** np.arange(6)
    np.testing.assert_allclose(np.einsum("i,bik->bk", powers, c), prims.position(t)[:, 0],
                               atol=1e-9)
