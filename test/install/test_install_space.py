"""The install space runs on its own ([field]): a copy of the package as a field team clones it
into a workspace, `catkin_make install`, the source, build and devel folders deleted, then
from install/ only: the library and messages import from it, config_check.launch loads the
configuration, and the demo landing (sim.launch at 1.0 m/s) lands.

The environment is built from nothing but the install's setup.bash (and /opt/ros/noetic's
where there is one), the venv's python, and a ROS master on a free port of its own."""
from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# What a clone of the package holds that the build and the install use (Makefile:
# PKG_ENTRIES without test/).
ENTRIES = ("package.xml", "CMakeLists.txt", "setup.py", "src", "nodes", "msg", "srv",
           "launch", "urdf", "config", "rviz", "scripts")
NOETIC = Path("/opt/ros/noetic/setup.bash")
# UDP ports of the simulated FC and the radio pair (radio_port and radio_port + 1), away from
# the launch files' defaults that the rostests use.
MAVLINK_PORT, RADIO_PORT = 14680, 14700


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class InstallSpace:
    def __init__(self, ws: Path) -> None:
        self.ws = ws
        self.install = ws / "install"
        self.master_port = free_port()
        self.env = {"HOME": os.environ.get("HOME", str(ws)), "LANG": "C.UTF-8",
                    "PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin",
                    "ROS_HOME": str(ws / "ros_home"), "MPLBACKEND": "Agg",
                    "ROS_MASTER_URI": f"http://localhost:{self.master_port}"}

    def script(self, command: str, setup: Path) -> list[str]:
        noetic = f"source {NOETIC} && " if NOETIC.is_file() else ""
        return ["bash", "-c", f"{noetic}source {setup} && {command}"]

    def run(self, command: str, timeout_s: float, setup: Path | None = None
            ) -> subprocess.CompletedProcess:
        return subprocess.run(self.script(command, setup or self.install / "setup.bash"),
                              env=self.env, cwd=self.ws, capture_output=True, text=True,
                              timeout=timeout_s, stdin=subprocess.DEVNULL)

    def launch(self, args: str, log: Path) -> subprocess.Popen:
        with open(log, "w") as out:
            return subprocess.Popen(
                self.script(f"exec roslaunch -p {self.master_port} coop_landing {args}",
                            self.install / "setup.bash"),
                env=self.env, cwd=self.ws, stdout=out, stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL, start_new_session=True)

    def wait_for_master(self, launch: subprocess.Popen, log: Path, timeout_s: float) -> None:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if launch.poll() is not None:
                pytest.fail(f"roslaunch exited ({launch.returncode}): {log.read_text()[-2000:]}")
            if self.run("rosnode list", 10.0).returncode == 0:
                return
            time.sleep(0.3)        # polling the master's port, not standing in for it
        pytest.fail(f"no ROS master within {timeout_s} s: {log.read_text()[-2000:]}")

    def echo_one(self, topic: str, timeout_s: float) -> str:
        result = self.run(f"rostopic echo -n 1 {topic}", timeout_s)
        assert result.returncode == 0, result.stdout + result.stderr
        return result.stdout


def stop(launch: subprocess.Popen) -> None:
    if launch.poll() is None:
        os.killpg(launch.pid, signal.SIGINT)
        try:
            launch.wait(timeout=30.0)
        except subprocess.TimeoutExpired:
            os.killpg(launch.pid, signal.SIGKILL)
            launch.wait()


@pytest.fixture(scope="module")
def space(tmp_path_factory) -> InstallSpace:
    ws = tmp_path_factory.mktemp("install_ws")
    package = ws / "src" / "coop_landing"
    package.mkdir(parents=True)
    for entry in ENTRIES:
        source = ROOT / entry
        if source.is_dir():
            shutil.copytree(source, package / entry, symlinks=False,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(source, package / entry)
    space = InstallSpace(ws)
    noetic = f"source {NOETIC} && " if NOETIC.is_file() else ""
    build = subprocess.run(
        ["bash", "-c", f"{noetic}catkin_make -DPYTHON_EXECUTABLE={sys.executable} "
                       "-DCATKIN_ENABLE_TESTING=OFF -DCMAKE_BUILD_TYPE=Release install"],
        env=space.env, cwd=ws, capture_output=True, text=True, timeout=600.0,
        stdin=subprocess.DEVNULL)
    assert build.returncode == 0, (build.stdout + build.stderr)[-4000:]
    for gone in ("src", "build", "devel"):
        shutil.rmtree(ws / gone)
    return space


def test_the_install_holds_the_package_and_nothing_points_back_to_the_source(space):
    share = space.install / "share" / "coop_landing"
    for path in share.rglob("*"):
        assert not path.is_symlink(), f"{path} is a link ({os.readlink(path)})"
    for folder in ("config", "launch", "urdf", "rviz", "msg", "srv"):
        assert (share / folder).is_dir() and any((share / folder).iterdir()), \
            f"{folder}/ not installed"
    probe = ("import coop_landing, coop_landing.msg, coop_landing.srv; "
             "from coop_landing.package_paths import share_dir; "
             "print(coop_landing.__file__); print(coop_landing.msg.__file__); "
             "print(share_dir())")
    result = space.run(f"python -c '{probe}' && rospack find coop_landing", 60.0)
    assert result.returncode == 0, result.stdout + result.stderr
    lines = result.stdout.split()
    assert len(lines) == 4, result.stdout
    for line in lines:
        assert Path(line).resolve().is_relative_to(space.install.resolve()), (line, lines)
    assert Path(lines[2]) == share and Path(lines[3]) == share


def test_config_check_launches_from_the_install(space, tmp_path):
    log = tmp_path / "config_check.log"
    launch = space.launch("config_check.launch", log)
    try:
        space.wait_for_master(launch, log, 60.0)
        status = space.echo_one("/config_check/status", 60.0)
    finally:
        stop(launch)
    assert "configuration loaded" in status and "level: 0" in status, status


def test_the_demo_landing_from_the_install_lands(space, tmp_path):
    log = tmp_path / "sim.log"
    launch = space.launch(
        "sim.launch platform_speed:=1.0 start:=-5,0,5 stop_after_report:=true "
        f"mavlink_port:={MAVLINK_PORT} radio_port:={RADIO_PORT}", log)
    try:
        space.wait_for_master(launch, log, 60.0)
        outcome = space.echo_one("/sim/touchdown/outcome_name", 300.0)
    finally:
        stop(launch)
    assert '"landed"' in outcome, f"{outcome}\n{log.read_text()[-3000:]}"
