"""What the subcommands share: the usage error (one line, exit status 2) and the parsing
and output helpers. The commands import these from here, never the CLI back."""
from __future__ import annotations

import argparse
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
    parser.add_argument("--jobs", type=int, default=2, metavar="J",
                        help="worker processes (default 2)")


def check_jobs(args: argparse.Namespace) -> None:
    if not 1 <= args.jobs <= 64:
        raise UsageError(f"--jobs: {args.jobs} is outside [1, 64]")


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
