"""The drone<->platform radio link (the paper's LoRa): a compact binary frame and its codec.

Frame (little-endian):

    sync      2 bytes   0xA5 0x5A
    version   1 byte    FRAME_VERSION
    type      1 byte    MessageType
    sequence  2 bytes   per sender and type, wraps at 2**16
    stamp     4 bytes   sender clock [ms] when the data was measured (not when sent),
                        modulo 2**32: the receiver unwraps it against its own clock
                        (the two clocks agree to well within the 24.8-day half range)
    length    1 byte    payload length
    payload   length bytes, fixed layout per type (float32 fields, SI units); the
              time fields (TIME_FIELDS) are seconds after the frame's stamp, so that
              float32 keeps them to microseconds on any clock (ROS wall time included)
    crc       2 bytes   CRC-16/CCITT-FALSE over version .. payload

The decoder takes bytes in any chunking (a serial port delivers them so), resynchronises
on the sync word, and drops and counts every frame that is truncated, has a bad CRC, a
wrong version, an unknown type, a payload of the wrong size, non-finite numbers, or a
sequence number that is not newer than the last accepted one of its type (replayed or out
of order). It never raises on input.
"""
from __future__ import annotations

import binascii
import enum
import math
import struct
from collections import Counter
from dataclasses import dataclass

import numpy as np

SYNC = b"\xa5\x5a"
FRAME_VERSION = 3        # 2: time fields relative to the stamp, stamp unwrapped; 3: sigmas
HEADER = struct.Struct("<BBHIB")        # version, type, sequence, stamp_ms, length
HEADER_SIZE = len(SYNC) + HEADER.size
CRC_SIZE = 2
MAX_PAYLOAD = 96
# PLATFORM_STATE.lane_remaining_m when the platform knows no landing lane (fields are finite).
LANE_UNKNOWN_M = 1e8
# PLATFORM_STATE.position_sigma_m when the platform has no absolute fix (its position is in
# its own odometry frame): this or more.
POSITION_UNKNOWN_SIGMA_M = 1e8
# Sequence numbers within this distance ahead of the last one count as newer.
SEQUENCE_WINDOW = 1 << 15


class MessageType(enum.IntEnum):
    PLATFORM_STATE = 1
    DECK_COMMAND = 2
    RELATIVE_OBSERVATION = 3
    PLAN_SUMMARY = 4


# Payload layouts: field names and the struct that packs them.
LAYOUTS = {
    MessageType.PLATFORM_STATE: (
        ("p", 3), ("v", 3), ("heading", 1), ("deck_pitch", 1), ("deck_roll", 1),
        ("deck_pitch_rate", 1), ("deck_roll_rate", 1), ("accel_norm", 1),
        ("lane_remaining_m", 1), ("deck_pitch_target", 1), ("position_sigma_m", 1),
        ("velocity_sigma_m_s", 1)),
    MessageType.DECK_COMMAND: (
        ("mode", 1), ("pitch_target", 1), ("roll_target", 1), ("needed_by", 1),
        ("plan_sequence", 1)),
    MessageType.RELATIVE_OBSERVATION: (
        ("source", 1), ("p_rel", 3), ("covariance", 6)),
    MessageType.PLAN_SUMMARY: (
        ("plan_sequence", 1), ("phi_opt", 1), ("t_f", 1), ("touchdown_time", 1),
        ("touchdown_point", 3)),
}
# Absolute times [s] on the sender's clock, sent relative to the frame's stamp.
TIME_FIELDS = frozenset({"needed_by", "touchdown_time"})
STAMP_MODULUS_MS = 1 << 32
STRUCTS = {kind: struct.Struct("<" + "f" * sum(n for _, n in layout))
           for kind, layout in LAYOUTS.items()}


def crc16(data: bytes) -> int:
    """CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF, no reflection, no final xor; check
    value 0x29B1 for b'123456789'): the standard library's binascii.crc_hqx from 0xFFFF."""
    return binascii.crc_hqx(data, 0xFFFF)


@dataclass(frozen=True)
class Message:
    """A decoded frame: type, sequence, sender stamp [s] and the payload fields (floats
    or float arrays, as in LAYOUTS)."""

    kind: MessageType
    sequence: int
    stamp_s: float
    fields: dict
    raw: bytes = b""


def encode(kind: MessageType, sequence: int, stamp_s: float, fields: dict) -> bytes:
    """One frame. Raises ValueError naming the field when a value is missing, of the wrong
    size or not finite (nothing malformed leaves this end)."""
    if not math.isfinite(stamp_s) or stamp_s < 0:
        raise ValueError(f"{kind.name}: stamp {stamp_s} must be finite and >= 0")
    stamp_ms = int(round(stamp_s * 1000))
    values = []
    for name, size in LAYOUTS[kind]:
        if name not in fields:
            raise ValueError(f"{kind.name}: field {name!r} missing")
        v = np.atleast_1d(np.asarray(fields[name], dtype=float))
        if v.size != size:
            raise ValueError(f"{kind.name}: field {name!r} has {v.size} values, expected {size}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{kind.name}: field {name!r} is not finite: {v.tolist()}")
        if name in TIME_FIELDS:
            v = v - stamp_ms / 1000.0
        values.extend(v.tolist())
    payload = STRUCTS[kind].pack(*values)
    body = HEADER.pack(FRAME_VERSION, int(kind), sequence & 0xFFFF,
                       stamp_ms % STAMP_MODULUS_MS, len(payload)) + payload
    return SYNC + body + struct.pack("<H", crc16(body))


