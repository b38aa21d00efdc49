"""How a node's inputs are doing, as a diagnostic level: per topic the rate over the last
second against the rate it should come at, how old its newest stamp was on arrival, how
long it has been silent, how many malformed messages were dropped lately. Pure (no rospy):
the node's InputGuard (ros/node.py) feeds it and publishes its verdict on /diagnostics.

Levels (diagnostic_msgs/DiagnosticStatus): OK; WARN when a topic comes slower than
RATE_WARN_FRACTION of its rate, its stamps arrive older than their limit, or a message was
dropped as malformed within the window; ERROR when a topic that has started is silent for
SILENT_PERIODS of its period (at least SILENT_MIN_S). A topic not yet heard from is OK
(the node starts before its inputs); a topic without a rate has only the drop check.
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

OK, WARN, ERROR = 0, 1, 2
RATE_WARN_FRACTION = 0.8
SILENT_PERIODS = 5.0
SILENT_MIN_S = 0.5
WINDOW_S = 1.0


@dataclass
class _Topic:
    rate_hz: float | None
    max_age_s: float | None
    arrivals: deque = field(default_factory=deque)     # receive times [s] in the window
    drops: deque = field(default_factory=deque)
    first_t: float | None = None
    last_t: float | None = None
    last_age_s: float | None = None


class InputHealth:
    def __init__(self) -> None:
        self.topics: dict[str, _Topic] = {}

    def expect(self, topic: str, rate_hz: float | None = None,
               max_age_s: float | None = None) -> None:
        self.topics[topic] = _Topic(rate_hz, max_age_s)

    def _topic(self, topic: str) -> _Topic:
        return self.topics.setdefault(topic, _Topic(None, None))

    def arrived(self, topic: str, now: float, stamp: float | None = None) -> None:
        """A message taken at `now` [s], stamped `stamp` (None: no header)."""
        s = self._topic(topic)
        s.arrivals.append(now)
        s.last_t = now
        if s.first_t is None:
            s.first_t = now
        s.last_age_s = None if stamp is None or stamp <= 0.0 else now - stamp
        self._trim(s, now)

    def dropped(self, topic: str, now: float) -> None:
        s = self._topic(topic)
        s.drops.append(now)
        self._trim(s, now)

    @staticmethod
    def _trim(s: _Topic, now: float) -> None:
        for q in (s.arrivals, s.drops):
            while q and q[0] <= now - WINDOW_S:
                q.popleft()

    def verdict(self, now: float) -> tuple[int, str, dict[str, str]]:
        """(level, message, figures per topic) at `now` [s]."""
        level, said, values = OK, [], {}
        for name, s in sorted(self.topics.items()):
            self._trim(s, now)
            rate = len(s.arrivals) / WINDOW_S
            values[f"{name} rate"] = f"{rate:.1f} Hz" + (
                f" (expected {s.rate_hz:g})" if s.rate_hz else "")
            if s.last_age_s is not None:
                values[f"{name} stamp age"] = f"{s.last_age_s:.3f} s"
            if s.drops:
                values[f"{name} dropped lately"] = str(len(s.drops))
                level = max(level, WARN)
                said.append(f"{len(s.drops)} malformed on {name}")
            if s.last_t is None or s.rate_hz is None:
                continue
            silent = now - s.last_t
            if silent > max(SILENT_PERIODS / s.rate_hz, SILENT_MIN_S):
                level = max(level, ERROR)
                said.append(f"{name} silent for {silent:.1f} s")
                continue
            if rate < RATE_WARN_FRACTION * s.rate_hz and now - s.first_t >= WINDOW_S:
                level = max(level, WARN)
                said.append(f"{name} at {rate:.0f} Hz < {RATE_WARN_FRACTION * s.rate_hz:.0f}")
            if s.max_age_s is not None and s.last_age_s is not None and \
                    s.last_age_s > s.max_age_s:
                level = max(level, WARN)
                said.append(f"{name} stamped {s.last_age_s:.2f} s before arrival "
                            f"> {s.max_age_s:g} s")
        return level, "; ".join(said) if said else "inputs OK", values
