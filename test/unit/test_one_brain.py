"""One landing logic, two hosts: the in-process runner and the ROS nodes build the same
library objects (the sequencer, the estimator front, the flight rules) and use the same
gating functions, so a rule changed there changes both. Read from the sources (no ROS)."""
import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src" / "coop_landing"
RUNNER = SRC / "experiments" / "runner.py"


def constructed(path: Path) -> set[str]:
    """Names called as constructors or functions anywhere in the module."""
    names = set()
    for n in ast.walk(ast.parse(path.read_text())):
        if isinstance(n, ast.Call):
            f = n.func
            names.add(f.id if isinstance(f, ast.Name) else getattr(f, "attr", ""))
    return names


def imported_from(path: Path, module: str) -> set[str]:
    names = set()
    for n in ast.walk(ast.parse(path.read_text())):
        if isinstance(n, ast.ImportFrom) and n.module == module:
            names.update(a.name for a in n.names)
    return names


@pytest.mark.parametrize("node, objects", [
    ("supervisor", {"LandingSequencer"}),
    ("ekf", {"EstimatorFront"}),
    ("controller", {"FlightCommand"}),
])
def test_the_runner_and_each_node_build_the_same_objects(node, objects):
    assert objects <= constructed(SRC / "ros" / f"{node}.py")
    assert objects <= constructed(RUNNER)


def test_the_planner_node_and_the_runner_gate_replans_with_the_same_rules():
    rules = {"may_replan", "replan_from", "go_around_plan", "closes_window"}
    assert rules <= imported_from(SRC / "ros" / "planner.py", "coop_landing.guidance.sequencer")
    assert rules <= imported_from(RUNNER, "coop_landing.guidance.sequencer")


def test_no_node_holds_landing_rules_or_imports_the_experiments():
    for path in (SRC / "ros").rglob("*.py"):
        text = path.read_text()
        assert "coop_landing.experiments" not in text, path.name
        assert "motors_to_idle" not in text and "commit_blocker" not in text, path.name
    for path in SRC.rglob("*.py"):
        assert "same calls" not in path.read_text(), path
