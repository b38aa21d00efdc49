"""What a replay shows: per plan, flown against replayed; the phase sequence each took; the
platform estimate against the simulator's truth (a simulation bag) or, in a field bag with
no truth, the replayed estimate against the flown one (said so). Plain dicts for --json,
text for the terminal, one row per --set value for a sweep over one bag."""
from __future__ import annotations

import math

import numpy as np

from coop_landing.replay.drone_replay import Replayed


def median(values) -> float | None:
    return float(np.median(values)) if len(values) else None


def _plan_dict(p) -> dict:
    return {"t0": p.t0, "sequence": p.sequence, "status": p.status,
            "phi_opt_deg": math.degrees(p.phi_opt), "t_f_s": p.t_f,
            "a_opt_m_s2": [float(c) for c in p.a_opt], "reason": p.reason}


def match_plans(flown, replayed: list, half_window_s: float) -> list[dict]:
    """Each flown plan beside the replayed plan nearest in start time (within half a replan
    period, the same status kind), then the replayed plans left over."""
    rows, used = [], set()
    for f in flown:
        best, gap = None, half_window_s
        for i, r in enumerate(replayed):
            if i in used or (r.status == "ok") != (f.status == "ok"):
                continue
            if abs(r.t0 - f.t0) <= gap:
                best, gap = i, abs(r.t0 - f.t0)
        row = {"t0": f.t0, "flown": _plan_dict(f), "replayed": None}
        if best is not None:
            used.add(best)
            r = replayed[best]
            row["replayed"] = _plan_dict(r)
            row["replayed"]["taken"] = r.taken
            row["delta_phi_deg"] = math.degrees(r.phi_opt - f.phi_opt)
            row["delta_t_f_pct"] = 100.0 * (r.t_f - f.t_f) / f.t_f if f.t_f > 0 else None
        rows.append(row)
    for i, r in enumerate(replayed):
        if i not in used:
            rows.append({"t0": r.t0, "flown": None,
                         "replayed": {**_plan_dict(r), "taken": r.taken}})
    rows.sort(key=lambda row: row["t0"])
    return rows


def truth_at(truth, t: np.ndarray) -> np.ndarray:
    """The deck centre at times t: the sample before, carried at its velocity."""
    tt, p, v = truth
    idx = np.clip(np.searchsorted(tt, t, side="right") - 1, 0, len(tt) - 1)
    return p[idx] + v[idx] * np.clip(t - tt[idx], 0.0, None)[:, None]


def _errors(estimates, reference) -> dict | None:
    if not estimates:
        return None
    t = np.array([e[0] for e in estimates])
    p = np.array([e[1] for e in estimates])
    err = np.linalg.norm(p - reference(t), axis=1)
    return {"samples": len(err), "median_m": float(np.median(err)),
            "max_m": float(np.max(err)), "at_end_m": float(err[-1]),
            "t": t.tolist(), "error_m": err.tolist()}


def _flown_at(flown):
    tf = np.array([e[0] for e in flown])
    pf = np.array([e[1] for e in flown])

    def at(t: np.ndarray) -> np.ndarray:
        idx = np.clip(np.searchsorted(tf, t + 1e-9, side="right") - 1, 0, len(tf) - 1)
        return pf[idx]
    return at


