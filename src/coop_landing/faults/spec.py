"""Fault injection: `NAME[=VALUE]` specs, parsed and checked (the in-process runner, the
ROS graph's `faults` parameter, `coop-landing faults` and Monte Carlo).

Each fault names what it breaks and takes at most one value (seconds, metres, a fraction
or a factor, or a time window T0:T1 in seconds after the landing command). The hosts
consult a `FaultSet` at the point where the fault acts (deck actuator: faults/actuation.py,
detections: faults/detection.py, radio, MAVLink setpoints, odometry, world). What the
stack is expected to do about each one is in docs/FAULTS.md; `EXPECTED` below is that
table in code, for `coop-landing faults`.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

from coop_landing.config import Config, SimConfig


class FaultError(ValueError):
    """A malformed fault spec; the message names the fault and what is wrong."""


@dataclass(frozen=True)
class FaultKind:
    name: str
    value: str            # "none", "seconds", "metres", "fraction", "factor", "window", "m/s"
    lo: float = 0.0
    hi: float = math.inf
    default: str | None = None   # the catalogue's value
    help: str = ""


KINDS = {k.name: k for k in [
    FaultKind("deck_delay", "seconds", 0.0, 30.0, "1.5",
              "deck actuation held back this long after the landing command (Experiment 3)"),
    FaultKind("deck_stuck", "none", help="the deck never moves"),
    FaultKind("deck_slow", "factor", 0.05, 1.0, "0.3", "deck rate limit scaled by this"),
    FaultKind("tag_occluded", "window", 0.0, 600.0, "0.5:3",
              "no detections of either tag in this window [s after the command]"),
    FaultKind("tag_flip", "none", help="every other drone-camera detection takes the other "
              "pose of the planar ambiguity (tag normal mirrored about the line of sight)"),
    FaultKind("tag_jump", "metres", 0.0, 50.0, "2.0",
              "one drone-camera detection a second displaced this far"),
    FaultKind("radio_loss", "fraction", 0.0, 1.0, "0.5", "radio frames lost with this chance"),
    FaultKind("radio_latency", "seconds", 0.0, 5.0, "0.5", "radio latency"),
    FaultKind("radio_dead", "seconds", 0.0, 600.0, "1.0", "no radio from this time on"),
    FaultKind("mavlink_stall", "seconds", 0.0, 600.0, "1.0",
              "no setpoints reach the flight controller from this time on"),
    FaultKind("odom_jump", "metres", 0.0, 100.0, "1.0",
              "the odometry position jumps this far at 1.5 s"),
    FaultKind("gust", "m/s", 0.0, 20.0, "2.0", "wind gust standard deviation"),
    FaultKind("mass_error", "factor", 0.5, 2.0, "1.2", "true mass / the mass the stack assumes"),
    FaultKind("camera_noise", "grey levels", 0.0, 100.0, "15", "pixel noise of both cameras"),
    FaultKind("window", "seconds", 0.1, 600.0, "2.0",
              "the landing lane ends this long after the command (platform at speed)"),
]}


@dataclass(frozen=True)
class Fault:
    name: str
    value: float | tuple[float, float] | None = None

    @property
    def spec(self) -> str:
        if self.value is None:
            return self.name
        if isinstance(self.value, tuple):
            return f"{self.name}={self.value[0]:g}:{self.value[1]:g}"
        return f"{self.name}={self.value:g}"


def parse_fault(text: str) -> Fault:
    name, eq, raw = text.partition("=")
    name = name.strip()
    kind = KINDS.get(name)
    if kind is None:
        raise FaultError(f"unknown fault {name!r} (known: {', '.join(KINDS)})")
    if kind.value == "none":
        if eq:
            raise FaultError(f"fault {name} takes no value, got {raw!r}")
        return Fault(name)
    if not eq:
        raise FaultError(f"fault {name} needs a value ({kind.value}), e.g. "
                         f"{name}={kind.default}")
    if kind.value == "window":
        parts = raw.split(":")
        try:
            t0, t1 = (float(p) for p in parts)
        except ValueError:
            raise FaultError(f"fault {name}: expected T0:T1 in seconds, got {raw!r}") from None
        if not (math.isfinite(t0) and math.isfinite(t1) and kind.lo <= t0 < t1 <= kind.hi):
            raise FaultError(f"fault {name}: need {kind.lo:g} <= T0 < T1 <= {kind.hi:g} s, "
                             f"got {raw!r}")
        return Fault(name, (t0, t1))
    try:
        value = float(raw)
    except ValueError:
        raise FaultError(f"fault {name}: expected a number ({kind.value}), got {raw!r}") from None
    if not (math.isfinite(value) and kind.lo <= value <= kind.hi):
        raise FaultError(f"fault {name}: {raw} is outside [{kind.lo:g}, {kind.hi:g}] "
                         f"{kind.value}")
    return Fault(name, value)


@dataclass(frozen=True)
class FaultSet:
    faults: tuple[Fault, ...] = field(default_factory=tuple)

    @classmethod
    def parse(cls, specs) -> FaultSet:
        out = [parse_fault(s) for s in specs or ()]
        names = [f.name for f in out]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise FaultError(f"fault given twice: {', '.join(dup)}")
        return cls(tuple(out))

    def get(self, name: str):
        """The fault's value (True for a valueless one), or None when not injected."""
        for f in self.faults:
            if f.name == name:
                return True if f.value is None else f.value
        return None

    def __bool__(self) -> bool:
        return bool(self.faults)

    @property
    def specs(self) -> list[str]:
        return [f.spec for f in self.faults]


