"""The FC estimator's error model (sim/odometry_error.py) against its closed forms: the
white and Gauss-Markov spreads, the correlation time, the random walk's growth, the resets;
truth reports truth; the mode is validated."""
import dataclasses
import math

import numpy as np
import pytest

from coop_landing.config import ConfigError, load_sim_config
from coop_landing.sim.odometry_error import OdometryError

FC = load_sim_config().flight_controller
RTK = FC.odometry_rtk


def only(**values):
    zero = {f.name: 0.0 for f in dataclasses.fields(RTK)}
    zero["error_time_constant_s"] = 1.0
    return dataclasses.replace(RTK, **{**zero, **values})


def run(quality, seconds=200.0, rate_hz=30.0, seed=0):
    e = OdometryError(quality, np.random.default_rng(seed))
    ts = np.arange(0.0, seconds, 1.0 / rate_hz)
    samples = [e.sample(float(t)) for t in ts]
    return e, ts, np.array([s[0] for s in samples]), np.array([s[1] for s in samples])


def test_the_modes_select_their_model_and_truth_reports_truth():
    assert dataclasses.replace(FC, odometry="rtk").odometry_quality is RTK
    assert dataclasses.replace(FC, odometry="gps").odometry_quality is FC.odometry_gps
    assert dataclasses.replace(FC, odometry="truth").odometry_quality is None
    e, _, dp, dv = run(None, seconds=2.0)
    assert not dp.any() and not dv.any() and e.resets == 0


def test_white_noise_has_its_standard_deviation_and_no_memory():
    _, _, dp, dv = run(only(position_noise_m=0.02, velocity_noise_m_s=0.05))
    assert dp.std() == pytest.approx(0.02, rel=0.03)
    assert dv.std() == pytest.approx(0.05, rel=0.03)
    lag1 = np.corrcoef(dp[:-1, 0], dp[1:, 0])[0, 1]
    assert abs(lag1) < 0.05


def test_gauss_markov_error_has_its_spread_and_correlation_time():
    tau, rate = 2.0, 30.0
    _, _, dp, _ = run(only(position_error_m=0.1, error_time_constant_s=tau),
                      seconds=4000.0, rate_hz=rate)
    assert dp.std() == pytest.approx(0.1, rel=0.05)
    lag = int(tau * rate)                               # e^-1 at one time constant
    rho = np.mean([np.corrcoef(dp[:-lag, k], dp[lag:, k])[0, 1] for k in range(3)])
    assert rho == pytest.approx(math.exp(-1.0), abs=0.05)


def test_the_bias_is_a_random_walk():
    drift, T = 0.01, 100.0
    ends = np.array([run(only(drift_m_sqrt_s=drift), seconds=T, rate_hz=10.0, seed=s)[0].bias
                     for s in range(300)])
    assert ends.std() == pytest.approx(drift * math.sqrt(T), rel=0.1)   # sigma sqrt(T)


def test_resets_jump_the_horizontal_bias_about_every_interval():
    e, ts, dp, _ = run(only(reset_interval_s=10.0, reset_jump_m=0.5), seconds=1000.0)
    assert 80 <= e.resets <= 120                         # 1000 s / 10 s, intervals 5-15 s
    jumps = np.nonzero(np.abs(np.diff(dp[:, 0])) > 1e-9)[0]
    gaps = np.diff(ts[jumps])
    assert gaps.min() >= 5.0 - 0.05 and gaps.max() <= 15.0 + 0.05
    assert not dp[:, 2].any()                            # height untouched
    assert np.abs(np.diff(dp[:, 0])).max() <= 0.5 + 1e-12


def test_an_unknown_mode_is_refused_by_name():
    from coop_landing.config import FlightControllerConfig, from_dict, to_dict

    data = to_dict(FC)
    data["odometry"] = "vio"
    with pytest.raises(ConfigError, match="odometry 'vio' is not one of rtk, gps, truth"):
        from_dict(FlightControllerConfig, data, "flight_controller.yaml")