def compare(inputs, replayed: Replayed, replan_period_s: float,
            detections_from: str | None = None) -> dict:
    """detections_from: where the replay's z^b came from, when not the bag's best source
    (replay.launch plays recorded detections only)."""
    detections_from = detections_from or inputs.detections_from
    cannot = []
    after = [e for e in replayed.estimates if e[0] >= inputs.command_t]
    if inputs.has_truth:
        against = "truth (/sim/deck/state)"
        estimate = {"replayed": _errors(after, lambda t: truth_at(inputs.truth_deck, t)),
                    "flown": _errors([e for e in inputs.flown_estimates
                                      if e[0] >= inputs.command_t],
                                     lambda t: truth_at(inputs.truth_deck, t))}
    elif inputs.flown_estimates:
        against = "the flown estimate (/drone/platform_estimate): no truth in this bag"
        cannot.append("estimate against truth: the bag has no /sim/deck/state")
        estimate = {"replayed": _errors(after, _flown_at(inputs.flown_estimates)),
                    "flown": None}
    else:
        against = "nothing: the bag has neither truth nor the flown estimate"
        cannot.append("estimate error: no /sim/deck/state and no /drone/platform_estimate")
        estimate = {"replayed": None, "flown": None}
    if not inputs.flown_plans:
        cannot.append("flown vs replayed plans: the bag has no /drone/landing_plan")
    if not inputs.flown_phases:
        cannot.append("flown phases: the bag has no /drone/supervisor/status")
    if not replayed.phases:
        cannot.append("replayed phases: no sequencer was replayed")
    if detections_from == "none":
        cannot.append("the drone camera: no /drone/tag_detections and no images with "
                      "camera_info (the replay ran on the radio alone)")
    plans = match_plans(inputs.flown_plans, replayed.plans, 0.5 * replan_period_s)
    matched = [r for r in plans if r["flown"] is not None and r["replayed"] is not None
               and r["flown"]["status"] == "ok" and r["delta_t_f_pct"] is not None]
    dphi = [abs(r["delta_phi_deg"]) for r in matched]
    dtf = [abs(r["delta_t_f_pct"]) for r in matched]
    flown_names = [n for _, n, _ in inputs.flown_phases]
    replayed_names = [n for _, n, _ in replayed.phases]
    bag_s = inputs.end_t - inputs.start_t
    return {
        "bag": inputs.path,
        "inputs": {"detections_from": detections_from, "truth": inputs.has_truth,
                   "dropped_malformed": {**dict(inputs.dropped), **(
                       {"images": replayed.images_malformed}
                       if replayed.images_malformed else {})},
                   "detections_replayed": replayed.detections},
        "speed": {"bag_s": bag_s, "wall_s": replayed.wall_s, "setup_s": replayed.setup_s,
                  "times_real_time": bag_s / replayed.wall_s if replayed.wall_s > 0 else None},
        "plans": plans,
        "plan_match": {
            "flown_ok": sum(p.status == "ok" for p in inputs.flown_plans),
            "replayed_ok": sum(p.status == "ok" for p in replayed.plans),
            "matched": len(matched),
            "median_abs_delta_phi_deg": median(dphi), "max_abs_delta_phi_deg":
                max(dphi) if dphi else None,
            "median_abs_delta_t_f_pct": median(dtf), "max_abs_delta_t_f_pct":
                max(dtf) if dtf else None},
        "phases": {"flown": [list(p) for p in inputs.flown_phases],
                   "replayed": [list(p) for p in replayed.phases],
                   "same_sequence": flown_names == replayed_names
                   if flown_names and replayed_names else None,
                   "go_arounds_flown": flown_names.count("GO_AROUND"),
                   "go_arounds_replayed": replayed_names.count("GO_AROUND")},
        "estimate": {"against": against, **estimate},
        "cannot_compare": cannot,
    }


def _f(x, fmt: str = "7.2f") -> str:
    return "-" if x is None else format(x, fmt)


def headline(report: dict) -> str:
    """The report's first line: the bag, where z^b came from, the speed."""
    s = report["speed"]
    speed = "" if not s["wall_s"] else (
        f"; {s['bag_s']:.1f} s of bag in {s['wall_s']:.2f} s "
        f"({_f(s['times_real_time'], '.1f')}x real time; set-up before it {s['setup_s']:.2f} s)")
    return f"replay of {report['bag']}: z^b from {report['inputs']['detections_from']}{speed}"


