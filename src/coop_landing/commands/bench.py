"""`coop-landing bench`: the benchmarks, printed as a table and optionally as JSON."""
from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

from coop_landing.commands.common import UsageError, write_json
from coop_landing.config import load_config, load_sim_config

SECTIONS = ("planner", "world", "perception", "estimator", "graph", "replay")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true",
                        help="fewer repeats (a smoke run, not for quoting)")
    parser.add_argument("--only", choices=SECTIONS, help="run one section")
    parser.add_argument("--json", metavar="FILE|-", help="write the figures as JSON")
    parser.add_argument("--bag", metavar="BAG",
                        help="the bag of the replay benchmark (default: demo/landing.bag, "
                             "written by make demo)")


def run(args: argparse.Namespace) -> int:
    if args.bag and args.only not in (None, "replay"):
        raise UsageError(f"--bag is the replay benchmark's: not with --only {args.only}")
    config = load_config(args.config_dir)
    started = time.time()
    results = {}
    if args.only in (None, "planner"):
        from coop_landing.bench import planner as planner_bench

        results.update(planner_bench.run(config, load_sim_config(args.config_dir),
                                          quick=args.quick))
    if args.only in (None, "world"):
        from coop_landing.bench import world as world_bench

        results["world"] = world_bench.run(config, load_sim_config(args.config_dir),
                                           quick=args.quick)
    if args.only in (None, "perception"):
        from coop_landing.bench import perception as perception_bench

        results["perception"] = perception_bench.run(config, load_sim_config(args.config_dir),
                                                     quick=args.quick)
    if args.only in (None, "estimator"):
        from coop_landing.bench import estimator as estimator_bench

        runs = 5 if args.quick else 20
        results["estimator"] = {f"latency_{lat:.2f}_s": estimator_bench.evaluate(config, lat,
                                                                                 runs)
                                for lat in (0.05, 0.2)}
    if args.only in (None, "graph"):
        from coop_landing.bench import graph as graph_bench

        results["graph"] = graph_bench.run()
    if args.only in (None, "replay"):
        from coop_landing.bench import replay as replay_bench
        from coop_landing.ros.bag_inputs import BagError

        bag = args.bag or replay_bench.DEMO_BAG
        if args.bag is None and not replay_bench.DEMO_BAG.is_file() and args.only is None:
            results["replay"] = {"skipped": f"no {bag} (make demo writes it; or --bag)"}
        else:
            try:
                results["replay"] = replay_bench.run(config, bag, quick=args.quick)
            except BagError as exc:
                raise UsageError(f"{'--bag' if args.bag else 'bench --only replay'}: {exc}"
                                 + ("" if args.bag else " (make demo writes it; or --bag)")
                                 ) from None
    results["machine"] = {"cpus": os.cpu_count(), "processor": platform.processor(),
                          "python": platform.python_version(),
                          "date": time.strftime("%Y-%m-%d", time.gmtime(started))}
    if args.json != "-":
        print(format_table(results))
    write_json(results, args.json)
    return 0


def format_table(results: dict) -> str:
    rows = []
    if "planner" in results:
        rows += _planner_rows(results)
    if "world" in results:
        rows += _world_rows(results["world"])
    if "perception" in results:
        rows += _perception_rows(results["perception"])
    if "estimator" in results:
        rows += _estimator_rows(results["estimator"])
    if "graph" in results:
        rows += _graph_rows(results["graph"])
    if "replay" in results:
        r = results["replay"]
        rows.append(f"replay: {r['skipped']}" if "skipped" in r else
                    f"{'replay of ' + Path(r['bag']).name:34s} median {r['median_wall_s']:.3f} s "
                    f"for {r['bag_s']:.1f} s of bag: {r['times_real_time']:.1f}x real time "
                    f"(max {r['max_wall_s']:.3f} s, n={r['runs']}; set-up before it "
                    f"{r['median_setup_s']:.2f} s)")
    return "\n".join(rows)


def _graph_rows(g: dict) -> list[str]:
    rows = [f"ROS graph, one landing at {g['platform_speed_mps']} m/s (landing command to "
            "touchdown report):"]
    for mode, what in (("real_time", "real-time factor kept"),
                       ("lockstep", "sim s per wall s, ceiling lifted")):
        r = g[mode]
        if "error" in r:
            rows.append(f"  {mode:9s} {r['error']}")
            continue
        waited = (f", waited {r['waited_for_answers_s']:.2f} s for answers"
                  if "waited_for_answers_s" in r else "")
        rows.append(f"  {mode:9s} {what:32s} {r['sim_seconds_per_wall_second']:6.3f}  "
                    f"({r['sim_seconds']:.2f} s sim in {r['wall_seconds']:.2f} s wall{waited}; "
                    f"{r['outcome']})")
    return rows


