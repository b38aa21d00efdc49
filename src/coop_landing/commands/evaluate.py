"""`coop-landing evaluate BAG`: the touchdown figures of a recorded landing computed again
from its ground-truth trajectories, beside the figures the world published when it
happened, and the paper's Fig. 6 plots (trajectory, drone vs deck pitch, alignment error);
a field bag (no ground truth) from the drone's own odometry and platform estimate, said so
(ros/field_evaluation.py). The evaluated first contact is judged by the touchdown
standard's bounds at contact (standard.py); what follows it (dwell, slide, bounce) is the
world's monitor's to judge, in the recorded outcome."""
from __future__ import annotations

import argparse
from pathlib import Path

from coop_landing.commands.common import UsageError, write_json
from coop_landing.config import load_config

FIGURES = ("landing_time_s", "pitch_error_deg", "quad_pitch_deg", "deck_pitch_deg",
           "touchdown_normal_speed_mps", "touchdown_tangential_speed_mps", "touchdown_offset_m",
           "footprint_margin_m")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("bag", metavar="BAG",
                        help="a bag from sim.launch or field.launch record:=true")
    parser.add_argument("--json", metavar="FILE|-", help="write the figures as JSON")
    parser.add_argument("--plot", metavar="DIR", help="write fig6_<bag>.png there")


def run(args: argparse.Namespace) -> int:
    from coop_landing.ros.bag_evaluation import (
        BagError,
        has_truth,
        judged,
        read_bag,
        recorded_figures,
        touchdown_figures,
        trace,
    )
    from coop_landing.ros.field_evaluation import SOURCE, field_touchdown_figures

    config = load_config(args.config_dir)
    quad, deck, standard = config.quadrotor, config.platform.deck_size_m, config.touchdown
    try:
        if not has_truth(args.bag):
            return _field(args, judged(field_touchdown_figures(args.bag, quad, deck),
                                       standard), SOURCE)
        rec = read_bag(args.bag)
    except BagError as exc:
        raise UsageError(str(exc)) from None
    evaluated = judged(touchdown_figures(rec, quad, deck), standard)
    recorded = recorded_figures(rec)
    out = {"bag": str(args.bag), "evaluated": evaluated, "recorded": recorded,
           "evaluated_from": "the simulator's truth (/sim/quad/odometry, /sim/deck/state)"}
    if args.plot:
        from coop_landing.experiments import plots

        path = Path(args.plot) / f"fig6_{Path(args.bag).stem}.png"
        try:
            out["plot"] = str(plots.fig6(trace(rec), path, f"{Path(args.bag).name}"))
        except OSError as exc:
            raise UsageError(f"--plot {args.plot}: cannot write ({exc.strerror})") from None
    if args.json:
        write_json(out, args.json)
        if args.json == "-":
            return 0
    print(f"bag {args.bag}: {recorded['outcome'] if recorded else 'no touchdown report'}"
          + (f" ({recorded['reason']})" if recorded else ""))
    print(f"{'figure':34s} {'evaluated':>10s} {'recorded':>10s}")
    for key in FIGURES:
        e = evaluated.get(key) if evaluated else None
        r = recorded.get(key) if recorded else None
        print(f"{key:34s} {'-' if e is None else f'{e:10.3f}':>10s} "
              f"{'-' if r is None else f'{r:10.3f}':>10s}")
    if evaluated:
        print(verdict(evaluated))
    if "plot" in out:
        print(f"plot: {out['plot']}")
    return 0


def _field(args: argparse.Namespace, evaluated: dict | None, source: str) -> int:
    """A field bag: the figures from the drone's own estimates, said so."""
    out = {"bag": str(args.bag), "evaluated": evaluated, "recorded": None,
           "evaluated_from": source}
    if args.plot:
        raise UsageError(f"--plot: {args.bag} has no ground truth to draw Fig. 6 from")
    if args.json:
        write_json(out, args.json)
        if args.json == "-":
            return 0
    print(f"bag {args.bag}: evaluated from {source}")
    if evaluated is None:
        print("no touchdown found (no impact in the odometry near the estimated deck, no "
              "motor cut near it)")
        return 0
    print(f"contact from {evaluated['contact_from']}")
    for key in FIGURES:
        print(f"{key:34s} {evaluated[key]:10.3f}")
    print(verdict(evaluated))
    return 0


def verdict(evaluated: dict) -> str:
    """The standard's word on the evaluated first contact, one line."""
    if evaluated["within_standard"]:
        return "first contact: within the touchdown standard (config/touchdown.yaml)"
    return "first contact: outside the touchdown standard: " + "; ".join(evaluated["violations"])
