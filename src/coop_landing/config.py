"""Typed, frozen configuration per subsystem, loaded from `config/<subsystem>.yaml`.

Every value is required: a key that is unknown, missing, of the wrong type or outside its
allowed range raises `ConfigError` naming the file, the key, the value and the range.
There are no silent defaults. Units are part of each key's name and its metadata; SI
throughout (angles in radians).
"""
from __future__ import annotations

import dataclasses
import math
import typing
from collections.abc import Mapping
from pathlib import Path

import yaml

from coop_landing.package_paths import share_dir

CONFIG_DIR = share_dir() / "config"


class ConfigError(ValueError):
    """A configuration value is unknown, missing, mistyped or out of range."""


def spec(unit: str, lo: float | None = None, hi: float | None = None, *,
         length: int | None = None) -> typing.Any:
    """A required dataclass field with its unit and inclusive allowed range [lo, hi]."""
    return dataclasses.field(metadata={"unit": unit, "lo": lo, "hi": hi, "length": length})


def _range_text(meta: Mapping) -> str:
    lo = "-inf" if meta["lo"] is None else f"{meta['lo']:g}"
    hi = "inf" if meta["hi"] is None else f"{meta['hi']:g}"
    unit = f" {meta['unit']}" if meta["unit"] else ""
    return f"[{lo}, {hi}]{unit}"


def _number(value: object, where: str, want_int: bool) -> float | int:
    if isinstance(value, bool) or not isinstance(value, int | float):
        hint = ""
        if isinstance(value, str):
            try:
                float(value)
                hint = " (YAML reads '1e-3' as text: write 1.0e-3)"
            except ValueError:
                pass
        kind = "an integer" if want_int else "a number"
        raise ConfigError(f"{where}: expected {kind}, got {type(value).__name__} "
                          f"{value!r}{hint}")
    if want_int and not isinstance(value, int):
        raise ConfigError(f"{where}: expected an integer, got {value!r}")
    if not math.isfinite(value):
        raise ConfigError(f"{where}: {value!r} is not a finite number")
    return value if want_int else float(value)


def _check_range(value: float, meta: Mapping, where: str) -> None:
    lo, hi = meta["lo"], meta["hi"]
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ConfigError(f"{where}: {value!r} is out of range {_range_text(meta)}")


def _coerce(hint: object, meta: Mapping, value: object, where: str) -> object:
    origin = typing.get_origin(hint)
    if dataclasses.is_dataclass(hint):
        return from_dict(hint, value, where)
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str) or not value:
            raise ConfigError(f"{where}: expected a non-empty string, got {value!r}")
        return value
    if hint in (int, float):
        number = _number(value, where, want_int=hint is int)
        _check_range(number, meta, where)
        return number
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{where}: expected a list of {meta['length']} numbers, "
                              f"got {value!r}")
        if meta["length"] is not None and len(value) != meta["length"]:
            raise ConfigError(f"{where}: expected {meta['length']} numbers, got {len(value)}")
        items = []
        for i, item in enumerate(value):
            number = _number(item, f"{where}[{i}]", want_int=False)
            _check_range(number, meta, f"{where}[{i}]")
            items.append(number)
        return tuple(items)
    raise TypeError(f"{where}: unsupported config field type {hint!r}")


