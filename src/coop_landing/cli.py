"""The `coop-landing` command line: argument parsing and the subcommand table.

Bad arguments and bad configuration exit 2 with one line on stderr, never a traceback.
Each subcommand lives in its own module and is imported only when it runs.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from coop_landing.commands.common import UsageError
from coop_landing.config import CONFIG_DIR, ConfigError

PROG = "coop-landing"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # argparse's multi-line usage dump becomes one line
        raise UsageError(f"{self.prog}: {message} (see --help)")


# name -> (module with add_arguments(parser) and run(args) -> int, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "plan": ("coop_landing.commands.plan",
             "two-stage cooperative plan for one scenario (Eq. 2 + min-jerk primitives)"),
    "simulate": ("coop_landing.commands.simulate",
                 "one landing in the PyBullet world (in process)"),
    "table": ("coop_landing.commands.table",
              "the paper's Table I or II reproduced in process, next to the paper's figures"),
    "montecarlo": ("coop_landing.commands.montecarlo",
                   "randomised landings: success rate with 95 percent interval, outcomes, worst"),
    "sweep": ("coop_landing.commands.sweep",
              "a grid of conditions x seeds: success rate per cell with its interval, PNGs"),
    "faults": ("coop_landing.commands.faults",
               "the fault catalogue: each fault injected, outcome against docs/FAULTS.md"),
    "figures": ("coop_landing.commands.figures",
                "the paper's Fig. 4(a), 5 and 6 as PNG from fresh runs"),
    "evaluate": ("coop_landing.commands.evaluate",
                 "a recorded landing (bag): touchdown figures again from its trajectories "
                 "(a field bag: from the drone's estimates), Fig. 6 plots"),
    "replay": ("coop_landing.commands.replay",
               "a recorded landing (bag) re-run offline: estimator, planner, sequencer; "
               "flown vs replayed, --set sweeps"),
    "lane": ("coop_landing.commands.lane",
             "the ISO 8608 lane classes: RMS chassis pitch, roll and vertical acceleration"),
    "bench": ("coop_landing.commands.bench",
              "benchmarks: planner, world, perception, estimator, graph, replay"),
    "check-config": ("coop_landing.commands.check_config",
                     "validate a configuration folder (config/*.yaml)"),
}


def build_parser() -> _Parser:
    parser = _Parser(prog=PROG, description="Cooperative landing on a tilting moving deck.")
    parser.add_argument("--config-dir", default=str(CONFIG_DIR),
                        help="folder with the subsystem YAML files (default: %(default)s)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, (module, help_text) in COMMANDS.items():
        command = sub.add_parser(name, help=help_text, description=help_text)
        importlib.import_module(module).add_arguments(command)
    return parser


# Options whose value may start with '-' ("--start -5,0,5"): argparse would read the value
# as an option, so they are joined to it first ("--start=-5,0,5").
VALUE_MAY_BE_NEGATIVE = ("--start",)


def _join_negative_values(argv: Sequence[str]) -> list[str]:
    out: list[str] = []
    tokens = list(argv)
    i = 0
    while i < len(tokens):
        if tokens[i] in VALUE_MAY_BE_NEGATIVE and i + 1 < len(tokens):
            out.append(f"{tokens[i]}={tokens[i + 1]}")
            i += 2
        else:
            out.append(tokens[i])
            i += 1
    return out


def main(argv: Sequence[str] | None = None) -> int:
    try:
        argv = sys.argv[1:] if argv is None else argv
        args = build_parser().parse_args(_join_negative_values(argv))
        module = importlib.import_module(COMMANDS[args.command][0])
        return int(module.run(args))
    except (UsageError, ConfigError) as exc:
        sys.stderr.write(f"{PROG}: {exc}\n".replace(f"{PROG}: {PROG}", PROG))
        return 2
    except KeyboardInterrupt:
        sys.stderr.write(f"{PROG}: interrupted\n")
        return 130
    except BrokenPipeError:   # the reader went away (`| head`): stop quietly, as cat does
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141
    except Exception as exc:  # a bug, not bad input: one line unless asked for more
        if os.environ.get("COOP_LANDING_DEBUG"):
            raise
        sys.stderr.write(f"{PROG}: internal error: {type(exc).__name__}: {exc} "
                         f"(COOP_LANDING_DEBUG=1 shows the traceback)\n")
        return 1
