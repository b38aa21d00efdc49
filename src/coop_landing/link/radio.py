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
    payload   length bytes, fixed layout per type (SI units), each field packed as
              LAYOUTS says: float32 (f), float16 (e), or an integer count of a fixed step
              (h: int16, H: uint16, B: uint8; e.g. velocity in mm/s); a value the
              packing cannot carry (out of its range) is refused by name at the sender;
              the time fields (TIME_FIELDS) are seconds after the frame's stamp, so that
              float32 keeps them to microseconds on any clock (ROS wall time included).
              The packing keeps the downlink's offered load (PLATFORM_STATE at
              radio/platform_state_rate_hz, RELATIVE_OBSERVATION at the upward camera's
              30 Hz) under 80 % of the 19.2 kbit/s air rate (docs/RESULTS.md, session 15),
              and the uplink's (PLAN_SUMMARY at each replan, SERVO_AID at
              radio/servo_aid_rate_hz) too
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
FRAME_VERSION = 6        # 2: time fields relative to the stamp; 3: sigmas; 4: packed fields;
                         # 5: PLAN_SUMMARY.landing; 6: SERVO_AID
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
    SERVO_AID = 5


MM, MRAD = 1e-3, 1e-4                   # [m] and [rad] steps of the integer fields
CORRELATION = 1.0 / 32767.0


@dataclass(frozen=True)
class Field:
    """One payload field: its name, how many values, their struct codes (one per value) and,
    for the integer codes, the step one count stands for (None: a float code)."""

    name: str
    size: int
    codes: str
    step: tuple[float, ...] | None = None

    @classmethod
    def of(cls, name: str, size: int, code: str, step: float | None = None) -> Field:
        return cls(name, size, code * size, None if step is None else (step,) * size)


# Payload layouts. RELATIVE_OBSERVATION's covariance travels as the three standard
# deviations (float16) and the three correlations xy, xz, yz (pack_covariance).
LAYOUTS = {
    MessageType.PLATFORM_STATE: (
        Field.of("p", 3, "f"), Field.of("v", 3, "h", MM), Field.of("heading", 1, "h", MRAD),
        Field.of("deck_pitch", 1, "h", MRAD), Field.of("deck_roll", 1, "h", MRAD),
        Field.of("deck_pitch_rate", 1, "h", MM), Field.of("deck_roll_rate", 1, "h", MM),
        Field.of("accel_norm", 1, "e"), Field.of("lane_remaining_m", 1, "f"),
        Field.of("deck_pitch_target", 1, "h", MRAD), Field.of("position_sigma_m", 1, "f"),
        Field.of("velocity_sigma_m_s", 1, "e")),
    MessageType.DECK_COMMAND: (
        Field.of("mode", 1, "f"), Field.of("pitch_target", 1, "f"),
        Field.of("roll_target", 1, "f"), Field.of("needed_by", 1, "f"),
        Field.of("plan_sequence", 1, "f")),
    MessageType.RELATIVE_OBSERVATION: (
        Field.of("source", 1, "B", 1.0), Field.of("p_rel", 3, "h", MM),
        Field("covariance", 6, "eeehhh", (1.0, 1.0, 1.0) + (CORRELATION,) * 3)),
    MessageType.PLAN_SUMMARY: (
        Field.of("plan_sequence", 1, "f"), Field.of("phi_opt", 1, "f"), Field.of("t_f", 1, "f"),
        Field.of("touchdown_time", 1, "f"), Field.of("touchdown_point", 3, "f"),
        Field.of("landing", 1, "B", 1.0)),     # 1: the plan ends on the deck; 0: a hold
    # The drone's camera for the deck's visual servo (platform/servo_aid.py), in the AGV's
    # yaw frame: its position from the deck centre, its velocity relative to the deck, its
    # attitude (quaternion x, y, z, w) and its angular velocity in its own frame.
    MessageType.SERVO_AID: (
        Field.of("p_cam", 3, "e"), Field.of("v_rel", 3, "h", MM),
        Field.of("q_cam", 4, "h", CORRELATION), Field.of("omega_cam", 3, "e")),
}
# Absolute times [s] on the sender's clock, sent relative to the frame's stamp.
TIME_FIELDS = frozenset({"needed_by", "touchdown_time"})
STAMP_MODULUS_MS = 1 << 32
STRUCTS = {kind: struct.Struct("<" + "".join(f.codes for f in layout))
           for kind, layout in LAYOUTS.items()}