def from_dict(cls: type, data: object, where: str):
    """Build dataclass `cls` from a mapping, checking every key; `where` prefixes errors."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: expected a mapping of keys, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(str(k) for k in data if k not in names)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(unknown)} "
                          f"(allowed: {', '.join(names)})")
    missing = [n for n in names if n not in data]
    if missing:
        raise ConfigError(f"{where}: missing key(s) {', '.join(missing)}")
    values = {f.name: _coerce(hints[f.name], f.metadata, data[f.name], f"{where}.{f.name}")
              for f in dataclasses.fields(cls)}
    obj = cls(**values)
    check = getattr(obj, "validate", None)
    if check is not None:
        try:
            check()
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from None
    return obj


def to_dict(obj) -> dict:
    """Plain nested dict of a config dataclass (tuples become lists), for YAML/JSON."""
    out = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if dataclasses.is_dataclass(value):
            value = to_dict(value)
        elif isinstance(value, tuple):
            value = list(value)
        out[f.name] = value
    return out


def read_yaml(path: Path) -> object:
    """Parse one YAML file; a syntax error becomes a ConfigError naming the file."""
    try:
        with open(path, encoding="utf-8") as stream:
            return yaml.safe_load(stream)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}: not valid YAML ({exc})".replace("\n", " ")) from None


@dataclasses.dataclass(frozen=True)
class QuadrotorConfig:
    """The quadrotor as the planner and controller see it (config/quadrotor.yaml)."""

    mass_kg: float = spec("kg", 0.05, 50.0)
    thrust_to_weight: float = spec("", 1.1, 10.0)
    thrust_min_ratio: float = spec("of max thrust", 0.0, 0.5)
    body_rate_max_rad_s: float = spec("rad/s", 0.5, 30.0)
    gear_height_m: float = spec("m", 0.0, 1.0)
    gear_footprint_m: tuple[float, ...] = spec("m", 0.01, 2.0, length=2)

    @property
    def thrust_max_m_s2(self) -> float:
        """Largest mass-normalised collective thrust [m/s**2] (at g = 9.81)."""
        return self.thrust_to_weight * 9.81

    @property
    def thrust_min_m_s2(self) -> float:
        """Smallest mass-normalised collective thrust [m/s**2]."""
        return self.thrust_min_ratio * self.thrust_max_m_s2


@dataclasses.dataclass(frozen=True)
class PlatformConfig:
    """The AGV and its tilting deck (config/platform.yaml)."""

    deck_size_m: float = spec("m", 0.1, 5.0)
    tilt_max_rad: float = spec("rad", 0.0, 1.2)
    tilt_rate_max_rad_s: float = spec("rad/s", 0.01, 10.0)
    actuation_delay_s: float = spec("s", 0.0, 5.0)
    upward_camera_tilt_rad: float = spec("rad", 0.0, 1.571)
    tag_id: int = spec("", 0, 586)
    tag_size_m: float = spec("m", 0.02, 3.0)

    def validate(self) -> None:
        if self.tag_size_m > self.deck_size_m:
            raise ConfigError(f"tag_size_m {self.tag_size_m} exceeds deck_size_m "
                              f"{self.deck_size_m}")


@dataclasses.dataclass(frozen=True)
class PlannerConfig:
    """Stage one (Eq. 2) and stage two of the cooperative planner (config/planner.yaml)."""

    v_max_m_s: float = spec("m/s", 0.1, 50.0)
    a_max_m_s2: float = spec("m/s^2", 0.1, 50.0)
    w_a: float = spec("s^3/m^2", 0.0, 1.0e6)
    w_j: float = spec("s^5/m^2", 0.0, 1.0e6)
    w_T: float = spec("1/s", 0.0, 1.0e6)
    n_intervals: int = spec("", 4, 400)
    terminal_hold_s: float = spec("s", 0.0, 5.0)
    touchdown_speed_m_s: float = spec("m/s", 0.0, 3.0)
    touchdown_brake_max_m_s2: float = spec("m/s^2", 0.05, 100.0)
    gravity_m_s2: float = spec("m/s^2", 9.0, 10.0)
    t_f_min_s: float = spec("s", 0.05, 60.0)
    t_f_max_s: float = spec("s", 0.1, 120.0)
    replan_period_s: float = spec("s", 0.01, 5.0)
    platform_accel_persistence_s: float = spec("s", 0.01, 100.0)
    solver_max_iter: int = spec("", 10, 10000)
    solver_tol: float = spec("", 1.0e-12, 1.0e-2)
    rti_enabled: bool = spec("")
    rti_max_sqp_steps: int = spec("", 1, 100)
    rti_max_qp_iterations: int = spec("", 1, 1000)
    rti_stationarity_tol: float = spec("", 1.0e-14, 1.0e-2)
    rti_violation_tol: float = spec("", 1.0e-14, 1.0e-2)

    def validate(self) -> None:
        if self.t_f_min_s >= self.t_f_max_s:
            raise ConfigError(f"t_f_min_s {self.t_f_min_s} must be below t_f_max_s "
                              f"{self.t_f_max_s}")
        if self.w_T <= 0.0 and self.w_a <= 0.0 and self.w_j <= 0.0:
            raise ConfigError("w_a, w_j and w_T are all zero: the cost is empty")


@dataclasses.dataclass(frozen=True)
class ControllerConfig:
    """Geometric tracking controller, Eq. 8-10 (config/controller.yaml)."""

    rate_hz: float = spec("Hz", 50.0, 1000.0)
    odometry_rate_hz: float = spec("Hz", 10.0, 1000.0)
    kp_pos_1_s2: tuple[float, ...] = spec("1/s^2", 0.0, 100.0, length=3)
    kv_vel_1_s: tuple[float, ...] = spec("1/s", 0.0, 50.0, length=3)
    k_att_1_s: tuple[float, ...] = spec("1/s", 0.1, 100.0, length=3)
    k_h: float = spec("1/m", 0.0, 1.0)
    rotor_drag_1_s: tuple[float, ...] = spec("1/s", 0.0, 5.0, length=3)
    a_feedback_max_m_s2: float = spec("m/s^2", 0.5, 50.0)
    thrust_min_m_s2: float = spec("m/s^2", 0.0, 10.0)
    thrust_max_m_s2: float = spec("m/s^2", 5.0, 100.0)
    body_rate_max_rad_s: float = spec("rad/s", 0.5, 30.0)
    jerk_lead_s: float = spec("s", 0.0, 0.2)
    feedback_bias_time_constant_s: float = spec("s", 0.05, 10.0)
    disarm_at_touchdown: bool = spec("")
    k_integral_1_s: float = spec("1/s", 0.0, 20.0)
    integral_max_m_s2: float = spec("m/s^2", 0.0, 10.0)

    def validate(self) -> None:
        if self.thrust_min_m_s2 >= self.thrust_max_m_s2:
            raise ConfigError(f"thrust_min_m_s2 {self.thrust_min_m_s2} must be below "
                              f"thrust_max_m_s2 {self.thrust_max_m_s2}")


@dataclasses.dataclass(frozen=True)
class CameraConfig:
    """A pinhole camera (D435i-like colour stream) and its frame rate."""

    width_px: int = spec("px", 16, 4096)
    height_px: int = spec("px", 16, 4096)
    fx_px: float = spec("px", 10.0, 10000.0)
    fy_px: float = spec("px", 10.0, 10000.0)
    cx_px: float = spec("px", 0.0, 4096.0)
    cy_px: float = spec("px", 0.0, 4096.0)
    rate_hz: float = spec("Hz", 1.0, 240.0)
    noise_std: float = spec("grey levels", 0.0, 100.0)
    exposure_s: float = spec("s", 0.0, 0.1)
    near_m: float = spec("m", 0.01, 10.0)
    far_m: float = spec("m", 1.0, 1000.0)

    def validate(self) -> None:
        if not (0 <= self.cx_px <= self.width_px and 0 <= self.cy_px <= self.height_px):
            raise ConfigError(f"principal point ({self.cx_px}, {self.cy_px}) is outside "
                              f"the {self.width_px}x{self.height_px} image")
        if self.near_m >= self.far_m:
            raise ConfigError(f"near_m {self.near_m} must be below far_m {self.far_m}")


@dataclasses.dataclass(frozen=True)
class CamerasConfig:
    """Both cameras of the landing (config/camera.yaml): the drone's downward camera and
    the platform's upward camera, with the tag the upward camera sees under the drone."""

    drone: CameraConfig
    platform: CameraConfig
    drone_camera_tilt_rad: float = spec("rad", 0.0, 1.4)
    drone_tag_id: int = spec("", 0, 586)
    drone_tag_size_m: float = spec("m", 0.02, 1.0)


