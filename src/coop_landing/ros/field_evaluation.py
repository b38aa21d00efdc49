"""A field bag's touchdown scored without ground truth (`coop-landing evaluate` on a bag
with no /sim topics): the drone from its own odometry (the FC's estimator), the deck from
the drone's platform estimate (the EKF's position and velocity, the radio's deck pitch and
heading), both as recorded. The contact is found as in bag_evaluation.py (the gear near the
deck and the normal velocity jumping, the impact), else the supervisor's motor cut; the
figures are those of the step before it. They are the drone's own account: an estimate
off by a few centimetres moves the offset and the height by as much."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from coop_landing.estimation.estimate import deck_normal
from coop_landing.msg import SupervisorStatus
from coop_landing.ros.bag_evaluation import IMPULSE_M_S, NEAR_M, BagError, messages
from coop_landing.ros.convert import MessageError, estimate_from_msg, odometry_from_msg
from coop_landing.sim.touchdown import plane_pitch

SOURCE = ("the drone's odometry and its platform estimate (no ground truth in this bag: "
          "the figures are the drone's own account)")
# [m] where the estimate puts the gear this close to the deck at the motor cut, and no
# impact was seen in the odometry: the cut is taken as the contact.
CUT_NEAR_M = 0.1


def field_touchdown_figures(path: str, gear_height_m: float) -> dict | None:
    """The touchdown figures from the drone's own estimates, or None (no contact seen)."""
    od, est, commands, cuts = [], [], [], []
    valid = 0
    for topic, msg in messages(Path(path), [
            "/drone/mavros/odometry", "/drone/platform_estimate", "/drone/landing_command",
            "/drone/supervisor/status"]):
        try:
            if topic == "/drone/mavros/odometry":
                od.append(odometry_from_msg(msg))
            elif topic == "/drone/platform_estimate":
                e = estimate_from_msg(msg)
                if e is not None:
                    est.append(e)
                valid += e is not None
            elif topic == "/drone/landing_command":
                commands.append(msg.stamp.to_sec())
            elif topic == "/drone/supervisor/status" and \
                    msg.phase == SupervisorStatus.TOUCHDOWN:
                cuts.append(msg.header.stamp.to_sec())
        except MessageError:
            continue
    if not commands:
        raise BagError(f"{path}: no /drone/landing_command: not a recorded landing")
    command = commands[-1]                # the bag's last landing, as bag_evaluation
    cut = next((c for c in cuts if c >= command), None)
    if len(od) < 10:
        raise BagError(f"{path}: {len(od)} /drone/mavros/odometry messages: record with "
                       "field.launch record:=true")
    if len(est) < 10:
        raise BagError(f"{path}: {len(est)} valid /drone/platform_estimate messages: "
                       + ("the estimator never started" if od and not valid else
                          "record with field.launch record:=true"))
    est.sort(key=lambda e: e.t)
    t = np.array([o.t for o in od])
    keep = t >= command
    t, od = t[keep], [o for o, k in zip(od, keep, strict=True) if k]
    et = np.array([e.t for e in est])
    j = np.searchsorted(et, t, side="right") - 1
    if np.all(j < 0):
        return None
    valid = j >= 0
    t, od, j = t[valid], [o for o, v in zip(od, valid, strict=True) if v], j[valid]
    pick = [est[i] for i in j]
    p = np.array([o.p for o in od])
    v = np.array([o.v for o in od])
    deck_p = np.array([e.p + e.v * (ti - e.t) for e, ti in zip(pick, t, strict=True)])
    deck_v = np.array([e.v for e in pick])
    normals = np.array([deck_normal(e.deck_pitch, e.heading) for e in pick])
    rel = p - deck_p
    height = np.einsum("ij,ij->i", rel, normals) - gear_height_m
    v_n_all = np.einsum("ij,ij->i", v - deck_v, normals)
    jump = np.diff(v_n_all, prepend=v_n_all[0])
    touching = np.nonzero((height < NEAR_M) & (jump > IMPULSE_M_S))[0]
    how = "the gear's impact in the odometry"
    if touching.size:
        k = int(touching[0])
    elif cut is not None and np.any(t >= cut):
        k = int(np.argmax(t >= cut))
        if height[k] > CUT_NEAR_M:
            return None
        how = "the supervisor's motor cut (no impact seen in the odometry)"
    else:
        return None
    i = max(k - 1, 0)
    n = normals[i]
    v_rel = v[i] - deck_v[i]
    v_n = float(v_rel @ n)
    in_plane = rel[i] - float(rel[i] @ n) * n
    heading = pick[i].heading
    quad_pitch = plane_pitch(od[i].R[:, 2], heading)
    deck_pitch = plane_pitch(n, heading)
    return {"landing_time_s": float(t[k] - command), "contact_from": how,
            "contact_window_s": [float(t[i] - command), float(t[k] - command)],
            "quad_pitch_deg": math.degrees(quad_pitch),
            "deck_pitch_deg": math.degrees(deck_pitch),
            "pitch_error_deg": math.degrees(abs(quad_pitch - deck_pitch)),
            "touchdown_normal_speed_mps": -v_n,
            "touchdown_tangential_speed_mps": float(np.linalg.norm(v_rel - v_n * n)),
            "touchdown_offset_m": float(np.linalg.norm(in_plane))}
