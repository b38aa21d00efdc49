"""Monte Carlo on a real Dask cluster on localhost (a `dask scheduler` and two `dask worker`
processes), in one test so that one cluster and one local reference serve every check:
the rows equal those of `--jobs 1`; a worker killed (SIGKILL) while it runs a trial loses no
trial; a client killed mid-run is completed by `--resume` without re-running any finished
trial."""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLI = ROOT / "scripts" / "coop-landing"
DASK = Path(sys.executable).parent / "dask"
TRIALS = 20
DEADLINE_S = 1200.0          # wall clock, for a slow one-core machine


def _env():
    return dict(os.environ, PYTHONPATH=f"{ROOT / 'src'}:{os.environ.get('PYTHONPATH', '')}",
                OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _listening(address: str) -> bool:
    host, port = address[len("tcp://"):].rsplit(":", 1)
    with socket.socket() as s:
        return s.connect_ex((host, int(port))) == 0


class Processes:
    """Every process the test starts, each in its own session, all killed at the end."""

    def __init__(self, folder: Path) -> None:
        self.folder, self.started = folder, []

    def start(self, name: str, cmd: list[str]) -> subprocess.Popen:
        with open(self.folder / f"{name}.log", "w") as log:     # the child keeps its copy
            p = subprocess.Popen(cmd, env=_env(), stdout=log, stderr=subprocess.STDOUT,
                                 stdin=subprocess.DEVNULL, start_new_session=True)
        self.started.append(p)
        return p

    def log(self, name: str) -> str:
        return (self.folder / f"{name}.log").read_text()

    def stop(self) -> None:
        for p in self.started:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGKILL)
        for p in self.started:
            p.wait(timeout=30)


def _montecarlo(procs: Processes, name: str, *args) -> subprocess.Popen:
    return procs.start(name, [sys.executable, str(CLI), "montecarlo", "--trials", str(TRIALS),
                              "--seed", "3", "--no-progress", *args])


def _finish(procs: Processes, p: subprocess.Popen, name: str) -> None:
    p.wait(timeout=DEADLINE_S)
    assert p.returncode in (0, 1), procs.log(name)     # 1: an unsafe trial, reported


def _rows(path: Path) -> list[dict]:
    """The complete rows of a results file (header dropped)."""
    lines = path.read_text().split("\n")[:-1] if path.exists() else []
    return [json.loads(line) for line in lines[1:]]


def _wait(condition, what: str, process=None, procs=None, name=None):
    end = time.monotonic() + DEADLINE_S
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        if process is not None:
            assert process.poll() is None, f"the run ended early: {procs.log(name)}"
        time.sleep(0.1)
    raise AssertionError(f"not within {DEADLINE_S} s: {what}")


def test_montecarlo_on_a_cluster(tmp_path: Path):
    from distributed import Client

    procs = Processes(tmp_path)
    address = f"tcp://127.0.0.1:{_free_port()}"
    try:
        procs.start("scheduler", [str(DASK), "scheduler", "--host", "127.0.0.1", "--port",
                                  address.rsplit(":", 1)[1], "--no-dashboard",
                                  "--idle-timeout", "1800"])

        def worker(name):
            # --no-nanny: a killed worker stays dead; --death-timeout: none outlives the test
            return procs.start(name, [str(DASK), "worker", address, "--nthreads", "1",
                                      "--no-nanny", "--no-dashboard", "--name", name,
                                      "--death-timeout", "60"])

        _wait(lambda: _listening(address), "the scheduler listening")
        workers = [worker("worker0"), worker("worker1")]
        # The local reference runs beside the cluster (the same trials, one process).
        local_file = tmp_path / "local.jsonl"
        local = _montecarlo(procs, "local", "--jobs", "1", "--out", str(local_file))
        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)

            # 1. A worker killed while it runs a trial: the run completes with every trial.
            first = tmp_path / "cluster.jsonl"
            run = _montecarlo(procs, "cluster", "--scheduler", address, "--out", str(first))
            _wait(lambda: len(_rows(first)) >= 1, "a first row", run, procs, "cluster")
            victim = next(a for a, info in client.scheduler_info()["workers"].items()
                          if info["name"] == "worker0")

            def executing():   # trials worker0 is running now (not merely assigned)
                return client.run(lambda dask_worker: len(dask_worker.state.executing),
                                  workers=[victim]).get(victim, 0)

            _wait(executing, "worker0 running a trial", run, procs, "cluster")
            os.killpg(workers[0].pid, signal.SIGKILL)
            workers[0].wait(timeout=30)
            _finish(procs, run, "cluster")
            rows = _rows(first)
            assert len(rows) == TRIALS and len({r["key"] for r in rows}) == TRIALS

            # 2. The client killed mid-run: --resume runs only the trials not in the file.
            workers.append(worker("worker2"))
            client.wait_for_workers(2, timeout=120)
            second = tmp_path / "resumed.jsonl"
            run = _montecarlo(procs, "killed", "--scheduler", address, "--out", str(second))
            _wait(lambda: len(_rows(second)) >= 4, "four rows", run, procs, "killed")
            os.killpg(run.pid, signal.SIGKILL)
            run.wait(timeout=30)
            finished = len(_rows(second))
            assert 4 <= finished < TRIALS
            report = tmp_path / "report.json"
            resumed = _montecarlo(procs, "resume", "--scheduler", address, "--resume",
                                  str(second), "--json", str(report))
            _finish(procs, resumed, "resume")
            assert json.loads(report.read_text())["resumed"] == finished
            rows_resumed = _rows(second)
            assert len(rows_resumed) == TRIALS      # each trial once: none was run again

        _finish(procs, local, "local")
        reference = {r["key"]: r for r in _rows(local_file)}
        assert len(reference) == TRIALS
        # Inputs and figures equal, whichever process ran the trial.
        assert {r["key"]: r for r in rows} == reference
        assert {r["key"]: r for r in rows_resumed} == reference
    finally:
        procs.stop()
