"""Monte Carlo on a real Dask cluster on localhost (a `dask scheduler` and two `dask worker`
processes): the rows equal those of `--jobs 1`; a worker killed mid-run (SIGKILL) loses
no trial; a client killed mid-run is completed by `--resume` without re-running any
finished trial."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "coop-landing"
DASK = Path(sys.executable).parent / "dask"
TRIALS = 20
DEADLINE_S = 900.0           # wall clock, for a slow one-core machine


def _env():
    return dict(os.environ, PYTHONPATH=f"{ROOT / 'src'}:{os.environ.get('PYTHONPATH', '')}",
                OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Cluster:
    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.address = f"tcp://127.0.0.1:{_free_port()}"
        self.scheduler = self._start("scheduler", ["scheduler", "--host", "127.0.0.1",
                                                   "--port", self.address.rsplit(":", 1)[1],
                                                   "--no-dashboard"])
        self.workers = []
        for _ in range(2):
            self.add_worker()
        self.wait_for_workers(2)

    def _start(self, name, args):
        with open(self.folder / f"{name}.log", "w") as log:    # the child keeps its copy
            return subprocess.Popen([str(DASK), *args], env=_env(), stdout=log,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)

    def add_worker(self):
        # --no-nanny: a worker killed stays dead (no nanny restarts it).
        name = f"worker{len(self.workers)}"
        self.workers.append(self._start(name, ["worker", self.address, "--nthreads", "1",
                                               "--no-nanny", "--no-dashboard",
                                               "--name", name]))

    def wait_for_workers(self, n):
        from distributed import Client

        with Client(self.address, timeout="60s") as client:
            client.wait_for_workers(n, timeout=120)

    def stop(self):
        for p in [*self.workers, self.scheduler]:
            if p.poll() is None:
                p.terminate()
        for p in [*self.workers, self.scheduler]:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    c = Cluster(tmp_path_factory.mktemp("dask"))
    yield c
    c.stop()


def _montecarlo(*args, wait=True):
    cmd = [sys.executable, str(CLI), "montecarlo", "--trials", str(TRIALS), "--seed", "3",
           "--no-progress", *args]
    if not wait:
        return subprocess.Popen(cmd, env=_env(), stdout=subprocess.DEVNULL,
                                stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
    return subprocess.run(cmd, env=_env(), capture_output=True, text=True,
                          timeout=DEADLINE_S, stdin=subprocess.DEVNULL)


def _rows(path: Path) -> list[dict]:
    """The complete rows of a results file (header dropped)."""
    lines = path.read_text().split("\n")[:-1] if path.exists() else []
    return [json.loads(line) for line in lines[1:]]


def _wait_for_rows(path: Path, n: int, process) -> int:
    """Until the run has written n rows (it is mid-run then); the count."""
    end = time.monotonic() + DEADLINE_S
    while time.monotonic() < end:
        count = len(_rows(path))
        if count >= n:
            return count
        assert process.poll() is None, f"the run ended early: {process.stderr.read()}"
        time.sleep(0.2)
    raise AssertionError(f"{path}: fewer than {n} rows after {DEADLINE_S} s")


@pytest.fixture(scope="module")
def local_rows(tmp_path_factory):
    out = tmp_path_factory.mktemp("local") / "local.jsonl"
    result = _montecarlo("--jobs", "1", "--out", str(out))
    assert result.returncode in (0, 1), result.stderr       # 1: an unsafe trial, reported
    rows = {r["key"]: r for r in _rows(out)}
    assert len(rows) == TRIALS
    return rows


def test_a_worker_killed_mid_run_loses_no_trial(cluster, local_rows, tmp_path):
    out = tmp_path / "cluster.jsonl"
    run = _montecarlo("--scheduler", cluster.address, "--out", str(out), wait=False)
    _wait_for_rows(out, 2, run)
    victim = cluster.workers[0]
    victim.send_signal(signal.SIGKILL)          # mid-trial: each worker is always busy
    victim.wait(timeout=30)
    run.wait(timeout=DEADLINE_S)
    assert run.returncode in (0, 1), run.stderr.read()
    rows = _rows(out)
    assert len(rows) == TRIALS and len({r["key"] for r in rows}) == TRIALS
    assert {r["key"]: r for r in rows} == local_rows     # inputs and figures, equal
    cluster.add_worker()
    cluster.wait_for_workers(2)


def test_a_killed_client_is_resumed_without_rerunning_a_trial(cluster, local_rows, tmp_path):
    out = tmp_path / "resumed.jsonl"
    run = _montecarlo("--scheduler", cluster.address, "--out", str(out), wait=False)
    _wait_for_rows(out, 4, run)
    run.send_signal(signal.SIGKILL)
    run.wait(timeout=30)
    finished = len(_rows(out))
    assert 4 <= finished < TRIALS
    report = tmp_path / "report.json"
    result = _montecarlo("--scheduler", cluster.address, "--resume", str(out),
                         "--json", str(report))
    assert result.returncode in (0, 1), result.stderr
    rows = _rows(out)
    assert json.loads(report.read_text())["resumed"] == finished
    assert len(rows) == TRIALS                  # each trial once: none was run again
    assert {r["key"]: r for r in rows} == local_rows