def format_report(report: dict, command_t: float) -> str:
    lines = [headline(report)]
    dropped = report["inputs"]["dropped_malformed"]
    if dropped:
        lines.append("malformed messages dropped: " + ", ".join(
            f"{k} {v}" for k, v in sorted(dropped.items())))
    lines.append("plans (t from the landing command; phi_opt deg, T_f s, a_opt m/s^2 x z):")
    lines.append(f"  {'t':>6s}  {'flown':^34s}  {'replayed':^34s}  {'d phi':>6s} {'d T_f':>7s}")

    def cell(p) -> str:
        if p is None:
            return f"{'-':^34s}"
        a = p["a_opt_m_s2"]
        return (f"{p['status'][:6]:6s} {p['phi_opt_deg']:6.2f} {p['t_f_s']:6.3f} "
                f"{a[0]:6.2f} {a[2]:6.2f}")
    for row in report["plans"]:
        dphi, dtf = row.get("delta_phi_deg"), row.get("delta_t_f_pct")
        lines.append(f"  {row['t0'] - command_t:6.2f}  {cell(row['flown'])}  "
                     f"{cell(row['replayed'])}  {_f(dphi, '6.2f'):>6s} "
                     f"{_f(dtf, '6.2f') + '%' if dtf is not None else '-':>7s}"
                     + ("" if row["replayed"] is None or row["replayed"]["taken"]
                        else "  (not taken)"))
    m = report["plan_match"]
    lines.append(f"matched {m['matched']} of {m['flown_ok']} flown plans "
                 f"({m['replayed_ok']} replayed): median |d phi_opt| "
                 f"{_f(m['median_abs_delta_phi_deg'], '.3f')} deg (max "
                 f"{_f(m['max_abs_delta_phi_deg'], '.3f')}), median |d T_f| "
                 f"{_f(m['median_abs_delta_t_f_pct'], '.3f')} % (max "
                 f"{_f(m['max_abs_delta_t_f_pct'], '.3f')})")
    ph = report["phases"]
    for name in ("flown", "replayed"):
        lines.append(f"phases {name}:" if ph[name] else f"phases {name}: none")
        for t, phase, reason in ph[name]:
            lines.append(f"  {t - command_t:6.2f} s {phase:<10s} {reason}")
    if ph["same_sequence"] is not None:
        lines.append("same phase sequence" if ph["same_sequence"] else
                     f"the phase sequence differs (go-arounds flown {ph['go_arounds_flown']}, "
                     f"replayed {ph['go_arounds_replayed']})")
    e = report["estimate"]
    lines.append(f"platform estimate against {e['against']}:")
    for name in ("flown", "replayed"):
        if e.get(name):
            x = e[name]
            lines.append(f"  {name:8s} median {x['median_m']:.3f} m, max {x['max_m']:.3f} m, "
                         f"at the end {x['at_end_m']:.3f} m ({x['samples']} estimates)")
    for c in report["cannot_compare"]:
        lines.append(f"cannot compare: {c}")
    return "\n".join(lines)


def sweep_row(setting: dict, report: dict) -> dict:
    """One row of a sweep over one bag: what the setting changed."""
    m, e, ph = report["plan_match"], report["estimate"]["replayed"], report["phases"]
    return {**setting, "plans_ok": m["replayed_ok"], "matched": m["matched"],
            "median_abs_delta_phi_deg": m["median_abs_delta_phi_deg"],
            "median_abs_delta_t_f_pct": m["median_abs_delta_t_f_pct"],
            "phases": [p[1] for p in ph["replayed"]],
            "same_sequence": ph["same_sequence"],
            "estimate_median_m": e["median_m"] if e else None,
            "estimate_max_m": e["max_m"] if e else None,
            "estimate_at_end_m": e["at_end_m"] if e else None}


def format_sweep(rows: list[dict], keys: list[str], against: str) -> str:
    head = "  ".join(f"{k:>24s}" for k in keys)
    lines = [f"{head}  plans  d phi med  d T_f med  est. med   max    end  phases "
             f"(estimate error against {against})"]
    for r in rows:
        lines.append("  ".join(f"{str(r[k]):>24s}" for k in keys)
                     + f"  {r['plans_ok']:5d}  {_f(r['median_abs_delta_phi_deg'], '9.3f')}"
                     f"  {_f(r['median_abs_delta_t_f_pct'], '8.3f')}%"
                     f"  {_f(r['estimate_median_m'], '7.3f')} {_f(r['estimate_max_m'], '6.3f')}"
                     f" {_f(r['estimate_at_end_m'], '6.3f')}  {' '.join(r['phases'])}")
    return "\n".join(lines)
