"""`coop-landing bench`: the benchmarks, printed as a table and optionally as JSON."""
from __future__ import annotations

import argparse
import os
import platform
import time

from coop_landing.cli import write_json
from coop_landing.config import load_config


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats (a smoke run, not for quoting)")
    parser.add_argument("--json", metavar="FILE|-", help="write the figures as JSON")


def run(args: argparse.Namespace) -> int:
    from coop_landing.bench import planner as planner_bench

    config = load_config(args.config_dir)
    started = time.time()
    results = planner_bench.run(config, quick=args.quick)
    results["machine"] = {"cpus": os.cpu_count(), "processor": platform.processor(),
                          "python": platform.python_version(),
                          "date": time.strftime("%Y-%m-%d", time.gmtime(started))}
    if args.json != "-":
        print(format_table(results))
    write_json(results, args.json)
    return 0


def format_table(results: dict) -> str:
    rows = []
    p = results["planner"]
    for key in ("stage_one_cold", "stage_one_warm", "replan_warm_stage_one_and_two",
                "naive_opti_build_and_solve", "naive_opti_solve_only"):
        r = p[key]
        rows.append(f"{key:34s} median {r['median_ms']:8.2f} ms   p99 {r['p99_ms']:8.2f} ms"
                    f"   (n={r['n']})")
    rows.append(f"{'speedup vs naive (cold / warm)':34s} {p['speedup_cold_vs_naive']:.1f}x"
                f" / {p['speedup_warm_vs_naive']:.1f}x   max |dT_f| vs naive "
                f"{p['max_t_f_difference_vs_naive_s']:.2e} s")
    q = results["primitives"]
    rows.append(f"{'primitives generated':34s} {q['generated_per_s']:12.3e} /s  "
                f"(batch {q['batch']})")
    rows.append(f"{'primitives generated + checked':34s} "
                f"{q['generated_and_checked_per_s']:12.3e} /s  verdicts {q['verdicts']}")
    return "\n".join(rows)
