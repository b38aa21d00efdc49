"""The emulated radio's outgoing frames, put on the air in the order they were measured.

A radio_link node hears its inputs on several topics (deck state, z^p, plans), each in its
own subscriber thread, so the order it hears them in is the machine's, not the world's.
The air is shared (the link model queues each frame behind the one before), so the order
of sending decides when each frame arrives. The outbox keeps each message with its stamp
[s, the graph's clock] and gives out, at a tick t, those measured by t - hold_s, ordered
by stamp (then message type): every input that old has been heard (lockstep: the world
waits for the nodes upstream), and each is then sent as of its stamp. hold_s must stay
below the link's latency by more than a tick, so that a frame still reaches the other
end after the tick that sent it.
"""
from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from itertools import count


class OutboxError(ValueError):
    """A hold or a stamp the outbox cannot use."""


@dataclass(order=True)
class Outgoing:
    stamp: float                            # [s] when the data was measured
    kind: int                               # link.radio.MessageType value (tie-break)
    order: int                              # heard order (last tie-break)
    message: object = field(compare=False)  # what the caller put


class Outbox:
    def __init__(self, hold_s: float) -> None:
        if not (math.isfinite(hold_s) and hold_s >= 0.0):
            raise OutboxError(f"outbox hold_s must be finite and >= 0, got {hold_s}")
        self.hold_s = hold_s
        self._heap: list[Outgoing] = []
        self._order = count()

    def put(self, stamp: float, kind: int, message: object) -> None:
        if not math.isfinite(stamp):
            raise OutboxError(f"outbox: non-finite stamp {stamp} for message type {kind}")
        heapq.heappush(self._heap, Outgoing(stamp, int(kind), next(self._order), message))

    def due(self, t: float) -> list[Outgoing]:
        """The messages measured by t - hold_s [s], oldest first."""
        out = []
        while self._heap and self._heap[0].stamp <= t - self.hold_s + 1e-9:
            out.append(heapq.heappop(self._heap))
        return out

    def __len__(self) -> int:
        return len(self._heap)
