"""Lockstep between the simulated world and the nodes whose timing shapes the landing (the
drone's control path, the detectors, the radio, the deck's servo), as PX4 SITL and AirSim
run it: the world steps on only once every participant has answered the
inputs it was given, so a run is the same on a slow or loaded machine, only slower.

An input stamped s [s, sim time] given to a participant is due by sim time s + latency_s:
before the world runs the physics step that begins at t, every participant has answered
each of its inputs with s + latency_s <= t (an answer stamped s covers every input up to
s; stamps are compared to within `tolerance_s`, the millisecond of MAVLink's
time_boot_ms). The latency is the answer's place in sim time, the same on every machine:
the simulated FC applies a setpoint exactly latency_s after the odometry it answers. A
participant may have its own latency (`latencies`; the radios answer each /clock before
the next step).

A participant takes part from its first answer (nodes start at their own pace). One that
owes an answer for `grace_s` of wall time (a killed node, a stalled link) is dropped,
named and counted, and the world goes on without it; its next answer takes it back.
Thread-safe: answers come from subscriber threads; `wait` runs in the world's thread and
sleeps in select() on the answer pipe and the caller's sockets, never on a timer.
"""
from __future__ import annotations

import contextlib
import math
import os
import select
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field


class LockstepError(ValueError):
    """A setting or a participant name that the lockstep cannot use."""


@dataclass
class Participant:
    name: str
    latency_s: float                      # [s] an input's answer is due this much later
    engaged: bool = False
    answered: float = -math.inf           # [s] the newest input stamp answered
    owed: deque = field(default_factory=deque)   # [s] stamps given, not yet answered
    answers: int = 0
    timeouts: int = 0                     # times it was dropped for silence


class Lockstep:
    def __init__(self, names: Iterable[str], latency_s: float, grace_s: float,
                 tolerance_s: float = 1.5e-3,
                 wall_clock: Callable[[], float] = time.monotonic,
                 latencies: Mapping[str, float] | None = None) -> None:
        """latencies: a participant's own latency [s] where it is not latency_s (one
        whose answer must reach its own subscribers before the world's next output)."""
        latencies = dict(latencies or {})
        for name, value in (("latency_s", latency_s), *latencies.items()):
            if not (math.isfinite(value) and value >= 0.0):
                raise LockstepError(f"lockstep {name}: latency must be finite and >= 0, "
                                    f"got {value}")
        if not (math.isfinite(grace_s) and grace_s > 0.0):
            raise LockstepError(f"lockstep grace_s must be finite and > 0, got {grace_s}")
        self.participants = {name: Participant(name, latencies.pop(name, latency_s))
                             for name in names}
        if latencies:
            raise LockstepError(f"lockstep: latencies for unknown participants "
                                f"{', '.join(latencies)}")
        if not self.participants:
            raise LockstepError("lockstep needs at least one participant")
        self.latency_s = latency_s
        self.grace_s = grace_s
        self.tolerance_s = tolerance_s
        self.clock = wall_clock
        self.waited_s = 0.0                   # [s] wall time spent waiting for answers
        self.waits = 0                        # steps that had to wait
        self._lock = threading.Lock()
        self._wake_r, self._wake_w = os.pipe()
        os.set_blocking(self._wake_r, False)
        os.set_blocking(self._wake_w, False)

    def _get(self, name: str) -> Participant:
        try:
            return self.participants[name]
        except KeyError:
            raise LockstepError(f"lockstep: unknown participant {name!r} (known: "
                                f"{', '.join(self.participants)})") from None

    # -- the two sides ----------------------------------------------------------------------
    def gave(self, name: str, stamp: float) -> None:
        """The world gave `name` an input stamped `stamp` [s]: it is owed an answer."""
        p = self._get(name)
        with self._lock:
            if p.engaged:
                p.owed.append(stamp)

    def answered(self, name: str, stamp: float) -> None:
        """`name` has handled its inputs up to `stamp` [s] (from any thread)."""
        if not math.isfinite(stamp):
            raise LockstepError(f"lockstep: {name} answered a non-finite stamp {stamp}")
        p = self._get(name)
        with self._lock:
            p.answers += 1
            p.answered = max(p.answered, stamp)
            if not p.engaged:
                p.engaged = True
                p.owed.clear()
        with contextlib.suppress(BlockingIOError):   # a full pipe: the world is awake
            os.write(self._wake_w, b"a")

    def owing(self, t: float) -> list[str]:
        """Participants with an answer due by sim time t [s] still missing."""
        late = []
        with self._lock:
            for p in self.participants.values():
                while p.owed and p.owed[0] <= p.answered + self.tolerance_s:
                    p.owed.popleft()
                if p.engaged and p.owed and p.owed[0] + p.latency_s <= t + 1e-9:
                    late.append(p.name)
        return late

    def wait(self, t: float, poll: Callable[[], object] = lambda: None,
             fds: Iterable = ()) -> list[str]:
        """Block until no answer due by sim time t [s] is missing. `poll()` reads answers
        that come another way (the FC's MAVLink socket, among `fds`); it runs first and on
        every wake. Returns the participants dropped for silence (empty when all answered)."""
        start = None
        fds = [self._wake_r, *fds]
        while True:
            poll()
            late = self.owing(t)
            if not late:
                if start is not None:
                    self.waited_s += self.clock() - start
                return []
            now = self.clock()
            if start is None:
                start, self.waits = now, self.waits + 1
            remaining = self.grace_s - (now - start)
            if remaining <= 0.0:
                late = self.owing(t)        # an answer may have come since
                if not late:
                    self.waited_s += now - start
                    return []
                with self._lock:
                    for name in late:
                        p = self.participants[name]
                        p.engaged = False
                        p.owed.clear()
                        p.timeouts += 1
                self.waited_s += now - start
                return late
            select.select(fds, [], [], remaining)
            with contextlib.suppress(BlockingIOError):
                while os.read(self._wake_r, 4096):
                    pass

    def summary(self) -> str:
        """One line for logs and diagnostics."""
        parts = [f"{p.name} {p.answers} answers" + (f", dropped {p.timeouts}x" if p.timeouts
                                                     else "")
                 + ("" if p.engaged else " (not taking part)")
                 for p in self.participants.values()]
        return (f"waited {self.waited_s:.2f} s wall over {self.waits} steps; "
                + "; ".join(parts))

    def close(self) -> None:
        os.close(self._wake_r)
        os.close(self._wake_w)