def _perception_rows(p: dict) -> list[str]:
    rows = ["tag pose (drone camera, deck tag, 1-6 m): camera/search angle detected max-err "
            "median-err detect-ms median p99"]
    for mode, table in p.items():
        if mode == "roi_searches":
            continue
        for angle, r in table.items():
            err = (f"{r['max_position_error_pct_of_range']:.2f} %"
                   if r["max_position_error_pct_of_range"] is not None else "-")
            med = (f"{r['median_position_error_pct_of_range']:.2f} %"
                   if r["median_position_error_pct_of_range"] is not None else "-")
            rows.append(f"  {mode:11s} {angle:>3s}{' deg' if angle != 'all' else '    '}  "
                        f"{100 * r['detection_rate']:5.0f} %  {err:>8s}  {med:>8s}  "
                        f"{r['median_detect_ms']:6.2f} {r['p99_detect_ms']:6.2f}")
    c = p.get("roi_searches")
    if c:
        rows.append(f"  ROI searches: {c['found_in_roi']} found in the crop, "
                    f"{c['fell_back_to_full_frame']} fell back to the full frame, "
                    f"{c['no_usable_prediction']} without a usable prediction")
    return rows


def _estimator_rows(e: dict) -> list[str]:
    rows = []
    for key, r in e.items():
        for label in ("timestamp_aware", "arrival_time"):
            x = r[label]
            rows.append(f"EKF {key} {label:16s} RMSE {100 * x['relative_rmse_m']:6.2f} cm  "
                        f"mean NEES {x['mean_nees']:8.2f} (95 % band {x['nees_band_95'][0]:.2f}"
                        f"-{x['nees_band_95'][1]:.2f}), steps in band "
                        f"{100 * x['fraction_of_steps_in_band']:.0f} %")
    return rows


def _world_rows(w: dict) -> list[str]:
    rows = [f"{'physics steps':34s} {w['physics']['steps_per_s']:10.0f} /s  "
            f"(step rate {w['physics']['physics_rate_hz']:.0f} Hz)"]
    for key, r in w["cameras"].items():
        if isinstance(r, dict):
            rows.append(f"{'camera ' + key:34s} median {r['median_ms']:8.2f} ms  "
                        f"{r['frames_per_s']:8.1f} frames/s  tag detected in "
                        f"{100 * r['tag_detected']:.0f} %")
    rows.append(f"{'render / fast (drone, platform)':34s} "
                f"{w['cameras']['render_over_fast_drone']:.1f}x, "
                f"{w['cameras']['render_over_fast_platform']:.1f}x")
    r = w["whole_world_fast_camera"]
    rows.append(f"{'whole world, fast cameras at 30 Hz':34s} real-time factor "
                f"{r['real_time_factor']:.2f} ({r['sim_seconds']:.0f} s simulated)")
    return rows


def _gap_row(label: str, r: dict) -> str:
    return (f"{label:36s} max T_f gap {r['max_t_f_gap_vs_ipopt_pct']:.2g} %, phi "
            f"{r['max_phi_gap_vs_ipopt_deg']:.2g} deg, violation {r['max_violation']:.1e}; "
            f"fall-backs {r['rti_fallbacks']} of {r.get('rti_replans', r.get('replans'))}")


def _planner_rows(results: dict) -> list[str]:
    rows = []
    p = results["planner"]
    for key in ("stage_one_cold", "stage_one_warm", "stage_one_warm_ipopt",
                "replan_warm_stage_one_and_two", "replan_warm_ipopt_stage_one_and_two",
                "naive_opti_build_and_solve", "naive_opti_solve_only"):
        r = p[key]
        rows.append(f"{key:36s} median {r['median_ms']:8.2f} ms   p99 {r['p99_ms']:8.2f} ms"
                    f"   (n={r['n']})")
    rows.append(f"{'speedup vs naive (cold/warm/replan)':36s} "
                f"{p['speedup_cold_vs_naive']:.1f}x / {p['speedup_warm_vs_naive']:.1f}x / "
                f"{p['speedup_replan_vs_naive']:.1f}x   max |dT_f| vs naive "
                f"{p['max_t_f_difference_vs_naive_s']:.2e} s")
    rows.append(_gap_row("RTI replans vs converged IPOPT", p))
    if "table1_replans" in results:
        r = results["table1_replans"]
        rows.append(f"{'Table I (fast) flown':36s} {r['landed']}/{r['rows']} landed; stage one "
                    f"warm median {r['stage_one_warm']['median_ms']:.2f} ms, p99 "
                    f"{r['stage_one_warm']['p99_ms']:.2f} ms")
        rows.append(_gap_row("Table I replans vs converged IPOPT", r))
        if r["fallback_reasons"]:
            rows.append(f"{'  fallbacks to IPOPT':36s} {r['fallback_reasons']}")
    q = results["primitives"]
    rows.append(f"{'primitives generated':34s} {q['generated_per_s']:12.3e} /s  "
                f"(batch {q['batch']})")
    rows.append(f"{'primitives generated + checked':34s} "
                f"{q['generated_and_checked_per_s']:12.3e} /s  verdicts {q['verdicts']}")
    return rows