@dataclasses.dataclass(frozen=True)
class PerceptionConfig:
    """AprilTag detection and pose (config/perception.yaml)."""

    threads: int = spec("", 1, 16)
    max_hamming: int = spec("bits", 0, 3)
    decimate: float = spec("", 1.0, 8.0)
    blur_px: float = spec("px", 0.0, 5.0)
    refine_edges: bool = spec("")
    min_white_black_diff: int = spec("grey levels", 0, 255)
    accept_hamming: int = spec("bits", 0, 3)
    min_decision_margin: float = spec("", 0.0, 255.0)
    max_reprojection_px: float = spec("px", 0.1, 50.0)
    min_range_m: float = spec("m", 0.05, 10.0)
    max_range_m: float = spec("m", 1.0, 200.0)
    max_view_angle_rad: float = spec("rad", 0.1, 1.55)
    roi: bool = spec("")
    roi_sigma: float = spec("", 1.0, 10.0)
    roi_margin_px: float = spec("px", 0.0, 200.0)
    roi_max_sigma_m: float = spec("m", 0.01, 10.0)
    roi_min_tag_px: float = spec("px", 8.0, 200.0)
    roi_min_short_side_px: float = spec("px", 4.0, 200.0)
    roi_max_decimate: int = spec("", 1, 8)
    roi_max_area_fraction: float = spec("", 0.05, 1.0)
    roi_max_prediction_age_s: float = spec("s", 0.005, 1.0)

    def validate(self) -> None:
        if self.accept_hamming > self.max_hamming:
            raise ConfigError(f"accept_hamming {self.accept_hamming} exceeds max_hamming "
                              f"{self.max_hamming}: such detections never happen")


@dataclasses.dataclass(frozen=True)
class DeckControlConfig:
    """The platform's tilt control, Eq. 17-24 and phi_opt tracking
    (config/deck_control.yaml)."""

    servo: bool = spec("")
    servo_gain_1_s: float = spec("1/s", 0.0, 50.0)
    servo_damping: float = spec("", 0.0, 10.0)
    servo_tilt_max_rad: float = spec("rad", 0.0, 1.0)
    servo_view_max_rad: float = spec("rad", 0.0, 1.5)
    servo_aid_max_age_s: float = spec("s", 0.01, 5.0)
    track_margin_s: float = spec("s", 0.0, 5.0)
    level_on_link_loss: bool = spec("")
    level_after_touchdown: bool = spec("")
    level_after_touchdown_s: float = spec("s", 0.0, 5.0)


