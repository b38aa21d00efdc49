"""A recorded landing (sim.launch record:=true) read back from its bag, and its touchdown
figures computed again from the ground-truth trajectories (the quadrotor at every physics
step): the contact is the first step near the deck where the normal velocity jumps (the
contact impulse), and the figures are those of TouchdownMonitor (pitch alignment error,
normal and tangential speed, offset, the gear's margin inside the deck) at the step before
it, judged by the touchdown standard's first-contact bounds (standard.py). Used by
`coop-landing evaluate` and the record/replay rostest."""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from coop_landing.config import QuadrotorConfig, TouchdownConfig
from coop_landing.link.frames import rot_zyx
from coop_landing.ros.convert import MessageError, deck_state_from_msg, odometry_from_msg
from coop_landing.sim.touchdown import plane_pitch
from coop_landing.standard import footprint_margin, violations

NEAR_M = 0.02                # the gear this close to the deck (CoM height measure) and
IMPULSE_M_S = 0.1            # its normal velocity jumping by this in one physics step: contact


class BagError(ValueError):
    """The bag cannot be evaluated; the text says why (missing topic, no landing...)."""


@dataclass
class RecordedLanding:
    command_t: float
    t: np.ndarray            # (N,) truth sample times [s]
    p: np.ndarray            # (N, 3) quadrotor position
    v: np.ndarray            # (N, 3)
    R: np.ndarray            # (N, 3, 3)
    deck_p: np.ndarray       # (N, 3) deck centre, sampled at the quadrotor's times
    deck_v: np.ndarray       # (N, 3) platform velocity
    deck_pitch: np.ndarray   # (N,)
    deck_heading: np.ndarray
    deck_roll: np.ndarray
    plan_t: np.ndarray       # plan arrival times and their phi_opt (deck target) [rad]
    plan_phi: np.ndarray
    report: object | None    # the TouchdownReport recorded, if any


TRUTH_TOPICS = ("/sim/quad/odometry", "/sim/deck/state")


def _open(path: Path):
    import rosbag

    if not path.is_file():
        raise BagError(f"{path}: no such bag file")
    try:
        return rosbag.Bag(str(path))
    except Exception as exc:      # rosbag raises its own ROSBagException family
        raise BagError(f"{path}: not a readable bag ({exc})") from None


TYPES = {"/sim/quad/odometry": "nav_msgs/Odometry", "/sim/deck/state": "coop_landing/DeckState",
         "/drone/landing_plan": "coop_landing/LandingPlan",
         "/sim/touchdown": "coop_landing/TouchdownReport",
         "/drone/landing_command": "std_msgs/Header",
         "/drone/mavros/odometry": "nav_msgs/Odometry",
         "/drone/platform_estimate": "coop_landing/PlatformEstimate",
         "/drone/supervisor/status": "coop_landing/SupervisorStatus"}


def has_truth(path: Path | str) -> bool:
    """Whether the bag holds the simulator's truth (else: a field bag); a bag with only part
    of it is refused, naming what is missing."""
    with _open(Path(path)) as bag:
        topics = bag.get_type_and_topic_info().topics
    present = [t for t in TRUTH_TOPICS if t in topics]
    if present and len(present) < len(TRUTH_TOPICS):
        missing = [t for t in TRUTH_TOPICS if t not in topics]
        raise BagError(f"{path}: {', '.join(present)} without {', '.join(missing)}: "
                       "part of the simulator's truth")
    return bool(present)


def messages(path: Path, topics: list[str]):
    """(topic, message) of `topics` in the bag's order; a topic of another type than
    expected or a bag that cannot be read to the end is a BagError."""
    with _open(path) as bag:
        info = bag.get_type_and_topic_info().topics
        for t in topics:
            if t in info and info[t].msg_type != TYPES[t]:
                raise BagError(f"{path}: {t} holds {info[t].msg_type}, not {TYPES[t]}")
        try:
            for topic, msg, _ in bag.read_messages(topics=topics):
                yield topic, msg
        except Exception as exc:      # a corrupt chunk or message: rosbag's or genpy's own
            raise BagError(f"{path}: cannot be read to the end ({type(exc).__name__}: "
                           f"{exc})") from None


