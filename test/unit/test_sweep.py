"""Sweeps without landings: the grid's parsing and its errors, the trials it makes, the
results file's streaming, resume and refusals, the report and the plot."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

from coop_landing.experiments import sweep
from coop_landing.experiments.results_file import ResultsFile, ResultsFileError

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "coop-landing"


def test_a_range_and_a_list():
    assert sweep.parse_axis("platform_speed=0.5:3.0:6") == (
        "platform_speed", (0.5, 1.0, 1.5, 2.0, 2.5, 3.0))
    assert sweep.parse_axis("radio_latency=0.05,0.15,0.3") == (
        "radio_latency", (0.05, 0.15, 0.3))
    assert sweep.parse_axis("gust_std=1:1:1") == ("gust_std", (1.0,))


@pytest.mark.parametrize("text, words", [
    ("speed=1:2:3", "unknown axis 'speed'"),
    ("platform_speed", "expected AXIS=VALUES"),
    ("platform_speed=2:1:3", "range is empty"),
    ("platform_speed=1:2:0", "range is empty"),
    ("platform_speed=", "no values"),
    ("platform_speed=1:2", "LO:HI:N"),
    ("platform_speed=1:2:2.5", "whole number"),
    ("platform_speed=a,b", "must be numbers"),
    ("platform_speed=nan", "outside"),
    ("radio_loss=0.5,1.5", "outside"),
    ("radio_latency=0.1,0.1", "repeated"),
    ("camera_noise=10:10.0000001:3", "repeated"),        # equal once kept to 1e-6
    ("platform_speed=1:2:1", "ambiguous"),
    ("platform_speed=0.1:1:300000000", "at most 100"),   # refused before it is made
])
def test_bad_axes_say_what_is_wrong(text, words):
    with pytest.raises(sweep.GridError, match=words):
        sweep.parse_axis(text)


def test_the_grid_and_its_trials():
    with pytest.raises(sweep.GridError, match="given twice"):
        sweep.parse_grid(["radio_loss=0,0.1", "radio_loss=0.2"])
    grid = sweep.parse_grid(["platform_speed=1,2", "radio_latency=0.05,0.3,0.5"])
    trials = sweep.trials(grid, seeds=2)
    assert len(trials) == 12 and [t.index for t in trials] == list(range(12))
    keys = [t.key for t in trials]
    assert len(set(keys)) == 12
    assert keys[0] == "platform_speed=1.0,radio_latency=0.05,seed=0"
    assert keys[-1] == "platform_speed=2.0,radio_latency=0.5,seed=1"
    # Landing s of every cell has the same scenario seed (common random numbers).
    config, sim, scenario = sweep.task(*_configs(), trials[3], base_seed=4)
    assert scenario.platform_speed_mps == 1.0 and scenario.seed == 4 * 100003 + 1
    assert config.radio.latency_s == 0.3


def _configs():
    from coop_landing.config import load_config, load_sim_config
    return load_config(), load_sim_config()


def test_rows_stream_and_resume(tmp_path: Path):
    path = str(tmp_path / "run.jsonl")
    header = {"command": "sweep", "seed": 0}
    out = ResultsFile.create(path, header)
    out.append("a", {"x": 1.0}, {"outcome": "landed", "t": float("nan")})
    out.append("b", {"x": 2.0}, {"outcome": "aborted", "t": 3.0})
    with pytest.raises(ResultsFileError, match="exists"):
        ResultsFile.create(path, header)
    # A run killed while writing its third row: the cut line is dropped, and cut off.
    with open(path, "a") as stream:
        stream.write('{"key": "c", "inputs": {"x": 3')
    again = ResultsFile.resume(path, header)
    assert sorted(again.rows) == ["a", "b"] and again.dropped_partial_line
    assert again.rows["a"]["figures"]["t"] is None            # NaN is not JSON
    assert again.known("a", {"x": 1.0})["figures"]["outcome"] == "landed"
    assert again.known("c", {"x": 3.0}) is None
    with pytest.raises(ResultsFileError, match="row a was run with other inputs"):
        again.known("a", {"x": 1.5})
    again.append("c", {"x": 3.0}, {"outcome": "landed"})
    lines = Path(path).read_text().splitlines()
    assert len(lines) == 4 and all(json.loads(line) for line in lines)
    with pytest.raises(ResultsFileError, match="another run"):
        ResultsFile.resume(path, {"command": "sweep", "seed": 1})
    (tmp_path / "junk").write_text("not json\n")
    with pytest.raises(ResultsFileError, match="not a results file"):
        ResultsFile.resume(str(tmp_path / "junk"), header)
    with pytest.raises(ResultsFileError, match="cannot read"):
        ResultsFile.resume(str(tmp_path / "none.jsonl"), header)


def _row(speed, latency, cls, t=3.0):
    return {"platform_speed": speed, "radio_latency": latency, "class": cls,
            "landing_time_s": t if cls == "success" else None}


def test_report_and_plot(tmp_path: Path):
    grid = {"platform_speed": (1.0, 2.0), "radio_latency": (0.05, 0.3)}
    rows = ([_row(1.0, 0.05, "success")] * 3 + [_row(1.0, 0.3, "success"),
            _row(1.0, 0.3, "safe_abort")] + [_row(2.0, 0.05, "unsafe")]
            + [_row(2.0, 0.3, "success", 4.0)] * 2)
    report = sweep.summarise(grid, 3, 0, rows)
    cells = {(c["platform_speed"], c["radio_latency"]): c for c in report["cells"]}
    assert cells[(1.0, 0.05)]["success_rate"] == 1.0
    assert cells[(1.0, 0.3)]["success"] == 1 and cells[(1.0, 0.3)]["safe_abort"] == 1
    assert cells[(2.0, 0.05)]["unsafe"] == 1 and cells[(2.0, 0.05)]["trials"] == 1
    assert cells[(2.0, 0.3)]["median_landing_time_s"] == 4.0
    assert report["success"] == 6 and report["unsafe"] == 1
    text = sweep.format_report(report)
    assert "100.0 %" in text and len(text.splitlines()) == 2 + 4
    paths = sweep.plot(report, tmp_path / "plots")
    assert [p.name for p in paths] == ["sweep_platform_speed_radio_latency.png"]
    assert paths[0].stat().st_size > 5000
    one = sweep.summarise({"platform_speed": (1.0, 2.0)}, 3, 0, rows)
    assert [p.name for p in sweep.plot(one, tmp_path / "one")] == ["sweep_platform_speed.png"]


def run_cli(*args, cwd=None):
    return subprocess.run([sys.executable, str(CLI), *args], capture_output=True, text=True,
                          timeout=120, stdin=subprocess.DEVNULL, cwd=cwd)


@pytest.mark.parametrize("args", [
    ["sweep", "--grid", "speed=1:2:3", "--seeds", "2"],
    ["sweep", "--grid", "platform_speed=2:1:3", "--seeds", "2"],
    ["sweep", "--seeds", "2"],
    ["sweep", "--grid", "platform_speed=1,2", "--seeds", "0"],
    ["sweep", "--grid", "platform_speed=1,2", "--seeds", "1", "--scheduler",
     "tcp://127.0.0.1:9"],
    ["montecarlo", "--trials", "2", "--scheduler", "tcp://127.0.0.1:9"],
    ["montecarlo", "--trials", "2", "--jobs", "2", "--scheduler", "tcp://127.0.0.1:9"],
    ["montecarlo", "--trials", "2", "--out", "a.jsonl", "--resume", "a.jsonl"],
    ["montecarlo", "--trials", "2", "--resume", "missing.jsonl"],
    ["montecarlo", "--trials", "2", "--scheduler", "localhost"],
    ["montecarlo", "--trials", "2", "--scheduler", "tcp://[::1"],
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(args, tmp_path: Path):
    out = ["--out", "run.jsonl"] if "--out" not in args and "--resume" not in args else []
    result = run_cli(*args, *out, cwd=tmp_path)
    assert result.returncode == 2, result
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr
    assert list(tmp_path.iterdir()) == []