@dataclasses.dataclass(frozen=True)
class TouchdownConfig:
    """The touchdown standard (config/touchdown.yaml, DESIGN.md): what every tool that
    says "success" means by it (standard.py judges it)."""

    max_normal_speed_m_s: float = spec("m/s", 0.01, 5.0)
    max_tangential_speed_m_s: float = spec("m/s", 0.01, 5.0)
    max_pitch_mismatch_rad: float = spec("rad", 0.001, 0.5)
    min_footprint_margin_m: float = spec("m", 0.0, 0.5)
    dwell_s: float = spec("s", 0.1, 10.0)
    max_slide_m: float = spec("m", 0.001, 1.0)
    bounce_height_m: float = spec("m", 0.001, 0.5)
    max_tilt_rad: float = spec("rad", 0.01, 1.6)


@dataclasses.dataclass(frozen=True)
class SupervisorConfig:
    """The landing's decision thresholds (config/supervisor.yaml): commit and go-around,
    replanning and the reference, the motor cut and land detector, the aborts, the
    estimator front's pseudo-measurements."""

    commit_s: float = spec("s", 0.0, 5.0)
    commit_sigma_m: float = spec("m", 0.001, 1.0)
    odometry_offset_max_m: float = spec("m", 0.001, 10.0)
    deck_mismatch_rad: float = spec("rad", 0.0, 0.5)
    deck_level_rad: float = spec("rad", 0.0, 0.1)
    deck_start_tolerance_s: float = spec("s", 0.0, 2.0)
    deck_moving_rad_s: float = spec("rad/s", 0.0, 1.0)
    platform_departure_m_s: float = spec("m/s", 0.0, 5.0)
    go_around_min_height_m: float = spec("m", 0.0, 2.0)
    go_around_brake_m_s2: float = spec("m/s^2", 0.1, 30.0)
    go_around_lag_s: float = spec("s", 0.0, 1.0)
    odom_jump_m: float = spec("m", 0.01, 10.0)
    go_around_s: float = spec("s", 0.1, 10.0)
    go_around_back_m: float = spec("m", 0.0, 20.0)
    go_around_up_m: float = spec("m", 0.0, 20.0)
    go_around_speed_m_s: float = spec("m/s", 0.1, 10.0)
    hold_flown_s: float = spec("s", 0.0, 5.0)
    reanchor_position_m: float = spec("m", 0.0, 10.0)
    reanchor_velocity_m_s: float = spec("m/s", 0.0, 10.0)
    odometry_too_old_s: float = spec("s", 0.001, 1.0)
    aim_below_m: float = spec("m", 0.0, 0.2)
    keep_descending_m: float = spec("m", 0.0, 0.5)
    cut_height_m: float = spec("m", 0.0, 0.2)
    settled_height_m: float = spec("m", 0.0, 0.5)
    settled_window_s: float = spec("s", 0.0, 5.0)
    settled_speed_m_s: float = spec("m/s", 0.0, 2.0)
    impact_height_m: float = spec("m", 0.0, 1.0)
    impact_speed_m_s: float = spec("m/s", 0.01, 5.0)
    landed_dwell_s: float = spec("s", 0.0, 10.0)
    on_deck_height_m: float = spec("m", 0.0, 0.5)
    on_deck_speed_m_s: float = spec("m/s", 0.0, 5.0)
    acquire_limit_s: float = spec("s", 0.1, 60.0)
    acquire_sigma_m: float = spec("m", 0.01, 10.0)
    acquire_fix_limit_s: float = spec("s", 0.1, 120.0)
    acquire_elevation_rad: float = spec("rad", 0.1, 1.4)
    max_go_arounds: int = spec("", 1, 100)
    planner_silent_s: float = spec("s", 0.05, 10.0)
    climb_m: float = spec("m", 0.0, 20.0)
    climb_s: float = spec("s", 0.0, 30.0)
    odom_position_period_s: float = spec("s", 0.001, 5.0)
    odom_position_sigma_m: float = spec("m", 0.001, 10.0)

    def validate(self) -> None:
        if self.cut_height_m > self.settled_height_m or \
                self.settled_height_m > self.impact_height_m:
            raise ConfigError(f"cut_height_m {self.cut_height_m} <= settled_height_m "
                              f"{self.settled_height_m} <= impact_height_m "
                              f"{self.impact_height_m} must hold")


GATE_PROBABILITIES = (0.95, 0.99, 0.999, 0.9999)


