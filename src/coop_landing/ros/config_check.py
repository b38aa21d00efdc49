"""Node `config_check`: load and validate the whole configuration from rosparam.

Field teams start it (or the launch files do) before flight: it publishes the loaded values
on `~status` (diagnostic_msgs/DiagnosticArray, latched) and keeps running; a missing,
unknown, mistyped or out-of-range parameter makes it log the key and exit with code 1.
"""
from __future__ import annotations

import sys

import rospy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

from coop_landing.config import ConfigError
from coop_landing.ros.params import load_config_from_rosparam


def flatten(tree: dict, prefix: str = "") -> list[tuple[str, str]]:
    """Nested config dict -> [("subsystem/key", repr(value))], depth first."""
    items = []
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            items.extend(flatten(value, f"{name}/"))
        else:
            items.append((name, repr(value)))
    return items


def main() -> None:
    rospy.init_node("config_check")
    try:
        config = load_config_from_rosparam()
    except ConfigError as exc:
        rospy.logfatal(f"config_check: bad parameters: {exc}")
        sys.exit(1)
    status = DiagnosticStatus(level=DiagnosticStatus.OK, name=rospy.get_name(),
                              message="configuration loaded")
    status.values = [KeyValue(key=k, value=v) for k, v in flatten(config.to_dict())]
    publisher = rospy.Publisher("~status", DiagnosticArray, queue_size=1, latch=True)
    report = DiagnosticArray(status=[status])
    report.header.stamp = rospy.Time.now()
    publisher.publish(report)
    rospy.loginfo(f"config_check: {len(status.values)} parameters loaded and valid")
    rospy.spin()
