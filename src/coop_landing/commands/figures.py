"""`coop-landing figures --out DIR`: the paper's Fig. 4(a), 5 and 6 as PNG, from fresh
in-process runs (Table I's scenarios; the four methods at one speed), and the Eq. 24
ablation (eq24_servo.png: the deck's visual servo on and off, experiments/servo_ablation.py,
`--servo-seeds` seeds per case; its table printed)."""
from __future__ import annotations

import argparse
from pathlib import Path

from coop_landing.commands.common import UsageError, add_jobs_option, check_jobs, user_errors
from coop_landing.config import load_config, load_sim_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="folder for the PNGs")
    parser.add_argument("--camera", choices=("fast", "render"), default="fast")
    parser.add_argument("--speed", type=float, default=1.0, metavar="V",
                        help="platform speed of Fig. 5 and 6 [m/s] (default 1.0)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--servo-seeds", type=int, default=3, metavar="N",
                        help="seeds per case of the Eq. 24 ablation (default 3)")
    add_jobs_option(parser)


def run(args: argparse.Namespace) -> int:
    if not 0.0 <= args.speed <= 10.0:
        raise UsageError(f"--speed: {args.speed} is outside [0, 10] m/s")
    if not 1 <= args.servo_seeds <= 100:
        raise UsageError(f"--servo-seeds: {args.servo_seeds} is outside 1..100")
    check_jobs(args)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot create ({exc.strerror})") from None
    from coop_landing.experiments import plots, servo_ablation
    from coop_landing.experiments.pool import run_many, run_tasks
    from coop_landing.experiments.scenario import Scenario
    from coop_landing.experiments.tables import BASELINE_TIME_LIMIT_S, PAPER_METHODS, TABLE1
    from coop_landing.sim.cameras import CameraMode

    config, sim = load_config(args.config_dir), load_sim_config(args.config_dir)
    camera = CameraMode(args.camera)
    table1 = [Scenario(v, start, camera, args.seed) for v, start, _ in TABLE1]
    methods = [Scenario(args.speed, (-5.0, 0.0, 5.0), camera, args.seed,
                        20.0 if m == "proposed" else BASELINE_TIME_LIMIT_S, m)
               for m in PAPER_METHODS]
    ablation = servo_ablation.tasks(config, sim, args.servo_seeds, camera)
    with user_errors():
        results = run_many(config, sim, table1 + methods, args.jobs, keep_trace=True,
                           scheduler=args.scheduler)
        servo_results = run_tasks([task for task, _, _ in ablation], args.jobs,
                                  keep_trace=True, scheduler=args.scheduler)
    groups: dict = {}
    for (_, case, servo), result in zip(ablation, servo_results, strict=True):
        groups.setdefault((case.label, servo), []).append(result)
    r1, r5 = results[:len(table1)], results[len(table1):]
    written = [
        plots.fig4a([(f"{s.platform_speed_mps:.1f} m/s ({r.outcome.value})", r.trace)
                     for s, r in zip(table1, r1, strict=True)], out / "fig4a_trajectories.png"),
        plots.fig5([(f"{s.method} ({r.outcome.value})", r.trace)
                    for s, r in zip(methods, r5, strict=True)], out / "fig5_methods.png"),
        plots.fig6(r5[0].trace, out / "fig6_landing.png",
                   f"proposed, {args.speed:.1f} m/s: {r5[0].outcome.value}, pitch error "
                   f"{r5[0].pitch_error_deg or float('nan'):.2f} deg"),
        plots.eq24([(case.label, servo_ablation.binned(groups[(case.label, True)]),
                     servo_ablation.binned(groups[(case.label, False)]))
                    for case in servo_ablation.CASES], out / "eq24_servo.png"),
    ]
    print(servo_ablation.table({key: servo_ablation.summarise(group)
                                for key, group in groups.items()}))
    for path in written:
        print(path)
    return 0
