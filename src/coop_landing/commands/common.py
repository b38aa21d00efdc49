"""What the subcommands share: the usage error (one line, exit status 2) and the parsing
and output helpers. The commands import these from here, never the CLI back."""
from __future__ import annotations

import argparse
import contextlib
import json
import sys


class UsageError(Exception):
    """A user-facing argument or input error: one line, exit status 2."""



def parse_vector(text: str, length: int, name: str) -> tuple[float, ...]:
    """'X,Y,Z' -> floats; UsageError naming the argument when malformed or non-finite."""
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        raise UsageError(f"{name}: expected {length} comma-separated numbers, "
                         f"got {text!r}") from None
    if len(values) != length or not all(v == v and abs(v) != float("inf") for v in values):
        raise UsageError(f"{name}: expected {length} finite comma-separated numbers, "
                         f"got {text!r}")
    return values


def add_jobs_option(parser: argparse.ArgumentParser) -> None:
    """--jobs J (local processes) or --scheduler ADDRESS (a Dask cluster), not both."""
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--jobs", type=int, default=2, metavar="J",
                       help="worker processes on this machine (default 2)")
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run the trials on this Dask scheduler (tcp://HOST:PORT)")


def check_jobs(args: argparse.Namespace) -> None:
    """--jobs in range; a --scheduler reachable (checked before anything is written)."""
    if not 1 <= args.jobs <= 64:
        raise UsageError(f"--jobs: {args.jobs} is outside [1, 64]")
    if getattr(args, "scheduler", None) is not None:
        from coop_landing.experiments.executor import SchedulerError, connect

        try:
            connect(args.scheduler).close()
        except SchedulerError as exc:
            raise UsageError(str(exc)) from None


def add_results_file_options(parser: argparse.ArgumentParser) -> None:
    stream = parser.add_mutually_exclusive_group()
    stream.add_argument("--out", metavar="FILE",
                        help="append each trial's row to FILE (JSON lines) as it finishes")
    stream.add_argument("--resume", metavar="FILE",
                        help="continue the run of FILE: its finished trials are not run again")


@contextlib.contextmanager
def user_errors():
    """The experiments' one-line errors (a results file that does not fit, a cluster lost
    or unfit, a grid that cannot be swept) as UsageError: exit 2, no traceback."""
    from coop_landing.experiments.executor import SchedulerError
    from coop_landing.experiments.results_file import ResultsFileError

    try:
        yield
    except (SchedulerError, ResultsFileError) as exc:
        raise UsageError(str(exc)) from None


def results_file(args: argparse.Namespace, header: dict):
    """The ResultsFile of --out / --resume (None without either); UsageError if unusable."""
    from coop_landing.experiments.results_file import ResultsFile, ResultsFileError

    try:
        if args.resume is not None:
            return ResultsFile.resume(args.resume, header)
        if args.out is not None:
            return ResultsFile.create(args.out, header)
    except ResultsFileError as exc:
        raise UsageError(str(exc)) from None
    return None


def add_world_options(parser: argparse.ArgumentParser) -> None:
    """--lane and --platform-profile: the simulated world's road and the AGV's drive."""
    from coop_landing.config import LANES, PLATFORM_PROFILES

    parser.add_argument("--lane", choices=LANES, default=None,
                        help="the landing lane's ISO 8608 class, flat: level (default: "
                             "config/sim.yaml lane)")
    parser.add_argument("--platform-profile", choices=PLATFORM_PROFILES, default=None,
                        help="how the AGV drives from the landing command on (default: "
                             "config/sim.yaml platform_profile)")


def with_world_options(sim, args: argparse.Namespace):
    """The simulation config with --lane and --platform-profile in place of sim.yaml's."""
    from coop_landing.config import with_world

    return with_world(sim, args.lane, args.platform_profile)


def add_fault_option(parser: argparse.ArgumentParser, help_text: str) -> None:
    parser.add_argument("--fault", action="append", default=[], metavar="NAME[=VALUE]",
                        help=help_text)


def fault_specs(args: argparse.Namespace) -> tuple[str, ...]:
    """The --fault specs, checked (UsageError naming what is wrong)."""
    from coop_landing.faults.spec import FaultError, FaultSet

    try:
        return tuple(FaultSet.parse(args.fault).specs)
    except FaultError as exc:
        raise UsageError(f"--fault: {exc}") from None


def write_json(obj: object, target: str | None) -> None:
    """Write `obj` as JSON to a file, or to stdout when target is '-'."""
    if target is None:
        return
    text = json.dumps(obj, indent=2, sort_keys=True, allow_nan=False)
    if target == "-":
        sys.stdout.write(text + "\n")
        return
    try:
        with open(target, "w", encoding="utf-8") as stream:
            stream.write(text + "\n")
    except OSError as exc:
        raise UsageError(f"--json {target}: cannot write ({exc.strerror})") from None
