"""The radio frame codec (fuzzed), the link emulator's statistics, the UDP emulator's
hold until arrival and the outbox's order."""
import select
import socket

import numpy as np
import pytest

from coop_landing.link.outbox import Outbox, OutboxError
from coop_landing.link.radio import (
    FrameDecoder,
    MessageType,
    Sender,
    crc16,
    encode,
    unwrap_stamp,
)
from coop_landing.link.radio_transport import EmulatedLink, LinkModel, UdpEmulated

STATE = {"p": [1.0, 2.0, 0.6], "v": [1.0, 0.0, 0.0], "heading": 0.1, "deck_pitch": -0.3,
         "deck_roll": 0.0, "deck_pitch_rate": 0.2, "deck_roll_rate": 0.0, "accel_norm": 0.5,
         "lane_remaining_m": 40.0, "deck_pitch_target": -0.3, "position_sigma_m": 1.5,
         "velocity_sigma_m_s": 0.05}
OBS = {"source": 1, "p_rel": [-3.0, 0.1, -2.5], "covariance": [0.1, 0.1, 0.2, 0.0, 0.3, -0.2]}


def _crc16_ccitt_false_bitwise(data: bytes) -> int:
    """The definition, bit by bit: poly 0x1021, init 0xFFFF, no reflection, no final xor."""
    crc = 0xFFFF
    for byte in data:
        crc ^= byte << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def test_crc_check_value_and_definition():
    assert crc16(b"123456789") == 0x29B1          # CRC-16/CCITT-FALSE's check value
    assert crc16(b"") == 0xFFFF
    for data in (bytes(range(200)), b"\x00" * 7, bytes(range(255, 0, -3))):
        assert crc16(data) == _crc16_ccitt_false_bitwise(data)


def test_round_trip_in_any_chunking():
    sender = Sender()
    frames = [sender.frame(MessageType.PLATFORM_STATE, 0.1 * k, STATE) for k in range(5)]
    frames.append(sender.frame(MessageType.RELATIVE_OBSERVATION, 0.55, OBS))
    stream = b"junk" + b"".join(frames)
    decoder = FrameDecoder()
    out = []
    for i in range(0, len(stream), 7):     # 7-byte chunks, as a UART delivers them
        out += decoder.feed(stream[i:i + 7])
    assert [m.kind for m in out] == [MessageType.PLATFORM_STATE] * 5 + [
        MessageType.RELATIVE_OBSERVATION]
    np.testing.assert_allclose(out[0].fields["p"], STATE["p"], rtol=1e-6)
    assert out[0].fields["deck_pitch"] == pytest.approx(-0.3, rel=1e-6)
    assert out[-1].stamp_s == pytest.approx(0.55)
    assert decoder.counts["accepted"] == 6 and decoder.counts["skipped_bytes"] == 4


PLAN = {"plan_sequence": 3, "phi_opt": -0.3, "t_f": 2.7, "touchdown_point": [1, 2, 3],
        "landing": 1}
FIELD_NOW_S = 1_797_085_465.3238      # ROS wall time on a field machine (epoch seconds)


def test_times_survive_field_ros_time():
    """On epoch time a float32 is 128 s coarse and the ms stamp wraps 32 bits: the
    frame's stamp comes back to the millisecond, its time fields to microseconds."""
    t = FIELD_NOW_S
    frame = encode(MessageType.PLAN_SUMMARY, 1, t, {**PLAN, "touchdown_time": t + 2.9041})
    (m,) = FrameDecoder().feed(frame, now_s=t + 0.08)        # 80 ms over the radio
    assert m.stamp_s == pytest.approx(t, abs=5e-4)
    assert m.fields["touchdown_time"] == pytest.approx(t + 2.9041, abs=1e-5)
    assert m.fields["landing"] == 1.0


@pytest.mark.parametrize("lead_s", [-0.3, 0.0, 0.25])
def test_stamp_unwraps_across_the_32_bit_boundary(lead_s):
    """Sender clock just past a multiple of 2**32 ms, receiver before it (or after):
    the nearest value to the receiver's clock is the sender's stamp."""
    wrap_s = (1 << 32) / 1000.0 * 419        # epoch 1.8e9 s is about 419 wraps
    stamp = wrap_s + 0.004
    got = unwrap_stamp(round(stamp * 1000) % (1 << 32), stamp - lead_s)
    assert got == pytest.approx(stamp, abs=1e-3)


