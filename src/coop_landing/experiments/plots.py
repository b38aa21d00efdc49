"""The paper's figures as PNG from run traces (matplotlib, headless Agg backend).

fig4a: the cooperative landing's trajectory at each speed of Table I (relative to the deck).
fig5: the methods side by side at one speed (height above the deck and distance behind it).
fig6: one landing: trajectory, drone pitch against deck pitch and phi_opt, alignment error.
eq24: the deck's visual servo on and off (experiments/servo_ablation.py): by range to the
deck, the viewing angle, the detection rate of in-view frames and the pose error, per case.
Trace keys (runner): t [s], p [m] (drone), deck_p [m], quad_pitch, deck_pitch, phi_opt [rad].
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _relative(trace: dict) -> tuple[np.ndarray, np.ndarray]:
    p, d = np.asarray(trace["p"]), np.asarray(trace["deck_p"])
    rel = p - d
    return rel[:, 0], rel[:, 2]


def fig4a(runs: list[tuple[str, dict]], path: Path) -> Path:
    """runs: (label, trace) per speed."""
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, trace in runs:
        if trace.get("t"):
            x, z = _relative(trace)
            ax.plot(x, z, label=label)
    ax.plot([-0.29, 0.29], [0, 0], "k", lw=4, label="deck")
    ax.set_xlabel("x relative to the deck centre [m]")
    ax.set_ylabel("z above the deck surface [m]")
    ax.set_title("Cooperative landing trajectories (Fig. 4a)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def fig5(runs: list[tuple[str, dict]], path: Path) -> Path:
    """runs: (method label, trace) at one speed."""
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for label, trace in runs:
        if trace.get("t"):
            x, z = _relative(trace)
            t = np.asarray(trace["t"])
            a1.plot(t, z, label=label)
            a2.plot(t, x, label=label)
    a1.set_ylabel("height above the deck [m]")
    a2.set_ylabel("x relative to the deck [m]")
    a2.set_xlabel("time since the landing command [s]")
    a1.set_title("Methods at the same platform speed (Fig. 5)")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8)
    return _save(fig, path)


def fig6(trace: dict, path: Path, title: str = "") -> Path:
    t = np.asarray(trace["t"])
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 8))
    x, z = _relative(trace)
    a1.plot(x, z)
    a1.plot([-0.29, 0.29], [0, 0], "k", lw=4)
    a1.set_xlabel("x relative to the deck [m]")
    a1.set_ylabel("z above the deck [m]")
    a1.set_title(title or "Landing (Fig. 6)")
    deg = np.degrees
    a2.plot(t, deg(trace["quad_pitch"]), label="drone pitch")
    a2.plot(t, deg(trace["deck_pitch"]), label="deck pitch")
    a2.plot(t, deg(trace["phi_opt"]), "--", label="phi_opt (plan, Eq. 2)")
    a2.set_ylabel("pitch, FLU [deg]")
    a2.legend(fontsize=8)
    error = np.abs(deg(np.asarray(trace["quad_pitch"]) - np.asarray(trace["deck_pitch"])))
    a3.plot(t, error)
    a3.set_ylabel("|drone - deck| [deg]")
    a3.set_xlabel("time since the landing command [s]")
    a3.set_ylim(0.0, max(1.0, min(float(error.max()), 40.0)) * 1.05)
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
    return _save(fig, path)


def replay(reports: list[dict], command_t: float, path: Path, title: str = "") -> Path:
    """coop-landing replay: the platform estimate's error over time, flown and replayed
    (one replayed line per --set setting), and phi_opt and T_f per plan."""
    fig, (a1, a2, a3) = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    first = reports[0]
    against = first["estimate"]["against"]
    flown = first["estimate"].get("flown")
    if flown:
        a1.plot(np.asarray(flown["t"]) - command_t, flown["error_m"], "k", label="flown")
    flown_plans = [r["flown"] for r in first["plans"] if r["flown"] and
                   r["flown"]["status"] == "ok"]
    if flown_plans:
        t = [p["t0"] - command_t for p in flown_plans]
        a2.plot(t, [p["phi_opt_deg"] for p in flown_plans], "ko-", label="flown")
        a3.plot(t, [p["t_f_s"] for p in flown_plans], "ko-", label="flown")
    for report in reports:
        name = ", ".join(f"{k}={v}" for k, v in report["set"].items()) or "replayed"
        est = report["estimate"].get("replayed")
        if est:
            a1.plot(np.asarray(est["t"]) - command_t, est["error_m"], label=name)
        plans = [r["replayed"] for r in report["plans"] if r["replayed"] and
                 r["replayed"]["status"] == "ok"]
        if plans:
            t = [p["t0"] - command_t for p in plans]
            a2.plot(t, [p["phi_opt_deg"] for p in plans], ".--", label=name)
            a3.plot(t, [p["t_f_s"] for p in plans], ".--", label=name)
    a1.set_ylabel("estimate error [m]")
    a1.set_title((title + ": " if title else "") + f"against {against.split(':')[0]}",
                 fontsize=9)
    a2.set_ylabel("phi_opt [deg]")
    a3.set_ylabel("T_f [s]")
    a3.set_xlabel("time since the landing command [s]")
    for a in (a1, a2, a3):
        a.grid(True, alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    return _save(fig, path)


def eq24(cases: list[tuple[str, dict, dict]], path: Path) -> Path:
    """cases: (label, binned with the servo on, binned with it off) (servo_ablation.binned)."""
    fig, axes = plt.subplots(3, len(cases), figsize=(4.2 * len(cases), 8.0), sharex=True,
                             squeeze=False)
    rows = (("view_deg", "viewing angle [deg]"), ("rate", "detection rate (in view)"),
            ("error_m", "median pose error [m]"))
    for col, (label, on, off) in enumerate(cases):
        for row, (key, name) in enumerate(rows):
            a = axes[row][col]
            a.plot(on["range_m"], on[key], "o-", label="Eq. 24 servo on")
            a.plot(off["range_m"], off[key], "s--", label="servo off (level deck)")
            if key == "error_m":
                a.set_yscale("log")
            if key == "rate":
                a.set_ylim(-0.05, 1.05)
            if col == 0:
                a.set_ylabel(name)
            if row == 0:
                a.set_title(label, fontsize=9)
            if row == 2:
                a.set_xlabel("range drone camera - deck [m]")
            a.grid(True, alpha=0.3)
    axes[0][0].legend(fontsize=7)
    fig.suptitle("The deck's visual servo (Eq. 24): what the drone camera sees on the approach")
    return _save(fig, path)


def _save(fig, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

