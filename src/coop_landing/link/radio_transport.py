"""Carriers for radio frames: a serial port for the field (the LoRa modem is a UART
device) and an emulator for simulation with latency, jitter, loss and a bandwidth limit.

Both move bytes; framing and checking are coop_landing.link.radio's. The emulator is
driven by the caller's clock: `send(data, t)` and `receive(t)` take the time [s]. The
radio_link node's two carriers: `UdpEmulated` (the emulator between two processes, UDP on
localhost) and `SerialRadio` (the modem), both with send/receive.
"""
from __future__ import annotations

import contextlib
import heapq
import math
import socket
import struct
from dataclasses import dataclass

import numpy as np


class SerialTransport:
    """A serial port opened non-blocking with pyserial ('/dev/ttyUSB0', 57600)."""

    def __init__(self, port: str, baudrate: int) -> None:
        import serial  # only the field needs pyserial

        try:
            self._serial = serial.Serial(port, baudrate, timeout=0, write_timeout=0.05)
        except (serial.SerialException, ValueError) as exc:
            raise OSError(f"cannot open radio serial port {port} at {baudrate} baud: "
                          f"{exc}") from None

    def send(self, data: bytes, t: float = 0.0) -> None:
        self._serial.write(data)

    def receive(self, t: float = 0.0) -> bytes:
        waiting = self._serial.in_waiting
        return self._serial.read(waiting) if waiting else b""

    def close(self) -> None:
        self._serial.close()


@dataclass(frozen=True)
class LinkModel:
    """latency_s: one-way delay [s]; jitter_s: its standard deviation [s] (delays never go
    below zero and frames are not reordered, as on a serial radio); loss: probability a
    frame is lost; bandwidth_bps: air data rate [bit/s], frames queue behind each other."""

    latency_s: float
    jitter_s: float
    loss: float
    bandwidth_bps: float

    def check(self) -> None:
        if not (self.latency_s >= 0 and self.jitter_s >= 0 and 0 <= self.loss <= 1
                and self.bandwidth_bps > 0):
            raise ValueError(f"invalid radio link model {self}")


class ArrivalQueue:
    """Frames waiting for their arrival time [s], given out in arrival order."""

    def __init__(self) -> None:
        self._heap: list[tuple[float, int, bytes]] = []
        self._count = 0

    def push(self, arrival: float, data: bytes) -> None:
        self._count += 1
        heapq.heappush(self._heap, (arrival, self._count, data))

    def pop_due(self, t: float) -> list[bytes]:
        out = []
        while self._heap and self._heap[0][0] <= t:
            out.append(heapq.heappop(self._heap)[2])
        return out

    def __len__(self) -> int:
        return len(self._heap)


class EmulatedLink:
    """One direction of an emulated radio. Counts what it sent, lost and delivered.

    A frame's loss and jitter are drawn from a generator seeded by the link's seed, the
    send time [us] and the frame's length: the same frame sent at the same time draws the
    same loss and jitter however many frames went before it (a graph's nodes start at sim
    times that differ run to run; the in-process runner sends from t = 0). Its arrival
    still depends on the frames just before it, which hold the air and keep the order."""

    def __init__(self, model: LinkModel, seed: int = 0) -> None:
        model.check()
        self.model = model
        self.seed = seed
        self._queue = ArrivalQueue()
        self._air_free_at = 0.0
        self._last_delivery = 0.0
        self.sent = self.lost = self.delivered = 0
        self.delays: list[float] = []

    def send(self, data: bytes, t: float) -> None:
        arrival = self.schedule(data, t)
        if arrival is not None:
            self._queue.push(arrival, data)

    def schedule(self, data: bytes, t: float) -> float | None:
        """[s] when a frame sent at t arrives at the other end, or None: lost."""
        self.sent += 1
        m = self.model
        # The frame occupies the air for its length at the data rate, after earlier ones.
        start = max(t, self._air_free_at)
        on_air = len(data) * 8.0 / m.bandwidth_bps
        self._air_free_at = start + on_air
        rng = np.random.default_rng((self.seed, round(t * 1e6) % 2 ** 63, len(data)))
        if rng.random() < m.loss:
            self.lost += 1
            return None
        jitter = abs(rng.normal(0.0, m.jitter_s)) if m.jitter_s > 0 else 0.0
        arrival = max(start + on_air + m.latency_s + jitter, self._last_delivery)
        self._last_delivery = arrival
        self.delays.append(arrival - t)
        return arrival

    def receive(self, t: float) -> bytes:
        out = self._queue.pop_due(t)
        self.delivered += len(out)
        return b"".join(out)


class UdpEmulated:
    """Bytes to a peer over UDP on localhost, each frame delayed/lost by the link model.

    The sender works out when a frame arrives (the link model: air time, latency, jitter,
    loss) and sends it at once, its arrival time [s, the graph's clock] ahead of it; the
    receiver holds each frame until its own clock reaches that time. Delivery is then
    fixed in sim time by what was sent as of when, whenever either process ran."""

    ARRIVAL = struct.Struct("<d")

    def __init__(self, model: LinkModel, seed: int, local_port: int, peer_port: int) -> None:
        self.link = EmulatedLink(model, seed=seed)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", local_port))
        self.sock.setblocking(False)
        self.peer = ("127.0.0.1", peer_port)
        self._held = ArrivalQueue()
        self.malformed = 0                  # datagrams too short to carry an arrival time

    def send(self, data: bytes, t: float) -> None:
        arrival = self.link.schedule(data, t)
        if arrival is not None:
            with contextlib.suppress(OSError):   # the other end is not up: the radio loses it
                self.sock.sendto(self.ARRIVAL.pack(arrival) + data, self.peer)

    def receive(self, t: float) -> bytes:
        """The frames that have arrived by t [s], in order of arrival."""
        while True:
            try:
                datagram = self.sock.recv(65536)
            except (BlockingIOError, OSError):
                break
            if len(datagram) <= self.ARRIVAL.size:
                self.malformed += 1
                continue
            (arrival,) = self.ARRIVAL.unpack_from(datagram)
            if not math.isfinite(arrival):
                self.malformed += 1
                continue
            self._held.push(arrival, datagram[self.ARRIVAL.size:])
        return b"".join(self._held.pop_due(t))

    @property
    def held(self) -> int:
        """Frames received, not yet arrived."""
        return len(self._held)


class SerialRadio:
    def __init__(self, port: str, baudrate: int) -> None:
        self.serial = SerialTransport(port, baudrate)

    def send(self, data: bytes, t: float) -> None:
        self.serial.send(data, t)

    def receive(self, t: float) -> bytes:
        return self.serial.receive(t)
