"""Helpers shared by the rostest scripts: waits that poll at a stated rate and fail with
the whole state in the message (desired, current, timeout)."""
from __future__ import annotations

import time
from collections.abc import Callable

import rospy


class LatestMessage:
    """Keeps the newest message of a topic and a count of all received."""

    def __init__(self, topic: str, msg_type: type) -> None:
        self.msg = None
        self.count = 0
        self._sub = rospy.Subscriber(topic, msg_type, self._store, queue_size=10)
        self.topic = topic

    def _store(self, msg) -> None:
        self.msg = msg
        self.count += 1


def wait_for(predicate: Callable[[], bool], describe: Callable[[], str], timeout_s: float,
             what: str, rate_hz: float = 20.0) -> None:
    """Poll `predicate` at `rate_hz` for up to `timeout_s` of wall time; raise
    AssertionError with `describe()` (the current state) when it never holds."""
    deadline = time.monotonic() + timeout_s
    period = 1.0 / rate_hz
    while time.monotonic() < deadline and not rospy.is_shutdown():
        if predicate():
            return
        time.sleep(period)
    raise AssertionError(f"desired: {what}; current: {describe()}; timeout: {timeout_s} s")