def unwrap_stamp(stamp_ms: int, now_s: float | None) -> float:
    """The sender's stamp [s] from its 32-bit millisecond count: the value nearest the
    receiver's clock `now_s` (None: taken as it is, a clock that started near zero)."""
    if now_s is None or not math.isfinite(now_s):
        return stamp_ms / 1000.0
    now_ms = int(round(now_s * 1000))
    behind = (now_ms - stamp_ms) % STAMP_MODULUS_MS
    if behind >= STAMP_MODULUS_MS // 2:
        behind -= STAMP_MODULUS_MS                # the sender's clock is ahead of ours
    return (now_ms - behind) / 1000.0


def _decode_fields(kind: MessageType, payload: bytes, stamp_s: float) -> dict | None:
    values = STRUCTS[kind].unpack(payload)
    if not all(math.isfinite(v) for v in values):
        return None
    out, i = {}, 0
    for name, size in LAYOUTS[kind]:
        out[name] = values[i] if size == 1 else np.array(values[i:i + size])
        if name in TIME_FIELDS:
            out[name] += stamp_s
        i += size
    return out


class FrameDecoder:
    """Stream decoder with per-reason drop counters (`counts`)."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self._last_sequence: dict[MessageType, int] = {}
        self.counts: Counter = Counter()

    def feed(self, data: bytes, now_s: float | None = None) -> list[Message]:
        """Add received bytes; returns the frames completed and accepted. `now_s`, the
        receiver's clock [s], unwraps the 32-bit millisecond stamps (see unwrap_stamp)."""
        self._buffer.extend(data)
        out = []
        while True:
            start = self._buffer.find(SYNC)
            if start < 0:
                # Keep a trailing 0xA5: it may be the first half of a sync word.
                keep = 1 if self._buffer[-1:] == SYNC[:1] else 0
                if len(self._buffer) > keep:
                    self.counts["skipped_bytes"] += len(self._buffer) - keep
                del self._buffer[:len(self._buffer) - keep]
                return out
            if start:
                self.counts["skipped_bytes"] += start
                del self._buffer[:start]
            if len(self._buffer) < HEADER_SIZE:
                return out
            version, kind, sequence, stamp, length = HEADER.unpack_from(self._buffer, 2)
            if length > MAX_PAYLOAD:
                self._drop("bad_length")
                continue
            total = HEADER_SIZE + length + CRC_SIZE
            if len(self._buffer) < total:
                return out      # truncated so far: wait for more bytes
            frame = bytes(self._buffer[:total])
            body = frame[2:-CRC_SIZE]
            (crc,) = struct.unpack_from("<H", frame, total - CRC_SIZE)
            if crc16(body) != crc:
                self._drop("bad_crc")
                continue
            del self._buffer[:total]
            message = self._check(version, kind, sequence, unwrap_stamp(stamp, now_s),
                                  body[HEADER.size:], frame)
            if message is not None:
                out.append(message)

    def _drop(self, reason: str) -> None:
        """Count a bad frame and skip its sync word so the search resumes after it."""
        self.counts[reason] += 1
        del self._buffer[:len(SYNC)]

    def _check(self, version, kind, sequence, stamp_s, payload, frame) -> Message | None:
        if version != FRAME_VERSION:
            self.counts["bad_version"] += 1
            return None
        try:
            kind = MessageType(kind)
        except ValueError:
            self.counts["unknown_type"] += 1
            return None
        if len(payload) != STRUCTS[kind].size:
            self.counts["bad_payload_size"] += 1
            return None
        fields = _decode_fields(kind, payload, stamp_s)
        if fields is None:
            self.counts["non_finite"] += 1
            return None
        last = self._last_sequence.get(kind)
        if last is not None:
            ahead = (sequence - last) & 0xFFFF
            if ahead == 0:
                self.counts["replayed"] += 1
                return None
            if ahead >= SEQUENCE_WINDOW:
                self.counts["out_of_order"] += 1
                return None
        self._last_sequence[kind] = sequence
        self.counts["accepted"] += 1
        return Message(kind, sequence, stamp_s, fields, frame)


def pack_covariance(C: np.ndarray) -> list[float]:
    """Upper triangle (xx, xy, xz, yy, yz, zz) of a symmetric 3x3 matrix."""
    C = np.asarray(C, dtype=float)
    return [C[0, 0], C[0, 1], C[0, 2], C[1, 1], C[1, 2], C[2, 2]]


def unpack_covariance(values) -> np.ndarray:
    xx, xy, xz, yy, yz, zz = (float(v) for v in values)
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


class Sender:
    """Numbers frames per type and encodes them."""

    def __init__(self) -> None:
        self._sequence: Counter = Counter()

    def frame(self, kind: MessageType, stamp_s: float, fields: dict) -> bytes:
        seq = self._sequence[kind]
        self._sequence[kind] = (seq + 1) & 0xFFFF
        return encode(kind, seq, stamp_s, fields)
