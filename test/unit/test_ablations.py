"""The cooperative method's ablations (guidance/ablations.py) and Table II's summary over
seeds (experiments/tables.py): what each ablation takes out of the configuration, the
failure mechanism named from a reason, and the per-cell k/N with its Wilson interval."""
import contextlib

from coop_landing.config import load_config
from coop_landing.experiments.montecarlo import wilson
from coop_landing.experiments.tables import TABLE2_METHODS, format_table2, mechanism
from coop_landing.guidance import METHODS
from coop_landing.guidance.ablations import (
    ABLATIONS,
    ablation_config,
    cooperative,
    platform_camera,
)
from coop_landing.guidance.baselines import with_method_camera

CONFIG = load_config()


def test_each_ablation_takes_out_one_mechanism():
    assert CONFIG.deck_control.servo and CONFIG.platform.tilt_max_rad > 0.0
    assert ablation_config(CONFIG, "proposed") is CONFIG
    no_servo = ablation_config(CONFIG, "no_eq24")
    assert not no_servo.deck_control.servo and no_servo.platform == CONFIG.platform
    level = ablation_config(CONFIG, "level_deck")
    assert level.platform.tilt_max_rad == 0.0 and not level.deck_control.servo
    assert ablation_config(CONFIG, "no_platform_camera") is CONFIG
    assert not platform_camera("no_platform_camera") and platform_camera("no_eq24")
    for method in ABLATIONS:
        assert cooperative(method) and method in METHODS and method in TABLE2_METHODS
        # the cooperative method's forward camera, not the baselines' downward one
        assert with_method_camera(CONFIG, method) is CONFIG
    assert not cooperative("falanga")


def test_a_failure_is_named_by_the_part_of_the_standard_it_broke():
    assert mechanism("unsafe", "touched the deck outside the touchdown standard: tangential "
                     "speed 0.55 m/s > 0.50") == "unsafe: tangential speed"
    assert mechanism("unsafe", "touched the deck outside the touchdown standard: pitch "
                     "mismatch 2.31 deg > 2.00; normal speed 0.6 m/s > 0.5") == \
        "unsafe: pitch mismatch"
    assert mechanism("target_lost", "no detection for 3 s") == "target_lost"


def test_several_seeds_per_cell_give_k_of_n_with_the_wilson_interval():
    def row(method, seed, time, outcome="landed", reason=""):
        return {"platform_speed_mps": 1.0, "start": [-5.0, 0.0, 5.0], "method": method,
                "seed": seed, "outcome": outcome, "reason": reason,
                "mechanism": mechanism(outcome, reason), "landing_time_s": time}
    rows = [row("proposed", s, 3.0 + 0.1 * s) for s in range(5)] + \
        [row("no_eq24", s, 3.1) for s in range(3)] + \
        [row("no_eq24", s, None, "unsafe", "touched the deck outside the touchdown "
             "standard: tangential speed 0.6 m/s > 0.5") for s in (3, 4)]
    text = format_table2(rows)
    lo, hi = wilson(3, 5)
    assert "proposed            5/5" in text and "3.20" in text
    assert f"no_eq24             3/5     {100 * lo:4.0f}-{100 * hi:3.0f} %" in text
    assert "unsafe: tangential speed 2" in text
    assert "proposed 5/5" in text and "no_eq24 3/5" in text


def test_an_ablation_changes_the_landing_not_the_world(monkeypatch):
    """level_deck holds the deck level by its own side (planner and platform at tilt limit
    0); the world's deck keeps its joints' range, so its stabiliser still holds it level on
    a jolting chassis."""
    from coop_landing.config import load_sim_config
    from coop_landing.experiments import runner
    from coop_landing.experiments.scenario import Scenario
    from coop_landing.sim.camera_mode import CameraMode

    seen = {}

    class StopError(Exception):
        pass

    def harness(config, *args, **kwargs):
        seen["world"] = config
        raise StopError

    monkeypatch.setattr(runner, "SimHarness", harness)
    with contextlib.suppress(StopError):
        runner.run_landing(CONFIG, load_sim_config(),
                           Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST, method="level_deck"))
    assert seen["world"].platform.tilt_max_rad == CONFIG.platform.tilt_max_rad


def test_a_level_decks_plans_ask_the_deck_for_level():
    """The deck target is the drone's touchdown attitude (phi_opt plus drag and feedback
    effort) within the deck's tilt limit: 0 for a level deck, which the platform takes
    (the drone's deck check then sees it tracking)."""
    import numpy as np

    from coop_landing.planning.planner import CooperativePlanner, DroneState, PlatformState
    level = ablation_config(CONFIG, "level_deck")
    drone = DroneState(np.array([-5.0, 0.0, 5.0]), np.zeros(3))
    platform = PlatformState(np.zeros(3), np.array([1.0, 0.0, 0.0]))
    tilted = CooperativePlanner(CONFIG, contact_offset_m=0.12).plan(0.0, drone, platform)
    flat = CooperativePlanner(level, contact_offset_m=0.12).plan(0.0, drone, platform)
    assert tilted.deck_target_rad < -0.2
    assert abs(flat.phi_opt) < 1e-6 and flat.deck_target_rad == 0.0


def test_the_landing_flies_the_worlds_faulted_link(monkeypatch):
    """A fault's radio conditions (radio_latency, radio_loss) are the harness's config: the
    landing's side must get them too, the ablations changing only their own part."""
    import dataclasses
    import types

    from coop_landing.config import load_sim_config
    from coop_landing.experiments import runner
    from coop_landing.experiments.scenario import Scenario
    from coop_landing.sim.camera_mode import CameraMode

    seen = {}

    class Harness:
        def __init__(self, config, sim, faults, camera, seed):
            self.config = dataclasses.replace(config, radio=dataclasses.replace(
                config.radio, latency_s=0.5))               # as apply_faults would
            self.sim = types.SimpleNamespace(sim=types.SimpleNamespace(
                selected_airframe=types.SimpleNamespace(thrust_to_weight=2.0)))
            self.vehicle = types.SimpleNamespace(fc=types.SimpleNamespace(port=14999))

        def close(self):
            pass

    class Run:
        def __init__(self, harness, scenario, client, config):
            seen["config"] = config

        def run(self):
            return None

    monkeypatch.setattr(runner, "SimHarness", Harness)
    monkeypatch.setattr(runner, "LandingRun", Run)
    runner.run_landing(CONFIG, load_sim_config(),
                       Scenario(1.0, (-5.0, 0.0, 5.0), CameraMode.FAST, method="no_eq24"))
    assert seen["config"].radio.latency_s == 0.5 and not seen["config"].deck_control.servo
