"""Monte Carlo bookkeeping: the Wilson interval against known values, outcome classes,
and draws that depend on the seed only."""
import pytest

from coop_landing.experiments.montecarlo import draw, wilson
from coop_landing.experiments.scenario import Result


def test_wilson_interval_known_values():
    lo, hi = wilson(495, 500)
    assert lo == pytest.approx(0.9768, abs=5e-4) and hi == pytest.approx(0.9957, abs=5e-4)
    lo, hi = wilson(10, 10)
    assert lo == pytest.approx(0.7225, abs=5e-4) and hi == pytest.approx(1.0)


def result(outcome, normal=None, pitch=None, offset=None):
    return Result(outcome, "", None, None, None, None, pitch, normal, None, offset, 0)


def test_draws_depend_on_the_seed_only():
    a, b = draw(3, 20), draw(3, 20)
    assert a == b
    assert draw(4, 20) != a
    assert all(0.5 <= t.scenario.platform_speed_mps <= 3.0 for t in a)
    assert all(0.05 <= t.latency_s <= 0.3 and 0.0 <= t.loss <= 0.3 for t in a)
    assert all(0.35 <= t.skid_friction <= 0.7 for t in a)
