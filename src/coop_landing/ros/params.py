"""Configuration from the ROS parameter server into the library's frozen dataclasses.

`launch/config.launch` loads each `config/<subsystem>.yaml` into `config/<subsystem>`
relative to the enclosing namespace (`/drone/config`, `/platform/config`, or `/config`):
one copy per machine, shared by that machine's nodes. A node reads `config` relative to its
own namespace and gets the same checks as a YAML file.
"""
from __future__ import annotations

import rospy

from coop_landing.config import Config, ConfigError


def load_config_from_rosparam() -> Config:
    """Config from the parameters under `<node namespace>/config`.

    Raises ConfigError naming the parameter when anything is missing or wrong.
    """
    name = rospy.resolve_name("config")
    if not rospy.has_param(name):
        raise ConfigError(f"{name}: no parameters there (include launch/config.launch)")
    return Config.from_dict(rospy.get_param(name), where=name)