@dataclasses.dataclass(frozen=True)
class EstimatorConfig:
    """The bidirectional EKF, Eq. 11-12 (config/estimator.yaml)."""

    sigma_px: float = spec("px", 0.01, 50.0)
    k_z: float = spec("", 0.0, 1.0)
    k_blur_m2: float = spec("m^2", 0.0, 10.0)
    k_vib_m2_per_m_s2: float = spec("m^2/(m/s^2)", 0.0, 10.0)
    q_drone_velocity_m2_s: float = spec("m^2/s", 1.0e-8, 10.0)
    q_platform_accel_m2_s3: float = spec("m^2/s^3", 1.0e-8, 100.0)
    q_platform_jerk_m2_s5: float = spec("m^2/s^5", 0.0, 100.0)
    platform_accel_sigma_m_s2: float = spec("m/s^2", 0.0, 20.0)
    q_report_bias_m2_s3: float = spec("m^2/s^3", 0.0, 10.0)
    heading_error_sigma_rad: float = spec("rad", 0.0, 0.5)
    q_heading_error_rad2_s: float = spec("rad^2/s", 0.0, 1.0)
    gate_probability: float = spec("", 0.9, 0.99999)
    history_s: float = spec("s", 0.05, 10.0)
    anchor_to_odometry: bool = spec("")

    def validate(self) -> None:
        if self.gate_probability not in GATE_PROBABILITIES:
            raise ConfigError(f"gate_probability {self.gate_probability} is not one of "
                              f"{', '.join(map(str, GATE_PROBABILITIES))}")


@dataclasses.dataclass(frozen=True)
class RadioConfig:
    """The drone<->platform radio (config/radio.yaml): the field's serial modem and the
    emulator that replaces it in simulation."""

    serial_port: str = spec("device path")
    baudrate: int = spec("baud", 1200, 3000000)
    latency_s: float = spec("s", 0.0, 5.0)
    jitter_s: float = spec("s", 0.0, 1.0)
    loss: float = spec("", 0.0, 1.0)
    bandwidth_bps: float = spec("bit/s", 100.0, 1.0e7)
    platform_state_rate_hz: float = spec("Hz", 0.5, 100.0)
    servo_aid_rate_hz: float = spec("Hz", 0.5, 100.0)
    link_timeout_s: float = spec("s", 0.1, 10.0)


@dataclasses.dataclass(frozen=True)
class BaselinesConfig:
    """Gains and thresholds of the baseline guidance laws (config/baselines.yaml):
    unilateral acquisition (shared), hover-then-descend and IBVS."""

    drone_camera_tilt_rad: float = spec("rad", 0.0, 1.4)
    acquired_velocity_sigma_m_s: float = spec("m/s", 0.01, 5.0)
    lost_position_sigma_m: float = spec("m", 0.05, 10.0)
    approach_speed_m_s: float = spec("m/s", 0.1, 10.0)
    hover_height_m: float = spec("m", 0.5, 20.0)
    align_position_m: float = spec("m", 0.01, 2.0)
    align_velocity_m_s: float = spec("m/s", 0.01, 2.0)
    align_hold_s: float = spec("s", 0.0, 30.0)
    realign_position_m: float = spec("m", 0.01, 5.0)
    descent_speed_m_s: float = spec("m/s", 0.05, 3.0)
    final_height_m: float = spec("m", 0.1, 5.0)
    final_speed_m_s: float = spec("m/s", 0.05, 3.0)
    ibvs_gain_1_s: float = spec("1/s", 0.01, 20.0)
    ibvs_speed_max_m_s: float = spec("m/s", 0.1, 20.0)
    ibvs_lost_timeout_s: float = spec("s", 0.05, 10.0)

    def validate(self) -> None:
        if self.realign_position_m < self.align_position_m:
            raise ConfigError(f"realign_position_m {self.realign_position_m} is below "
                              f"align_position_m {self.align_position_m}")
        if self.final_height_m >= self.hover_height_m:
            raise ConfigError(f"final_height_m {self.final_height_m} must be below "
                              f"hover_height_m {self.hover_height_m}")


SUBSYSTEMS: dict[str, type] = {
    "quadrotor": QuadrotorConfig,
    "platform": PlatformConfig,
    "planner": PlannerConfig,
    "controller": ControllerConfig,
    "camera": CamerasConfig,
    "estimator": EstimatorConfig,
    "radio": RadioConfig,
    "perception": PerceptionConfig,
    "deck_control": DeckControlConfig,
    "baselines": BaselinesConfig,
    "supervisor": SupervisorConfig,
    "touchdown": TouchdownConfig,
}


