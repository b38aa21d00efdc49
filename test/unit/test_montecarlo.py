"""Monte Carlo bookkeeping: the Wilson interval against known values, outcome classes,
and draws that depend on the seed only."""
import dataclasses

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


def test_the_sensing_draws_leave_the_earlier_draws_as_they_were():
    from coop_landing.experiments.montecarlo import LOCALISATION_DRAWS, ODOMETRY_DRAWS
    drawn, fixed = draw(0, 60), draw(0, 60, sensing=False)
    assert [dataclasses.replace(t, odometry=None, platform_localisation=None)
            for t in drawn] == fixed
    assert {t.odometry for t in drawn} == set(ODOMETRY_DRAWS)
    assert {t.platform_localisation for t in drawn} == set(LOCALISATION_DRAWS)
    assert all(t.odometry is None and t.platform_localisation is None for t in fixed)


def test_a_trial_flies_the_sensing_it_drew_and_a_bad_mode_is_named():
    from coop_landing.config import ConfigError, load_config, load_sim_config
    from coop_landing.experiments.montecarlo import trial_configs, trial_inputs
    from coop_landing.faults.spec import with_conditions
    config, sim = load_config(), load_sim_config()
    trial = dataclasses.replace(draw(0, 1)[0], odometry="gps", platform_localisation="none")
    _, s = trial_configs(config, sim, trial)
    assert s.flight_controller.odometry == "gps" and s.agv.platform_localisation == "none"
    assert trial_inputs(trial)["odometry"] == "gps"
    _, s = trial_configs(config, sim, dataclasses.replace(trial, odometry=None,
                                                          platform_localisation=None))
    assert s.flight_controller.odometry == sim.flight_controller.odometry
    assert "odometry" not in trial_inputs(draw(0, 1, sensing=False)[0])
    with pytest.raises(ConfigError, match="odometry 'lidar' is not one of"):
        with_conditions(config, sim, odometry="lidar")
    with pytest.raises(ConfigError, match="platform_localisation 'dgps' is not"):
        with_conditions(config, sim, platform_localisation="dgps")


def test_the_report_counts_success_by_sensing():
    from coop_landing.experiments.montecarlo import by_sensing, format_report, summarise
    rows = [{"trial": i, "class": c, "outcome": o, "odometry": od, "platform_localisation": "gps",
             "platform_speed_mps": 1.0, "faults": [], "reason": "r",
             "touchdown_normal_speed_mps": 0.3, "pitch_error_deg": 0.5,
             "touchdown_offset_m": 0.01}
            for i, (c, o, od) in enumerate([("success", "landed", "rtk"),
                                            ("unsafe", "slid", "rtk"),
                                            ("success", "landed", "truth")])]
    assert by_sensing(rows) == {"odometry": {"rtk": [1, 2], "truth": [1, 1]},
                                "platform_localisation": {"gps": [2, 3]}}
    text = format_report(summarise(rows, 0))
    assert "success by odometry: rtk 1/2" in text and "odometry rtk, AGV gps" in text
    assert by_sensing([{k: v for k, v in r.items() if k not in ("odometry",
                                                                "platform_localisation")}
                       for r in rows]) == {}
