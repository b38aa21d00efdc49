"""`coop-landing replay BAG`: the drone side (estimator front + EKF, planner, sequencer) re-run
in process on a recorded landing's inputs, with the configuration of --config-dir and
--set; per plan flown vs replayed, the phases each took and why, the platform estimate
against the truth (simulation bags) or the flown estimate (field bags). Several --set values
make a sweep over the one bag: one row per setting."""
from __future__ import annotations

import argparse
import itertools
import sys
from pathlib import Path

from coop_landing.commands.common import UsageError, write_json
from coop_landing.config import ConfigError, load_config, parse_setting, with_setting

MAX_SETTINGS = 100
# Subsystems a replay does not run: a --set there is accepted (it is valid configuration)
# and said to change nothing.
NOT_REPLAYED = {"controller": "no controller is replayed (the feedback bias is the bag's)",
                "baselines": "the replay flies the cooperative method only",
                "touchdown": "the replay has no contact to judge (evaluate scores the bag)"}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", metavar="BAG",
                        help="a bag from sim.launch or field.launch record:=true")
    parser.add_argument("--config-dir", default=argparse.SUPPRESS,
                        help="folder of the subsystem YAML files (as before the command)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=V[,V...]",
                        help="a configuration value for the replay, e.g. "
                             "estimator.sigma_px=1,2,4 (several: one replay per value; "
                             "several keys: every combination); SUBSYSTEM.KEY of a "
                             "config/SUBSYSTEM.yaml top-level key, values as YAML "
                             "(a list in [], no mappings)")
    parser.add_argument("--plot", metavar="DIR", help="write replay_<bag>.png there")
    parser.add_argument("--json", metavar="FILE|-", help="write the report as JSON")


def settings(texts: list[str]) -> list[dict]:
    """The combinations of the --set values, as {key: value} (one empty one without)."""
    keyed: dict[str, list] = {}
    for text in texts:
        key, values = parse_setting(text)
        if key in keyed:
            raise ConfigError(f"--set {key}: given twice (give its values in one --set)")
        keyed[key] = values
    combos = [dict(zip(keyed, values, strict=True))
              for values in itertools.product(*keyed.values())]
    if len(combos) > MAX_SETTINGS:
        raise ConfigError(f"--set: {len(combos)} combinations, at most {MAX_SETTINGS}")
    return combos


def run(args: argparse.Namespace) -> int:
    from coop_landing.replay.drone_replay import replay
    from coop_landing.replay.report import (
        compare,
        format_report,
        format_sweep,
        headline,
        sweep_row,
    )
    from coop_landing.ros.bag_inputs import BagError, read_inputs

    base = load_config(args.config_dir)
    configs = []
    for setting in settings(args.set):          # every value checked before any replay
        config = base
        for key, value in setting.items():
            config = with_setting(config, key, value)
        configs.append((setting, config))
    try:
        inputs = read_inputs(args.bag)
    except BagError as exc:
        raise UsageError(str(exc)) from None
    for key in dict.fromkeys(k for setting, _ in configs for k in setting):
        subsystem = key.partition(".")[0]
        why = NOT_REPLAYED.get(subsystem)
        if subsystem == "perception" and inputs.detections_from != "images through the detector":
            why = f"the bag's detections are replayed ({inputs.detections_from}), not its images"
        if why:
            sys.stderr.write(f"coop-landing replay: note: --set {key} changes nothing here: "
                             f"{why}\n")
    reports = []
    for setting, config in configs:
        report = compare(inputs, replay(config, inputs), config.planner.replan_period_s)
        report["set"] = setting
        reports.append(report)
    out: dict = {"bag": str(args.bag), "config_dir": str(args.config_dir),
                 "command_t": inputs.command_t}
    if len(reports) == 1:
        out["report"] = reports[0]
    else:
        out["rows"] = [sweep_row(r["set"], r) for r in reports]
        out["reports"] = reports
    if args.plot:
        from coop_landing.experiments import plots

        path = Path(args.plot) / f"replay_{Path(args.bag).stem}.png"
        try:
            out["plot"] = str(plots.replay(reports, inputs.command_t, path,
                                           Path(args.bag).name))
        except OSError as exc:
            raise UsageError(f"--plot {args.plot}: cannot write ({exc.strerror})") from None
    if args.json:
        write_json(out, args.json)
        if args.json == "-":
            return 0
    if len(reports) == 1:
        print(format_report(reports[0], inputs.command_t))
    else:
        print(headline(reports[0]))
        print(format_sweep(out["rows"], list(reports[0]["set"]),
                           reports[0]["estimate"]["against"]))
    if "plot" in out:
        print(f"plot: {out['plot']}")
    return 0