def test_replayed_and_out_of_order_frames_are_dropped():
    a = encode(MessageType.PLAN_SUMMARY, 10, 1.0, {"plan_sequence": 3, "phi_opt": -0.3,
               "t_f": 2.7, "touchdown_time": 3.7, "touchdown_point": [1, 2, 3], "landing": 1})
    b = encode(MessageType.PLAN_SUMMARY, 11, 1.1, {"plan_sequence": 4, "phi_opt": -0.3,
               "t_f": 2.6, "touchdown_time": 3.7, "touchdown_point": [1, 2, 3], "landing": 0})
    decoder = FrameDecoder()
    assert len(decoder.feed(b)) == 1
    assert decoder.feed(a) == [] and decoder.counts["out_of_order"] == 1
    assert decoder.feed(b) == [] and decoder.counts["replayed"] == 1
    # Wrap-around: 65535 -> 0 is newer.
    c = encode(MessageType.DECK_COMMAND, 65535, 2.0, {"mode": 2, "pitch_target": -0.3,
               "roll_target": 0.0, "needed_by": 4.0, "plan_sequence": 4})
    d = encode(MessageType.DECK_COMMAND, 0, 2.1, {"mode": 2, "pitch_target": -0.3,
               "roll_target": 0.0, "needed_by": 4.0, "plan_sequence": 4})
    assert len(decoder.feed(c + d)) == 2


def test_encoder_refuses_bad_values_with_the_field_named():
    with pytest.raises(ValueError, match="deck_pitch"):
        encode(MessageType.PLATFORM_STATE, 0, 0.0, {**STATE, "deck_pitch": float("nan")})
    with pytest.raises(ValueError, match="'p' has 2 values"):
        encode(MessageType.PLATFORM_STATE, 0, 0.0, {**STATE, "p": [1.0, 2.0]})


