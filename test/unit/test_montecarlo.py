"""Monte Carlo bookkeeping: the Wilson interval against known values, outcome classes,
and draws that depend on the seed only."""
import pytest

from coop_landing.experiments.montecarlo import classify, draw, wilson
from coop_landing.experiments.scenario import Result
from coop_landing.sim.touchdown import Outcome


def test_wilson_interval_known_values():
    lo, hi = wilson(495, 500)
    assert lo == pytest.approx(0.9768, abs=5e-4) and hi == pytest.approx(0.9957, abs=5e-4)
    lo, hi = wilson(10, 10)
    assert lo == pytest.approx(0.7225, abs=5e-4) and hi == pytest.approx(1.0)


def result(outcome, normal=None, pitch=None, offset=None):
    return Result(outcome, "", None, None, None, None, pitch, normal, None, offset, 0)


def test_classify():
    assert classify(result(Outcome.LANDED, 0.5, 1.0, 0.05), 0.58) == "success"
    assert classify(result(Outcome.LANDED, 1.2, 1.0, 0.05), 0.58) == "unsafe"
    assert classify(result(Outcome.LANDED, 0.5, 11.0, 0.05), 0.58) == "unsafe"
    assert classify(result(Outcome.TARGET_LOST), 0.58) == "safe_abort"
    assert classify(result(Outcome.BOUNCED, 0.9, 3.0, 0.1), 0.58) == "unsafe"
    assert classify(result(Outcome.ERROR), 0.58) == "unsafe"


def test_draws_depend_on_the_seed_only():
    a, b = draw(3, 20), draw(3, 20)
    assert a == b
    assert draw(4, 20) != a
    assert all(0.5 <= t.scenario.platform_speed_mps <= 3.0 for t in a)
    assert all(0.05 <= t.latency_s <= 0.3 and 0.0 <= t.loss <= 0.3 for t in a)