@dataclasses.dataclass(frozen=True)
class Config:
    """All subsystems; each is one YAML file `config/<name>.yaml`."""

    quadrotor: QuadrotorConfig
    platform: PlatformConfig
    planner: PlannerConfig
    controller: ControllerConfig
    camera: CamerasConfig
    estimator: EstimatorConfig
    radio: RadioConfig
    perception: PerceptionConfig
    deck_control: DeckControlConfig
    baselines: BaselinesConfig
    supervisor: SupervisorConfig
    touchdown: TouchdownConfig

    @classmethod
    def from_dict(cls, data: object, where: str = "config") -> Config:
        """Every subsystem from one mapping {subsystem: {key: value}} (e.g. rosparam)."""
        if not isinstance(data, Mapping):
            raise ConfigError(f"{where}: expected a mapping of subsystems, "
                              f"got {type(data).__name__}")
        missing = [name for name in SUBSYSTEMS if name not in data]
        if missing:
            raise ConfigError(f"{where}: missing subsystem(s) {', '.join(missing)}")
        return cls(**{name: from_dict(kind, data[name], f"{where}/{name}")
                      for name, kind in SUBSYSTEMS.items()})

    def to_dict(self) -> dict:
        return {name: to_dict(getattr(self, name)) for name in SUBSYSTEMS}


def parse_setting(text: str) -> tuple[str, list[object]]:
    """`subsystem.key=V1,V2,...` (a command's --set) -> (key, values), each value read as
    YAML (1, 2.5, true, [0, 0, 1]); commas inside brackets do not split."""
    key, sep, rest = text.partition("=")
    key = key.strip()
    if not sep or "." not in key or not rest.strip():
        raise ConfigError(f"--set {text!r}: expected SUBSYSTEM.KEY=VALUE[,VALUE...]")
    pieces, depth, start = [], 0, 0
    for i, ch in enumerate(rest):
        depth += (ch == "[") - (ch == "]")
        if ch == "," and depth == 0:
            pieces.append(rest[start:i])
            start = i + 1
    pieces.append(rest[start:])
    values = []
    for piece in pieces:
        try:
            value = yaml.safe_load(piece) if piece.strip() else None
        except yaml.YAMLError:
            raise ConfigError(f"--set {key}: {piece.strip()!r} is not a value") from None
        if value is None:
            raise ConfigError(f"--set {key}: an empty value in {rest!r}")
        values.append(value)
    return key, values


def with_setting(config: Config, key: str, value: object) -> Config:
    """The configuration with `subsystem.key` set to value, validated as a YAML file's value
    would be (unknown subsystem or key, type, range: ConfigError naming it)."""
    name, _, field_name = key.partition(".")
    if name not in SUBSYSTEMS:
        raise ConfigError(f"--set {key}: unknown subsystem {name!r} "
                          f"(known: {', '.join(SUBSYSTEMS)})")
    data = config.to_dict()
    if field_name not in data[name]:
        raise ConfigError(f"--set {key}: {name} has no key {field_name!r} "
                          f"(keys: {', '.join(data[name])})")
    data[name][field_name] = value
    return Config.from_dict(data, where="--set")


def load_subsystem(name: str, directory: Path | str = CONFIG_DIR):
    """Load `<directory>/<name>.yaml` into its dataclass."""
    if name not in SUBSYSTEMS:
        raise ConfigError(f"unknown subsystem {name!r} (known: {', '.join(SUBSYSTEMS)})")
    path = Path(directory) / f"{name}.yaml"
    return from_dict(SUBSYSTEMS[name], read_yaml(path), path.name)


def load_config(directory: Path | str = CONFIG_DIR) -> Config:
    """Load every subsystem's YAML from `directory` (default: the package's config/)."""
    return Config(**{name: load_subsystem(name, directory) for name in SUBSYSTEMS})


# -- simulation-only subsystems (the field has real hardware in their place) -------------

AIRFRAMES = ("paper", "iris")


LANES = ("flat", "A", "B", "C", "D", "E")    # the lane's ISO 8608 class (sim/road_profile.py)


PLATFORM_PROFILES = ("constant", "accelerate", "stop-and-go")   # sim/platform_motion.py


@dataclasses.dataclass(frozen=True)
class PlatformMotionConfig:
    """How the AGV drives its speed profile (sim/platform_motion.py)."""

    accel_m_s2: float = spec("m/s^2", 0.01, 20.0)
    brake_m_s2: float = spec("m/s^2", 0.01, 20.0)
    speed_time_constant_s: float = spec("s", 0.01, 10.0)
    stop_after_s: float = spec("s", 0.0, 600.0)
    stop_duration_s: float = spec("s", 0.0, 600.0)


@dataclasses.dataclass(frozen=True)
class SuspensionConfig:
    """The AGV chassis on its wheel springs (sim/suspension.py)."""

    sprung_mass_kg: float = spec("kg", 1.0, 10000.0)
    pitch_inertia_kg_m2: float = spec("kg m^2", 0.01, 10000.0)
    roll_inertia_kg_m2: float = spec("kg m^2", 0.01, 10000.0)
    corner_stiffness_n_m: float = spec("N/m", 10.0, 1.0e7)
    corner_damping_n_s_m: float = spec("N s/m", 0.0, 1.0e6)


