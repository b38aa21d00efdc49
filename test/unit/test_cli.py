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
    assert "check-config" in result.stdout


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