def read_bag(path: Path | str) -> RecordedLanding:
    """The truth of a recorded landing; its landing command the bag's last one."""
    path = Path(path)
    quad, deck, plans, report, command = [], [], [], None, None
    for topic, msg in messages(path, [
            "/sim/quad/odometry", "/sim/deck/state", "/drone/landing_plan",
            "/sim/touchdown", "/drone/landing_command"]):
        try:
            if topic == "/sim/quad/odometry":
                quad.append(odometry_from_msg(msg))
            elif topic == "/sim/deck/state":
                deck.append(deck_state_from_msg(msg))
            elif topic == "/drone/landing_plan" and msg.status in (0, 4):
                plans.append((msg.header.stamp.to_sec(), msg.phi_opt))
            elif topic == "/sim/touchdown":
                report = msg
            elif topic == "/drone/landing_command":
                command = msg.stamp.to_sec()
        except MessageError:
            continue
    if command is None:
        raise BagError(f"{path}: no /drone/landing_command: not a recorded landing")
    if len(quad) < 10 or len(deck) < 10:
        raise BagError(f"{path}: {len(quad)} /sim/quad/odometry and {len(deck)} "
                       "/sim/deck/state messages: record with sim.launch record:=true")
    t = np.array([q.t for q in quad])
    dt = np.array([d["t"] for d in deck])
    # The deck (100 Hz) at the quadrotor's sample times (every physics step): its centre
    # carried from the sample before at the platform's velocity, its angles held.
    idx = np.clip(np.searchsorted(dt, t, side="right") - 1, 0, len(deck) - 1)
    pick = [deck[i] for i in idx]
    ahead = (t - dt[idx])[:, None]
    centre = np.array([d["p"] for d in pick]) + np.array([d["v"] for d in pick]) * ahead
    return RecordedLanding(
        command, t, np.array([q.p for q in quad]), np.array([q.v for q in quad]),
        np.array([q.R for q in quad]), centre,
        np.array([d["v"] for d in pick]), np.array([d["pitch"] for d in pick]),
        np.array([d["heading"] for d in pick]), np.array([d["roll"] for d in pick]),
        np.array([p[0] for p in plans]), np.array([p[1] for p in plans]), report)


def contact_signals(p, v, deck_p, deck_v, normals, gear_height_m: float):
    """Per sample: (the gear's height above the deck along its normal, the normal velocity's
    jump since the sample before). Arrays (N, 3); the deck sampled at the drone's times."""
    height = np.einsum("ij,ij->i", p - deck_p, normals) - gear_height_m
    v_n = np.einsum("ij,ij->i", v - deck_v, normals)
    return height, np.diff(v_n, prepend=v_n[0])


def first_impact(height: np.ndarray, jump: np.ndarray, after: np.ndarray) -> int | None:
    """The first sample (where `after`) with the gear near the deck and the normal velocity
    jumping: the contact impulse."""
    touching = np.nonzero(after & (height < NEAR_M) & (jump > IMPULSE_M_S))[0]
    return int(touching[0]) if touching.size else None


def figures_at(k: int, command_t: float, t, p, v, R, deck_p, deck_v, deck_R, headings,
               quad: QuadrotorConfig, deck_size_m: float) -> dict:
    """The touchdown figures of TouchdownMonitor for a contact at sample k, taken at the
    sample before it (the recorder drops samples under load: the contact lies between).
    deck_R: (N, 3, 3) the deck's attitude (its normal the third column)."""
    i = max(k - 1, 0)
    n = deck_R[i][:, 2]
    rel = p[i] - deck_p[i]
    v_rel = v[i] - deck_v[i]
    v_n = float(v_rel @ n)
    in_plane = rel - float(rel @ n) * n
    quad_pitch = plane_pitch(R[i][:, 2], float(headings[i]))
    deck_pitch = plane_pitch(n, float(headings[i]))
    return {"landing_time_s": float(t[k] - command_t),
            "contact_window_s": [float(t[i] - command_t), float(t[k] - command_t)],
            "quad_pitch_deg": math.degrees(quad_pitch),
            "deck_pitch_deg": math.degrees(deck_pitch),
            "pitch_error_deg": math.degrees(abs(quad_pitch - deck_pitch)),
            "touchdown_normal_speed_mps": -v_n,
            "touchdown_tangential_speed_mps": float(np.linalg.norm(v_rel - v_n * n)),
            "touchdown_offset_m": float(np.linalg.norm(in_plane)),
            "footprint_margin_m": footprint_margin(p[i], R[i], quad.gear_height_m,
                                                   quad.gear_footprint_m, deck_p[i],
                                                   deck_R[i], deck_size_m)}