@dataclasses.dataclass(frozen=True)
class AirframeConfig:
    """Simulated airframe: its URDF (mass, inertia, gear) and rotor model."""

    urdf: str = spec("file in urdf/")
    thrust_to_weight: float = spec("", 1.1, 10.0)
    arm_length_m: float = spec("m", 0.05, 1.0)
    motor_time_constant_s: float = spec("s", 0.001, 0.5)
    yaw_torque_ratio_m: float = spec("m", 0.0, 0.1)
    rotor_drag_kg_s: tuple[float, ...] = spec("kg/s", 0.0, 10.0, length=3)
    induced_thrust_1_m: float = spec("1/m", 0.0, 1.0)


@dataclasses.dataclass(frozen=True)
class WorldConfig:
    """The PyBullet world (config/sim.yaml)."""

    physics_rate_hz: float = spec("Hz", 240.0, 2000.0)
    airframe: str = spec("paper|iris")
    paper: AirframeConfig
    iris: AirframeConfig
    deck_height_m: float = spec("m", 0.1, 2.0)
    deck_joint_max_torque_nm: float = spec("N m", 1.0, 5000.0)
    flat_length_m: float = spec("m", 5.0, 1000.0)
    flat_half_width_m: float = spec("m", 1.0, 50.0)
    rough_bump_height_m: float = spec("m", 0.0, 0.5)
    rough_bump_length_m: float = spec("m", 0.1, 10.0)
    lane: str = spec("flat|A|B|C|D|E")
    lane_coherence_cycles_m: float = spec("cycles/m", 0.001, 10.0)
    suspension: SuspensionConfig
    deck_stabilised: bool = spec("")
    deck_stabiliser_delay_s: float = spec("s", 0.0, 0.5)
    chassis_tilt_error_rad: float = spec("rad", 0.0, 0.5)
    platform_profile: str = spec("constant|accelerate|stop-and-go")
    platform_motion: PlatformMotionConfig
    gust_std_m_s: float = spec("m/s", 0.0, 20.0)
    gust_time_constant_s: float = spec("s", 0.05, 60.0)
    skid_friction: float = spec("", 0.05, 2.0)
    skid_restitution: float = spec("", 0.0, 0.95)
    lockstep_latency_s: float = spec("s", 0.001, 0.1)
    lockstep_grace_s: float = spec("s", 0.1, 60.0)

    def validate(self) -> None:
        if self.airframe not in AIRFRAMES:
            raise ConfigError(f"airframe {self.airframe!r} is not one of {', '.join(AIRFRAMES)}")
        if self.lane not in LANES:
            raise ConfigError(f"lane {self.lane!r} is not one of {', '.join(LANES)}")
        if self.platform_profile not in PLATFORM_PROFILES:
            raise ConfigError(f"platform_profile {self.platform_profile!r} is not one of "
                              f"{', '.join(PLATFORM_PROFILES)}")

    @property
    def selected_airframe(self) -> AirframeConfig:
        return getattr(self, self.airframe)


ODOMETRY_MODES = ("rtk", "gps", "truth")


@dataclasses.dataclass(frozen=True)
class OdometryQualityConfig:
    """The FC estimator's error in one mode (sim/odometry_error.py)."""

    position_noise_m: float = spec("m", 0.0, 10.0)
    velocity_noise_m_s: float = spec("m/s", 0.0, 10.0)
    position_error_m: float = spec("m", 0.0, 50.0)
    velocity_error_m_s: float = spec("m/s", 0.0, 10.0)
    error_time_constant_s: float = spec("s", 0.05, 3600.0)
    drift_m_sqrt_s: float = spec("m/s^0.5", 0.0, 10.0)
    reset_interval_s: float = spec("s", 0.0, 3600.0)
    reset_jump_m: float = spec("m", 0.0, 50.0)