def test_packed_fields_keep_their_step_and_refuse_what_they_cannot_carry():
    """Velocity in mm/s, angles in 0.1 mrad, z^p in mm, its covariance as float16 sigmas
    and int16 correlations: back within half a step; beyond the packing: refused by name."""
    from coop_landing.link.radio import pack_covariance, unpack_covariance
    state = {**STATE, "v": [1.23456, -0.0004, 0.0], "heading": 3.1, "deck_pitch": -0.41234}
    (m,) = FrameDecoder().feed(encode(MessageType.PLATFORM_STATE, 0, 1.0, state))
    np.testing.assert_allclose(m.fields["v"], state["v"], atol=0.5e-3 + 1e-12)
    assert m.fields["heading"] == pytest.approx(3.1, abs=0.5e-4)
    assert m.fields["deck_pitch"] == pytest.approx(-0.41234, abs=0.5e-4)
    np.testing.assert_allclose(m.fields["p"], STATE["p"], rtol=1e-6)      # float32
    A = np.random.default_rng(3).normal(size=(3, 3))
    C = A @ A.T * 1e-3 + 1e-6 * np.eye(3)
    obs = {"source": 1, "p_rel": [-3.0004, 0.1, -2.5], "covariance": pack_covariance(C)}
    (m,) = FrameDecoder().feed(encode(MessageType.RELATIVE_OBSERVATION, 0, 1.0, obs))
    np.testing.assert_allclose(m.fields["p_rel"], obs["p_rel"], atol=0.5e-3 + 1e-12)
    back = unpack_covariance(m.fields["covariance"])
    np.testing.assert_allclose(back, C, rtol=2e-3, atol=1e-3 * np.sqrt(np.outer(np.diag(C),
                                                                             np.diag(C))).max())
    assert np.all(np.linalg.eigvalsh(back) > 0.0)
    with pytest.raises(ValueError, match="'v' value 40.0 is beyond"):
        encode(MessageType.PLATFORM_STATE, 0, 0.0, {**STATE, "v": [40.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="'p_rel'"):
        encode(MessageType.RELATIVE_OBSERVATION, 0, 0.0, {**obs, "p_rel": [50.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="variance <= 0"):
        pack_covariance(np.zeros((3, 3)))


def test_the_downlink_budget_stays_under_80_percent_of_the_air_rate():
    """Offered load at the configured rates (PLATFORM_STATE at radio/platform_state_rate_hz,
    z^p at the upward camera's rate, every frame with its header and CRC) under 80 % of the
    air rate; on the emulator at that load the queueing delay stays bounded (no backlog:
    the last frame of 20 s waits no longer than the first)."""
    from coop_landing.config import load_config
    from coop_landing.link.radio import CRC_SIZE, HEADER_SIZE, STRUCTS
    cfg = load_config()
    radio, cam_hz = cfg.radio, cfg.camera.platform.rate_hz
    state_bytes = HEADER_SIZE + STRUCTS[MessageType.PLATFORM_STATE].size + CRC_SIZE
    obs_bytes = HEADER_SIZE + STRUCTS[MessageType.RELATIVE_OBSERVATION].size + CRC_SIZE
    load = 8 * (state_bytes * radio.platform_state_rate_hz + obs_bytes * cam_hz)
    assert load < 0.8 * radio.bandwidth_bps, (state_bytes, obs_bytes, load)
    link = EmulatedLink(LinkModel(radio.latency_s, 0.0, 0.0, radio.bandwidth_bps))
    state, obs = b"s" * state_bytes, b"o" * obs_bytes
    events = sorted([(k / radio.platform_state_rate_hz, state)
                     for k in range(int(20 * radio.platform_state_rate_hz))]
                    + [(k / cam_hz, obs) for k in range(int(20 * cam_hz))])
    for t, data in events:
        link.send(data, t)
    delays = np.array(link.delays)
    worst_wait = (state_bytes + obs_bytes) * 8 / radio.bandwidth_bps   # one frame ahead
    assert delays.max() <= radio.latency_s + worst_wait + 1e-9
    assert delays[-50:].max() <= delays[:50].max() + 1e-9


def test_fuzz_100k_random_and_mutated_frames():
    rng = np.random.default_rng(11)
    sender = Sender()
    decoder = FrameDecoder()
    good = [sender.frame(MessageType.PLATFORM_STATE, 0.01 * k, STATE) for k in range(50)]
    good_set = set(good)
    accepted_bad_crc = corrupted_but_valid = 0
    for k in range(100_000):
        r = rng.random()
        if r < 0.3:
            data = rng.integers(0, 256, rng.integers(1, 80)).astype(np.uint8).tobytes()
        else:
            frame = bytearray(good[k % len(good)])
            for _ in range(rng.integers(1, 4)):
                i = int(rng.integers(0, len(frame)))
                frame[i] = int(rng.integers(0, 256))
            if r > 0.9:
                frame = frame[: int(rng.integers(1, len(frame)))]   # truncated
            data = bytes(frame)
        for message in decoder.feed(data):
            # Anything accepted is a frame whose CRC matches its bytes...
            raw = message.raw
            if crc16(raw[2:-2]) != int.from_bytes(raw[-2:], "little"):
                accepted_bad_crc += 1
            if raw not in good_set:
                corrupted_but_valid += 1
            assert np.all([np.all(np.isfinite(v)) for v in message.fields.values()])
    assert accepted_bad_crc == 0
    # ...and a corruption passes only when it happens to produce a valid CRC (CRC-16:
    # about 1 in 65 536 of the ~70 000 mutated frames).
    assert corrupted_but_valid <= 5
    assert decoder.counts["bad_crc"] > 30_000
    # A clean frame after all that still gets through.
    fresh = Sender()
    decoder2 = FrameDecoder()
    assert decoder2.feed(fresh.frame(MessageType.PLATFORM_STATE, 1.0, STATE))


def test_emulator_latency_jitter_and_loss_match_their_settings():
    model = LinkModel(latency_s=0.2, jitter_s=0.02, loss=0.1, bandwidth_bps=19200.0)
    link = EmulatedLink(model, seed=3)
    sender = Sender()
    t, received = 0.0, 0
    decoder = FrameDecoder()
    size = len(sender.frame(MessageType.PLATFORM_STATE, 0.0, STATE))
    for k in range(5000):
        t = 0.05 * k                                     # 20 Hz: the air is 51 % busy
        link.send(sender.frame(MessageType.PLATFORM_STATE, t, STATE), t)
        received += len(decoder.feed(link.receive(t)))
    received += len(decoder.feed(link.receive(t + 10.0)))
    loss = link.lost / link.sent
    assert abs(loss - 0.1) < 0.015
    delays = np.array(link.delays)
    airtime = size * 8 / 19200.0
    # |N(0, sigma)| has mean sigma sqrt(2/pi).
    expected = 0.2 + airtime + 0.02 * np.sqrt(2 / np.pi)
    assert abs(delays.mean() - expected) < 0.003
    assert delays.min() >= 0.2 + airtime - 1e-9
    assert received == link.sent - link.lost
    # Bandwidth: frames sent faster than the air can carry queue up.
    slow = EmulatedLink(LinkModel(0.0, 0.0, 0.0, bandwidth_bps=800.0))
    for _ in range(10):
        slow.send(b"x" * 50, 0.0)                        # 0.5 s of air time each
    assert slow.delays[-1] == pytest.approx(5.0)


def free_udp_ports(n: int) -> list[int]:
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
    for s in socks:
        s.bind(("127.0.0.1", 0))
    ports = [s.getsockname()[1] for s in socks]
    for s in socks:
        s.close()
    return ports


def test_udp_emulator_delivers_each_frame_at_its_arrival_in_the_senders_time():
    # No jitter or loss: a frame sent at t arrives at t + air time + latency, and not a
    # moment before, however early the receiver asks; the receiver's clock alone decides.
    model = LinkModel(latency_s=0.05, jitter_s=0.0, loss=0.0, bandwidth_bps=19200.0)
    a_port, b_port = free_udp_ports(2)
    a = UdpEmulated(model, 1, a_port, b_port)
    b = UdpEmulated(model, 2, b_port, a_port)
    try:
        sender = Sender()
        frames = [sender.frame(MessageType.PLATFORM_STATE, t, STATE) for t in (1.0, 1.2)]
        airtime = len(frames[0]) * 8 / 19200.0
        for frame, t in zip(frames, (1.0, 1.2), strict=True):
            a.send(frame, t)
        assert wait_for(b.sock, lambda: b.receive(0.0) == b"" and b.held == 2)
        assert b.receive(1.0 + airtime + 0.05 - 1e-6) == b""
        assert b.receive(1.0 + airtime + 0.05) == frames[0]
        assert b.receive(1.25) == b""
        assert b.receive(1.2 + airtime + 0.05) == frames[1]
        # A datagram without an arrival time, or with a non-finite one, is counted, dropped.
        raw = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        raw.sendto(b"\x01\x02", ("127.0.0.1", b_port))
        raw.sendto(UdpEmulated.ARRIVAL.pack(float("nan")) + frames[0], ("127.0.0.1", b_port))
        raw.close()
        assert wait_for(b.sock, lambda: (b.receive(100.0), b.malformed)[1] == 2)
    finally:
        a.sock.close()
        b.sock.close()


def wait_for(sock, condition, timeout_s: float = 2.0) -> bool:
    """Wake on each datagram at `sock` (the kernel's delivery on loopback) until the
    condition holds; False if it does not within timeout_s of silence."""
    while not condition():
        if not select.select([sock], [], [], timeout_s)[0]:
            return condition()
    return True


def test_outbox_sends_in_the_order_of_measurement_not_of_hearing():
    box = Outbox(hold_s=0.025)
    box.put(1.00, MessageType.PLATFORM_STATE.value, {"n": "state 1.00"})
    box.put(0.99, MessageType.RELATIVE_OBSERVATION.value, {"n": "z^p 0.99"})  # heard late
    box.put(1.01, MessageType.PLATFORM_STATE.value, {"n": "state 1.01"})
    assert box.due(1.0149) == []                         # nothing is 25 ms old yet
    assert [o.message["n"] for o in box.due(1.025)] == ["z^p 0.99", "state 1.00"]
    assert [o.stamp for o in box.due(2.0)] == [1.01]
    assert len(box) == 0
    with pytest.raises(OutboxError, match="non-finite stamp"):
        box.put(float("nan"), 1, {})
    with pytest.raises(OutboxError, match="hold_s"):
        Outbox(-0.01)


def test_emulator_gives_a_frame_the_same_fate_whatever_went_before():
    # A graph's platform radio starts at a sim time that differs run to run; the frames
    # it sent before the landing must not change the jitter or loss of those after.
    model = LinkModel(latency_s=0.05, jitter_s=0.01, loss=0.3, bandwidth_bps=1e9)
    sender = Sender()
    frames = [(1.0 + 0.05 * k, sender.frame(MessageType.PLATFORM_STATE, 1.0 + 0.05 * k,
                                             STATE)) for k in range(40)]
    fates = []
    for warm_up in (0, 7, 23):
        link = EmulatedLink(model, seed=5)
        for k in range(warm_up):
            link.schedule(b"x" * 40, 0.01 * k)
        fates.append([link.schedule(data, t) for t, data in frames])
    assert fates[0] == fates[1] == fates[2]
    assert 3 < sum(f is None for f in fates[0]) < 25        # loss 0.3 of 40 frames
    other = EmulatedLink(model, seed=6)
    assert [other.schedule(data, t) for t, data in frames] != fates[0]


def test_the_runners_radio_counts_a_frame_it_cannot_carry_and_goes_on():
    from coop_landing.config import load_config
    from coop_landing.experiments.radio_pair import RadioPair
    pair = RadioPair(load_config().radio, seed=0, dead_after_s=None)
    pair.to_drone(0.0, MessageType.PLATFORM_STATE, 0.0, {**STATE, "v": [40.0, 0.0, 0.0]})
    pair.to_drone(0.0, MessageType.PLATFORM_STATE, 0.0, STATE)
    assert pair.refused == {"PLATFORM_STATE": 1}
    assert [m.kind for m in pair.at_drone(1.0)] == [MessageType.PLATFORM_STATE]