def judged(figures: dict | None, standard: TouchdownConfig) -> dict | None:
    """The figures with the standard's first-contact judgement added: `within_standard`
    and the `violations` (standard.py); None stays None."""
    if figures is None:
        return None
    broken = violations(standard, figures["touchdown_normal_speed_mps"],
                        figures["touchdown_tangential_speed_mps"],
                        math.radians(figures["pitch_error_deg"]),
                        figures["footprint_margin_m"])
    return {**figures, "within_standard": not broken, "violations": broken}


def deck_attitudes(pitch, heading, roll=None) -> np.ndarray:
    """(N, 3, 3) the deck's attitude from its pitch, heading and roll samples (the roll
    joint on the pitch joint: Rz(heading) Ry(pitch) Rx(roll); no roll given: level)."""
    roll = np.zeros(len(pitch)) if roll is None else roll
    return np.array([rot_zyx(r, a, h) for a, h, r in zip(pitch, heading, roll, strict=True)])


def touchdown_figures(rec: RecordedLanding, quad: QuadrotorConfig,
                      deck_size_m: float) -> dict | None:
    """The figures at the first deck contact found in the trajectories, or None."""
    deck_R = deck_attitudes(rec.deck_pitch, rec.deck_heading, rec.deck_roll)
    height, jump = contact_signals(rec.p, rec.v, rec.deck_p, rec.deck_v, deck_R[:, :, 2],
                                   quad.gear_height_m)
    k = first_impact(height, jump, rec.t >= rec.command_t)
    if k is None:
        return None
    return figures_at(k, rec.command_t, rec.t, rec.p, rec.v, rec.R, rec.deck_p, rec.deck_v,
                      deck_R, rec.deck_heading, quad, deck_size_m)


def recorded_figures(rec: RecordedLanding) -> dict | None:
    """The figures the world's contact monitor published (TouchdownReport), if recorded."""
    r = rec.report
    if r is None:
        return None
    out = {"outcome": r.outcome_name, "success": bool(r.success), "reason": r.reason}
    if r.outcome_name != "timeout" and r.landing_time > 0.0:
        out.update(landing_time_s=r.landing_time, quad_pitch_deg=math.degrees(r.quad_pitch),
                   deck_pitch_deg=math.degrees(r.deck_pitch),
                   pitch_error_deg=math.degrees(r.pitch_error),
                   touchdown_normal_speed_mps=r.normal_speed,
                   touchdown_tangential_speed_mps=r.tangential_speed,
                   touchdown_offset_m=r.offset)
    return out


def trace(rec: RecordedLanding) -> dict:
    """The Fig. 6 trace (experiments.plots.fig6) from the landing command on."""
    keep = rec.t >= rec.command_t
    phi = np.zeros(int(keep.sum()))
    if rec.plan_t.size:
        j = np.searchsorted(rec.plan_t, rec.t[keep], side="right") - 1
        phi = np.where(j >= 0, rec.plan_phi[np.clip(j, 0, None)], 0.0)
    return {"t": (rec.t[keep] - rec.command_t).tolist(), "p": rec.p[keep].tolist(),
            "deck_p": rec.deck_p[keep].tolist(), "deck_pitch": rec.deck_pitch[keep].tolist(),
            "quad_pitch": [math.atan2(R[0, 2], R[2, 2]) for R in rec.R[keep]],
            "phi_opt": phi.tolist()}