INTEGER_RANGE = {"h": (-32768, 32767), "H": (0, 65535), "B": (0, 255)}
FLOAT16_MAX = 65504.0


def _pack_values(kind: MessageType, field: Field, v: np.ndarray) -> list:
    """The struct values of one field, or ValueError naming it when the packing cannot
    carry a value."""
    out = []
    for i, (code, x) in enumerate(zip(field.codes, v.tolist(), strict=False)):
        if code in INTEGER_RANGE:
            count = round(x / field.step[i])
            lo, hi = INTEGER_RANGE[code]
            if not lo <= count <= hi:
                raise ValueError(f"{kind.name}: field {field.name!r} value {x} is beyond what "
                                 f"its packing carries ({lo * field.step[i]:g} to "
                                 f"{hi * field.step[i]:g})")
            out.append(count)
        elif code == "e" and abs(x) > FLOAT16_MAX:
            raise ValueError(f"{kind.name}: field {field.name!r} value {x} is beyond float16")
        else:
            out.append(x)
    return out


def _unpack_values(field: Field, values) -> list[float]:
    if field.step is None:
        return [float(x) for x in values]
    return [float(x) * step if code in INTEGER_RANGE else float(x)
            for code, x, step in zip(field.codes, values, field.step, strict=False)]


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
    for field in LAYOUTS[kind]:
        name, size = field.name, field.size
        if name not in fields:
            raise ValueError(f"{kind.name}: field {name!r} missing")
        v = np.atleast_1d(np.asarray(fields[name], dtype=float))
        if v.size != size:
            raise ValueError(f"{kind.name}: field {name!r} has {v.size} values, expected {size}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{kind.name}: field {name!r} is not finite: {v.tolist()}")
        if name in TIME_FIELDS:
            v = v - stamp_ms / 1000.0
        values.extend(_pack_values(kind, field, v))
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
    for field in LAYOUTS[kind]:
        v = _unpack_values(field, values[i:i + field.size])
        out[field.name] = v[0] if field.size == 1 else np.array(v)
        if field.name in TIME_FIELDS:
            out[field.name] += stamp_s
        i += field.size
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
    """A symmetric 3x3 covariance as it travels: the standard deviations (x, y, z) and the
    correlations (xy, xz, yz). ValueError on a negative variance."""
    C = np.asarray(C, dtype=float)
    d = np.diag(C)
    if not np.all(d > 0.0):
        raise ValueError(f"covariance has a variance <= 0: {d.tolist()}")
    s = np.sqrt(d)
    r = [C[0, 1] / (s[0] * s[1]), C[0, 2] / (s[0] * s[2]), C[1, 2] / (s[1] * s[2])]
    return s.tolist() + [float(np.clip(c, -1.0, 1.0)) for c in r]


def unpack_covariance(values) -> np.ndarray:
    """pack_covariance's inverse."""
    sx, sy, sz, rxy, rxz, ryz = (float(v) for v in values)
    return np.array([[sx * sx, rxy * sx * sy, rxz * sx * sz],
                     [rxy * sx * sy, sy * sy, ryz * sy * sz],
                     [rxz * sx * sz, ryz * sy * sz, sz * sz]])


class Sender:
    """Numbers frames per type and encodes them."""

    def __init__(self) -> None:
        self._sequence: Counter = Counter()

    def frame(self, kind: MessageType, stamp_s: float, fields: dict) -> bytes:
        seq = self._sequence[kind]
        self._sequence[kind] = (seq + 1) & 0xFFFF
        return encode(kind, seq, stamp_s, fields)
