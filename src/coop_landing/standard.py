"""The touchdown standard (DESIGN.md, config/touchdown.yaml): one judgement of a first
contact for every tool that says "success" (the simulator's touchdown monitor that scores
simulate, table, faults, montecarlo, sweep and the rostests; evaluate on a recorded bag).

At the first contact of the gear with the deck (the state just before it), all of:

    normal speed      <= max_normal_speed_m_s      (relative, along the deck normal)
    tangential speed  <= max_tangential_speed_m_s  (relative, in the deck plane)
    pitch mismatch    <= max_pitch_mismatch_rad    (drone vs deck, in the plane of travel)
    footprint margin  >= min_footprint_margin_m    (the whole gear outline on the deck)

The footprint margin is the distance from the gear outline's corner nearest a deck edge to
that edge, in the deck plane (negative: the gear overhangs it): the outline is the
rectangle `gear_footprint_m` (length along body x, width along body y) at `gear_height_m`
below the body's reference point, turned with the body. What happens after the contact
(dwell, slide, bounce, tilt) is the monitor's to watch (sim/touchdown.py) with the same
config. Pure: numpy only.
"""
from __future__ import annotations

import math

import numpy as np

from coop_landing.config import TouchdownConfig


def gear_corners(p: np.ndarray, R: np.ndarray, gear_height_m: float,
                 footprint_m) -> np.ndarray:
    """(4, 3) the gear outline's corners in the world: the rectangle `footprint_m` (length
    along body x, width along body y) gear_height_m below the body's reference point."""
    R = np.asarray(R, float)
    foot = np.asarray(p, float) - gear_height_m * R[:, 2]
    length, width = float(footprint_m[0]), float(footprint_m[1])
    return np.array([foot + R @ np.array([sx * length, sy * width, 0.0])
                     for sx in (-0.5, 0.5) for sy in (-0.5, 0.5)])


def footprint_margin(p: np.ndarray, R: np.ndarray, gear_height_m: float,
                     footprint_m, deck_centre: np.ndarray, deck_R: np.ndarray,
                     deck_size_m: float) -> float:
    """[m] the gear outline's least distance inside the deck's square (negative: over the
    edge). p, R: the body's position and attitude (world); deck_R's columns: the deck's
    x, y axes and normal."""
    rel = gear_corners(p, R, gear_height_m, footprint_m) - np.asarray(deck_centre, float)
    in_plane = rel @ np.asarray(deck_R, float)[:, :2]
    return float(0.5 * deck_size_m - np.max(np.abs(in_plane)))


def violations(standard: TouchdownConfig, normal_speed: float, tangential_speed: float,
               pitch_error_rad: float, footprint_margin_m: float) -> list[str]:
    """What a first contact broke of the standard, one phrase each (empty: within it). A
    figure that is not finite breaks its bound."""
    out = []

    def over(value: float, bound: float, text: str) -> None:
        if not value <= bound:
            out.append(text)

    over(normal_speed, standard.max_normal_speed_m_s,
         f"normal speed {normal_speed:.2f} m/s > {standard.max_normal_speed_m_s:.2f}")
    over(tangential_speed, standard.max_tangential_speed_m_s,
         f"tangential speed {tangential_speed:.2f} m/s > "
         f"{standard.max_tangential_speed_m_s:.2f}")
    over(pitch_error_rad, standard.max_pitch_mismatch_rad,
         f"pitch mismatch {math.degrees(pitch_error_rad):.2f} deg > "
         f"{math.degrees(standard.max_pitch_mismatch_rad):.2f}")
    over(-footprint_margin_m, -standard.min_footprint_margin_m,
         f"gear {max(0.0, -footprint_margin_m) * 100:.0f} cm over the deck's edge"
         if footprint_margin_m < 0 else
         f"gear {footprint_margin_m * 100:.1f} cm inside the deck's edge < "
         f"{standard.min_footprint_margin_m * 100:.1f}")
    return out