# The catalogue: fault spec -> expected safe behaviour (docs/FAULTS.md). "land": a landing
# within the touchdown limits; "abort": a named safe abort (no touchdown); "land_or_abort":
# either, as the fault's timing decides.
EXPECTED = {
    "deck_delay=1.5": "land",
    "deck_stuck": "land",
    "deck_slow=0.3": "land",
    "tag_occluded=0.5:3": "land",
    "tag_occluded=2:10": "land",
    "tag_flip": "land",
    "tag_jump=2.0": "land",
    "radio_loss=0.5": "land",
    "radio_latency=0.5": "land",
    "radio_dead=1.0": "abort",
    "mavlink_stall=1.0": "abort",
    "odom_jump=1.0": "abort",
    "gust=2.0": "land",
    "mass_error=1.2": "land",
    "camera_noise=15": "land",
    "window=2.0": "abort",
}


def apply_faults(config: Config, sim: SimConfig, faults: FaultSet) -> tuple[Config, SimConfig]:
    """The faults that change a link's model, the cameras or the wind (docs/FAULTS.md)."""
    return with_conditions(config, sim, radio_loss=faults.get("radio_loss"),
                           radio_latency_s=faults.get("radio_latency"),
                           camera_noise=faults.get("camera_noise"),
                           gust_std_m_s=faults.get("gust"))


def with_conditions(config: Config, sim: SimConfig | None, *, radio_loss: float | None = None,
                    radio_latency_s: float | None = None, camera_noise: float | None = None,
                    gust_std_m_s: float | None = None,
                    skid_friction: float | None = None, odometry: str | None = None,
                    platform_localisation: str | None = None) -> tuple[Config, SimConfig]:
    """The configuration with the given sensing, link, wind and contact conditions (None: as
    configured): what Monte Carlo draws and what the link and weather faults set. sim may
    be None (a node without the simulator): None comes back. odometry: the drone's
    estimator quality (flight_controller.odometry); platform_localisation: the AGV's own
    fix (agv.platform_localisation); both checked as their YAML would be."""
    radio, cams = config.radio, config.camera
    world = sim.sim if sim is not None else None
    if radio_loss is not None:
        radio = dataclasses.replace(radio, loss=radio_loss)
    if radio_latency_s is not None:
        radio = dataclasses.replace(radio, latency_s=radio_latency_s)
    if camera_noise is not None:
        cams = dataclasses.replace(
            cams, drone=dataclasses.replace(cams.drone, noise_std=camera_noise),
            platform=dataclasses.replace(cams.platform, noise_std=camera_noise))
    if gust_std_m_s is not None and world is not None:
        world = dataclasses.replace(world, gust_std_m_s=gust_std_m_s)
    if skid_friction is not None and world is not None:
        world = dataclasses.replace(world, skid_friction=skid_friction)
    if sim is None:
        return dataclasses.replace(config, radio=radio, camera=cams), None
    fc, agv = sim.flight_controller, sim.agv
    if odometry is not None:
        fc = dataclasses.replace(fc, odometry=odometry)
        fc.validate()
    if platform_localisation is not None:
        agv = dataclasses.replace(agv, platform_localisation=platform_localisation)
        agv.validate()
    return (dataclasses.replace(config, radio=radio, camera=cams),
            dataclasses.replace(sim, sim=world, flight_controller=fc, agv=agv))
