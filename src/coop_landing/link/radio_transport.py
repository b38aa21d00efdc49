"""Carriers for radio frames: a serial port for the field (the LoRa modem is a UART
device) and an emulator for simulation with latency, jitter, loss and a bandwidth limit.

Both move bytes; framing and checking are coop_landing.link.radio's. The emulator is
driven by the caller's clock: `send(data, t)` and `receive(t)` take the time [s]. The
radio_link node's two carriers: `UdpEmulated` (the emulator between two processes, UDP on
localhost) and `SerialRadio` (the modem), both with send/flush/receive.
"""
from __future__ import annotations

import contextlib
import heapq
import math
import socket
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


class EmulatedLink:
    """One direction of an emulated radio. Counts what it sent, lost and delivered."""

    def __init__(self, model: LinkModel, seed: int = 0) -> None:
        model.check()
        self.model = model
        self.rng = np.random.default_rng(seed)
        self._queue: list[tuple[float, int, bytes]] = []
        self._air_free_at = 0.0
        self._last_delivery = 0.0
        self._count = 0
        self.sent = self.lost = self.delivered = 0
        self.delays: list[float] = []

    def send(self, data: bytes, t: float) -> None:
        self.sent += 1
        m = self.model
        # The frame occupies the air for its length at the data rate, after earlier ones.
        start = max(t, self._air_free_at)
        on_air = len(data) * 8.0 / m.bandwidth_bps
        self._air_free_at = start + on_air
        if self.rng.random() < m.loss:
            self.lost += 1
            return
        jitter = abs(self.rng.normal(0.0, m.jitter_s)) if m.jitter_s > 0 else 0.0
        arrival = max(start + on_air + m.latency_s + jitter, self._last_delivery)
        self._last_delivery = arrival
        self._count += 1
        heapq.heappush(self._queue, (arrival, self._count, data))
        self.delays.append(arrival - t)

    def receive(self, t: float) -> bytes:
        out = []
        while self._queue and self._queue[0][0] <= t:
            out.append(heapq.heappop(self._queue)[2])
            self.delivered += 1
        return b"".join(out)

    def next_arrival(self) -> float:
        return self._queue[0][0] if self._queue else math.inf


class UdpEmulated:
    """Bytes to a peer over UDP on localhost, each frame delayed/lost by the link model."""

    def __init__(self, model: LinkModel, seed: int, local_port: int, peer_port: int) -> None:
        self.link = EmulatedLink(model, seed=seed)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", local_port))
        self.sock.setblocking(False)
        self.peer = ("127.0.0.1", peer_port)

    def send(self, data: bytes, t: float) -> None:
        self.link.send(data, t)

    def flush(self, t: float) -> None:
        data = self.link.receive(t)
        if data:
            with contextlib.suppress(OSError):   # the other end is not up: the radio loses it
                self.sock.sendto(data, self.peer)

    def receive(self, t: float) -> bytes:
        chunks = []
        while True:
            try:
                chunks.append(self.sock.recv(65536))
            except (BlockingIOError, OSError):
                return b"".join(chunks)


class SerialRadio:
    def __init__(self, port: str, baudrate: int) -> None:
        self.serial = SerialTransport(port, baudrate)

    def send(self, data: bytes, t: float) -> None:
        self.serial.send(data, t)

    def flush(self, t: float) -> None:
        pass

    def receive(self, t: float) -> bytes:
        return self.serial.receive(t)
