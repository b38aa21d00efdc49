"""MAVLink TIMESYNC: our clock minus the vehicle's, so that field odometry carries the time
the FC measured it rather than its arrival time.

We send TIMESYNC(tc1 = 0, ts1 = our time [ns]); the FC answers tc1 = its time [ns] with our
ts1 echoed. With the round trip r = t_back - ts1, the vehicle's tc1 was taken about r / 2
after ts1, so offset = (ts1 + t_back) / 2 - tc1, good to r / 2. Of the last `window`
answers the one with the shortest round trip gives the offset; answers slower than
`max_rtt_s` are not used. A usable answer more than `step_s` (or two round trips) off the
current offset means a clock stepped (NTP at boot, an FC reboot): the old answers are
dropped and the offset follows at once. Fast at first (`fast_period_s` for `fast_count`
requests), then every `period_s`. Times in [s] of the caller's clock; the wire in ns.
"""
from __future__ import annotations

from collections import deque


class TimeSync:
    def __init__(self, period_s: float = 1.0, fast_period_s: float = 0.1, fast_count: int = 10,
                 window: int = 10, max_rtt_s: float = 0.03, step_s: float = 0.01) -> None:
        self.period_s, self.fast_period_s, self.fast_count = period_s, fast_period_s, fast_count
        self.max_rtt_s, self.step_s = max_rtt_s, step_s
        self.steps = 0               # clock steps seen (samples dropped)
        self.samples: deque[tuple[float, float]] = deque(maxlen=window)   # (rtt, offset)
        self.sent = 0
        self.answers = 0
        self.too_slow = 0
        self._pending: set[int] = set()
        self._next = float("-inf")

    @property
    def offset_s(self) -> float | None:
        """Our clock minus the vehicle's [s]; None before the first usable answer."""
        return min(self.samples)[1] if self.samples else None

    @property
    def rtt_s(self) -> float | None:
        return min(self.samples)[0] if self.samples else None

    def request(self, t: float) -> int | None:
        """The ts1 [ns] of a request to send now, or None when none is due."""
        if t < self._next - self.period_s:      # our clock stepped back
            self._next = t
        if t < self._next:
            return None
        self.sent += 1
        self._next = t + (self.fast_period_s if self.sent < self.fast_count else self.period_s)
        ts1 = int(round(t * 1e9))
        self._pending = {p for p in self._pending if ts1 - p < 5e9} | {ts1}
        return ts1

    def on_answer(self, t: float, tc1_ns: int, ts1_ns: int) -> bool:
        """An answer (tc1 != 0) arriving at t; False if it is not one of our requests."""
        if ts1_ns not in self._pending:
            return False
        self._pending.discard(ts1_ns)
        self.answers += 1
        sent = ts1_ns * 1e-9
        rtt = t - sent
        if not 0.0 <= rtt <= self.max_rtt_s:
            self.too_slow += 1
            return True
        offset = 0.5 * (sent + t) - tc1_ns * 1e-9
        current = self.offset_s
        if current is not None and abs(offset - current) > max(self.step_s, 2.0 * rtt):
            self.steps += 1
            self.samples.clear()
        self.samples.append((rtt, offset))
        return True
