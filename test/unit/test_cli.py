"""The command line: help lists subcommands; bad input exits 2 with one line."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "coop-landing"


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(CLI), *args], capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL)


def test_help_lists_subcommands():
    result = run("--help")
    assert result.returncode == 0
    for command in ("plan", "simulate", "table", "montecarlo", "faults", "figures", "bench",
                    "check-config"):
        assert command in result.stdout


def test_wrong_argument_is_one_line_exit_2():
    for args in (["no-such-command"], ["check-config", "--bogus"], []):
        result = run(*args)
        assert result.returncode == 2, result
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "Traceback" not in result.stderr


def test_check_config_reports_values_as_json():
    result = run("check-config", "--json", "-")
    assert result.returncode == 0, result.stderr
    values = json.loads(result.stdout)
    assert values["platform"]["deck_size_m"] == 0.58


def test_bad_config_dir_is_one_line_exit_2(tmp_path: Path):
    (tmp_path / "quadrotor.yaml").write_text("mass_kg: -1.0\n")
    result = run("--config-dir", str(tmp_path), "check-config")
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "quadrotor.yaml" in result.stderr and "Traceback" not in result.stderr


def test_plan_json_has_the_documented_fields():
    result = run("plan", "--platform-speed", "1.0", "--start", "-5,0,5", "--samples", "11",
                 "--json", "-")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    for key in ("t_f_s", "phi_opt_deg", "a_opt_mps2", "time_optimal_bound_s",
                "stage_one_margins", "stage_two_margins", "trajectory", "stage_one_solve_ms"):
        assert key in report
    assert report["status"] == "ok"
    assert report["time_optimal_bound_s"] <= report["t_f_s"]
    assert min(report["stage_one_margins"].values()) >= -1e-6
    assert len(report["trajectory"]["t"]) == 11
    assert report["trajectory"]["p"][0] == [-5.0, 0.0, 5.0]


def test_plan_bad_arguments_exit_2_with_one_line():
    for args in (["plan", "--platform-speed", "1.0", "--start", "-5,0"],
                 ["plan", "--platform-speed", "nan", "--start", "-5,0,5"],
                 ["plan", "--platform-speed", "1.0", "--start", "-5,0,-1"],
                 ["plan", "--platform-speed", "fast", "--start", "-5,0,5"],
                 ["plan", "--platform-speed", "1.0", "--start", "a,b,c"],
                 ["plan", "--platform-speed", "1.0", "--start", "-5,0,5", "--window", "-2"]):
        result = run(*args)
        assert result.returncode == 2, (args, result.stdout, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "Traceback" not in result.stderr


def test_plan_unreachable_platform_says_so():
    result = run("plan", "--platform-speed", "8.0", "--start", "-5,0,5")
    assert result.returncode == 3
    assert "no cooperative plan" in result.stdout


def test_simulate_bad_arguments_exit_2_with_one_line():
    for args in (["simulate", "--platform-speed", "1.0", "--start", "-5,0,0.1"],
                 ["simulate", "--platform-speed", "-1", "--start", "-5,0,5"],
                 ["simulate", "--platform-speed", "1.0", "--start", "-5,0,5", "--method", "x"],
                 ["simulate", "--platform-speed", "1.0", "--start", "-5,0,5", "--camera",
                  "video"]):
        result = run(*args)
        assert result.returncode == 2, (args, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr


def test_table_refuses_a_table_it_does_not_have():
    result = run("table", "3")
    assert result.returncode == 2 and "invalid choice" in result.stderr
    result = run("table", "2", "--camera", "truth")
    assert result.returncode == 2 and "needs camera images" in result.stderr


def test_experiment_commands_bad_arguments_exit_2_with_one_line():
    for args in (["simulate", "--platform-speed", "1.0", "--start", "-5,0,5", "--fault", "x"],
                 ["simulate", "--platform-speed", "1.0", "--start", "-5,0,5", "--fault",
                  "radio_loss=2"],
                 ["simulate", "--platform-speed", "1.0", "--start", "-5,0,5", "--fault",
                  "gust=1", "--fault", "gust=2"],
                 ["montecarlo", "--trials", "0"],
                 ["montecarlo", "--trials", "10", "--jobs", "0"],
                 ["montecarlo", "--trials", "10", "--fault", "deck_delay"],
                 ["montecarlo", "--trials", "ten"],
                 ["table", "1", "--jobs", "-1"],
                 ["table", "2", "--seeds", "0"],
                 ["table", "1", "--seeds", "3"],
                 ["figures", "--out", "/tmp/x", "--servo-seeds", "0"],
                 ["faults", "--jobs", "100"],
                 ["figures", "--out", "/tmp/x", "--speed", "-3"]):
        result = run(*args)
        assert result.returncode == 2, (args, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "Traceback" not in result.stderr


def test_the_world_options_reach_the_simulation_config_or_exit_2():
    """--lane and --platform-profile replace sim.yaml's values (commands/common.py); an
    unknown class or profile (curve is not built) is refused in one line."""
    import argparse

    from coop_landing.commands.common import add_world_options, with_world_options
    from coop_landing.config import load_sim_config

    parser = argparse.ArgumentParser()
    add_world_options(parser)
    sim = load_sim_config()
    chosen = with_world_options(sim, parser.parse_args(["--lane", "C", "--platform-profile",
                                                        "stop-and-go"]))
    assert (chosen.sim.lane, chosen.sim.platform_profile) == ("C", "stop-and-go")
    kept = with_world_options(sim, parser.parse_args([]))
    assert (kept.sim.lane, kept.sim.platform_profile) == (sim.sim.lane,
                                                          sim.sim.platform_profile)
    for args in (["simulate", "--platform-speed", "1.0", "--start", "-5,0,5", "--lane", "F"],
                 ["table", "1", "--platform-profile", "curve"],
                 ["lane", "--speeds", "1.0,-2"],
                 ["lane", "--seeds", "0"]):
        result = run(*args)
        assert result.returncode == 2, (args, result.stderr)
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert "Traceback" not in result.stderr
