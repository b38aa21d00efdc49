"""Config loading: every bad key is refused with its name, value and range."""
import math
import re
import shutil
from pathlib import Path

import pytest
import yaml

from coop_landing.config import (
    CONFIG_DIR,
    SUBSYSTEMS,
    Config,
    ConfigError,
    PlatformConfig,
    from_dict,
    load_config,
    load_subsystem,
)


def platform_dict() -> dict:
    return yaml.safe_load((CONFIG_DIR / "platform.yaml").read_text())


def test_shipped_config_loads_with_the_papers_values():
    config = load_config()
    assert config.quadrotor.mass_kg == pytest.approx(1.86)
    assert config.quadrotor.thrust_to_weight == pytest.approx(2.33)
    assert config.platform.deck_size_m == pytest.approx(0.58)
    assert config.platform.upward_camera_tilt_rad == pytest.approx(math.radians(30), abs=1e-4)
    assert config.planner.v_max_m_s == 5.0 and config.planner.a_max_m_s2 == 5.0


def test_negative_tilt_rate_names_key_value_and_range():
    data = platform_dict()
    data["tilt_rate_max_rad_s"] = -0.5
    with pytest.raises(ConfigError) as err:
        from_dict(PlatformConfig, data, "platform.yaml")
    message = str(err.value)
    assert "platform.yaml.tilt_rate_max_rad_s" in message
    assert "-0.5" in message
    assert "[0.01, 10] rad/s" in message


def test_negative_tilt_rate_in_a_yaml_file(tmp_path: Path):
    for name in SUBSYSTEMS:
        shutil.copy(CONFIG_DIR / f"{name}.yaml", tmp_path)
    text = (tmp_path / "platform.yaml").read_text()
    (tmp_path / "platform.yaml").write_text(
        re.sub(r"tilt_rate_max_rad_s: *[0-9.]+", "tilt_rate_max_rad_s: -0.5", text))
    with pytest.raises(ConfigError, match=r"platform\.yaml\.tilt_rate_max_rad_s: -0\.5 is out"):
        load_config(tmp_path)


@pytest.mark.parametrize("key, value, expected", [
    ("deck_size_m", "0.58", "expected a number, got str '0.58'"),
    ("deck_size_m", True, "expected a number, got bool True"),
    ("deck_size_m", float("nan"), "not a finite number"),
    ("deck_size_m", float("inf"), "not a finite number"),
    ("tag_id", 1.5, "expected an integer, got 1.5"),
    ("actuation_delay_s", "2e-1", "write 1.0e-3"),
    ("tilt_max_rad", 2.0, "2.0 is out of range [0, 1.2] rad"),
])
def test_wrong_types_and_ranges_name_the_key(key, value, expected):
    data = platform_dict()
    data[key] = value
    with pytest.raises(ConfigError) as err:
        from_dict(PlatformConfig, data, "platform.yaml")
    assert f"platform.yaml.{key}" in str(err.value)
    assert expected in str(err.value)


def test_unknown_and_missing_keys():
    data = platform_dict()
    data["tilt_rate"] = 1.0
    with pytest.raises(ConfigError, match="unknown key.*tilt_rate .allowed"):
        from_dict(PlatformConfig, data, "platform.yaml")
    data = platform_dict()
    del data["actuation_delay_s"]
    with pytest.raises(ConfigError, match="missing key.*actuation_delay_s"):
        from_dict(PlatformConfig, data, "platform.yaml")


def test_cross_field_checks():
    data = platform_dict()
    data["tag_size_m"] = 1.0
    with pytest.raises(ConfigError, match="tag_size_m 1.0 exceeds deck_size_m 0.58"):
        from_dict(PlatformConfig, data, "platform.yaml")


def test_not_a_mapping_and_missing_subsystem():
    with pytest.raises(ConfigError, match="expected a mapping of keys, got list"):
        from_dict(PlatformConfig, [1, 2], "platform.yaml")
    good = load_config().to_dict()
    del good["planner"]
    with pytest.raises(ConfigError, match="missing subsystem.*planner"):
        Config.from_dict(good)


def test_round_trip_through_dict_is_identity():
    config = load_config()
    assert Config.from_dict(config.to_dict()) == config


def test_missing_file_and_bad_yaml(tmp_path: Path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_subsystem("planner", tmp_path)
    (tmp_path / "planner.yaml").write_text("v_max_m_s: [1, \n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_subsystem("planner", tmp_path)


def test_every_shipped_value_has_a_unit_comment():
    for path in sorted(CONFIG_DIR.glob("*.yaml")):
        for number, line in enumerate(path.read_text().splitlines(), 1):
            section = re.fullmatch(r"\s*\w+:\s*(#.*)?", line)   # a nested mapping's key
            if line.strip() and not line.lstrip().startswith("#") and not section:
                assert re.search(r"#\s*\[[^\]]*\]", line), f"{path.name}:{number}: {line}"