@dataclasses.dataclass(frozen=True)
class FlightControllerConfig:
    """The simulated PX4-like flight controller (config/flight_controller.yaml)."""

    rate_kp_1_s: tuple[float, ...] = spec("1/s", 0.0, 200.0, length=3)
    rate_ki_1_s2: tuple[float, ...] = spec("1/s^2", 0.0, 500.0, length=3)
    rate_kd: tuple[float, ...] = spec("", 0.0, 5.0, length=3)
    rate_integral_max_rad_s2: float = spec("rad/s^2", 0.0, 100.0)
    offboard_timeout_s: float = spec("s", 0.05, 5.0)
    hold_before_land_s: float = spec("s", 0.0, 60.0)
    land_speed_m_s: float = spec("m/s", 0.1, 3.0)
    hold_kp_1_s2: tuple[float, ...] = spec("1/s^2", 0.0, 50.0, length=3)
    hold_kv_1_s: tuple[float, ...] = spec("1/s", 0.0, 20.0, length=3)
    hold_attitude_gain_1_s: float = spec("1/s", 0.5, 50.0)
    telemetry_rate_hz: float = spec("Hz", 10.0, 1000.0)
    attitude_rate_hz: float = spec("Hz", 1.0, 1000.0)
    heartbeat_rate_hz: float = spec("Hz", 0.2, 50.0)
    system_id: int = spec("", 1, 255)
    component_id: int = spec("", 1, 255)
    odometry: str = spec("rtk|gps|truth")
    odometry_rtk: OdometryQualityConfig
    odometry_gps: OdometryQualityConfig

    def validate(self) -> None:
        if self.odometry not in ODOMETRY_MODES:
            raise ConfigError(f"odometry {self.odometry!r} is not one of "
                              f"{', '.join(ODOMETRY_MODES)}")

    @property
    def odometry_quality(self) -> OdometryQualityConfig | None:
        """The selected mode's error model (None: truth)."""
        return None if self.odometry == "truth" else getattr(self, f"odometry_{self.odometry}")


PLATFORM_LOCALISATION_MODES = ("none", "gps", "rtk")


@dataclasses.dataclass(frozen=True)
class GnssQualityConfig:
    """The AGV's own GNSS fix in one mode (sim/agv_localisation.py)."""

    horizontal_error_m: float = spec("m", 0.0, 50.0)
    vertical_error_m: float = spec("m", 0.0, 50.0)
    error_time_constant_s: float = spec("s", 0.05, 3600.0)
    reported_sigma_m: float = spec("m", 0.001, 100.0)


@dataclasses.dataclass(frozen=True)
class AgvConfig:
    """What the simulated AGV knows of its own motion (config/agv.yaml)."""

    platform_localisation: str = spec("none|gps|rtk")
    wheel_slip_min: float = spec("", 0.0, 0.5)
    wheel_slip_max: float = spec("", 0.0, 0.5)
    wheel_speed_noise_m_s: float = spec("m/s", 0.0, 5.0)
    heading_error_rad: float = spec("rad", 0.0, 1.0)
    heading_drift_rad_sqrt_s: float = spec("rad/s^0.5", 0.0, 1.0)
    reported_velocity_sigma_m_s: float = spec("m/s", 0.001, 10.0)
    reported_speed_fraction: float = spec("", 0.0, 1.0)
    gps: GnssQualityConfig
    rtk: GnssQualityConfig

    def validate(self) -> None:
        if self.platform_localisation not in PLATFORM_LOCALISATION_MODES:
            raise ConfigError(f"platform_localisation {self.platform_localisation!r} is not "
                              f"one of {', '.join(PLATFORM_LOCALISATION_MODES)}")
        if self.wheel_slip_min > self.wheel_slip_max:
            raise ConfigError(f"wheel_slip_min {self.wheel_slip_min} > wheel_slip_max "
                              f"{self.wheel_slip_max}")

    @property
    def gnss(self) -> GnssQualityConfig | None:
        """The selected mode's GNSS (None: no GNSS, the AGV's own odometry frame only)."""
        mode = self.platform_localisation
        return None if mode == "none" else getattr(self, mode)


SIM_SUBSYSTEMS: dict[str, type] = {
    "sim": WorldConfig,
    "flight_controller": FlightControllerConfig,
    "agv": AgvConfig,
}


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """The simulation's own subsystems, loaded beside Config."""

    sim: WorldConfig
    flight_controller: FlightControllerConfig
    agv: AgvConfig

    def to_dict(self) -> dict:
        return {name: to_dict(getattr(self, name)) for name in SIM_SUBSYSTEMS}


def with_world(sim: SimConfig, lane: str | None = None,
               platform_profile: str | None = None) -> SimConfig:
    """sim with the lane class and the platform profile given in place of sim.yaml's
    (None or empty: sim.yaml's), checked as sim.yaml's values are."""
    changes = {k: v for k, v in (("lane", lane), ("platform_profile", platform_profile)) if v}
    world = dataclasses.replace(sim.sim, **changes)
    world.validate()
    return dataclasses.replace(sim, sim=world)


def load_sim_config(directory: Path | str = CONFIG_DIR) -> SimConfig:
    """Load config/sim.yaml, config/flight_controller.yaml and config/agv.yaml."""
    out = {}
    for name, kind in SIM_SUBSYSTEMS.items():
        path = Path(directory) / f"{name}.yaml"
        out[name] = from_dict(kind, read_yaml(path), path.name)
    return SimConfig(**out)
