"""Flights through the whole field path: controller -> pymavlink -> UDP -> simulated FC
-> PyBullet, and PX4's offboard-loss failsafe seen from the MAVLink side."""
import numpy as np
import pytest

from coop_landing.control.offboard import Reference
from coop_landing.link.mavlink import HandshakePhase
from coop_landing.planning.primitives import generate
from coop_landing.sim.flight_controller import FCMode

START = np.array([-5.0, 0.0, 5.0])


@pytest.mark.parametrize("airframe", ["paper", "iris"])
def test_hover_10_s_drifts_less_than_5_cm(flight_at, airframe):
    f = flight_at(START, airframe)
    f.loop.start(f.vehicle.t)
    f.fly(2.0, lambda t: Reference.hold(START))
    assert f.loop.handshake.phase is HandshakePhase.DONE, f.loop.handshake.reason
    assert f.client.status.offboard and f.client.status.armed
    samples = f.fly(10.0, lambda t: Reference.hold(START))
    drift = max(np.linalg.norm(p - START) for _, p, _ in samples)
    assert drift < 0.05, f"drift {drift:.4f} m"
    # What the client sees over MAVLink is the truth, converted back to ENU.
    np.testing.assert_allclose(f.client.odometry.p, f.world.quad_state().p, atol=0.02)
    # TIMESYNC against the simulated FC, which runs on the same (sim) clock: offset 0 to
    # within half a round trip (the FC answers at once, the client reads it at its next
    # 100 Hz tick: a round trip of 1-2 physics steps).
    ts = f.client.timesync
    assert ts.answers >= 10 and ts.rtt_s <= 0.0105
    assert abs(ts.offset_s) <= ts.rtt_s / 2 + 1e-6


def test_hover_on_rtk_odometry_holds_within_its_error(flight_at):
    """With the default estimator error (rtk: 2 cm slow error, a slow drift), the drone
    holds the odometry's point: the truth stays within a few of those centimetres, and the
    odometry it sees differs from the truth by the model's error, not more."""
    f = flight_at(START, odometry="rtk")
    f.loop.start(f.vehicle.t)
    f.fly(2.0, lambda t: Reference.hold(START))
    samples = f.fly(10.0, lambda t: Reference.hold(START))
    drift = max(np.linalg.norm(p - START) for _, p, _ in samples)
    seen = np.linalg.norm(f.client.odometry.p - f.world.quad_state().p)
    assert drift < 0.12, f"drift {drift:.4f} m"
    assert 0.002 < seen < 0.12, f"odometry off the truth by {seen:.4f} m"


def test_gps_resets_reach_the_client_as_reset_counter_changes(flight_at):
    """An estimator reset (gps mode, here every ~1 s) moves ODOMETRY.reset_counter; the
    client counts each change and logs it (link/mavlink.py)."""
    import dataclasses

    from coop_landing.sim.odometry_error import OdometryError

    f = flight_at(START, odometry="gps")
    gps = dataclasses.replace(f.vehicle.fc.cfg.odometry_gps, reset_interval_s=1.0)
    f.vehicle.fc.odometry_error = OdometryError(gps, np.random.default_rng(3))
    f.loop.start(f.vehicle.t)
    f.fly(6.0, lambda t: Reference.hold(START))
    resets = f.vehicle.fc.odometry_error.resets
    assert resets >= 3
    assert f.client.odometry_resets in (resets, resets - 1)   # the first sample sets it


def test_tracks_a_5_m_s2_min_jerk_primitive(flight_at):
    f = flight_at(START)
    f.loop.start(f.vehicle.t)
    f.fly(2.0, lambda t: Reference.hold(START))
    t0 = f.vehicle.t
    # Rest to rest, 6 m forward and 2 m down in 2.7 s: peak acceleration 5.0 m/s^2.
    prim = generate(START, np.zeros(3), np.zeros(3), START + [6.0, 0.0, -2.0], np.zeros(3),
                    np.zeros(3), 2.7)
    ts = np.linspace(0, 2.7, 271)
    peak = np.linalg.norm(prim.acceleration(ts)[0], axis=1).max()
    assert 4.9 < peak < 5.1

    def ref(t):
        tau = min(max(t - t0, 0.0), 2.7)
        return Reference(prim.position(tau)[0, 0], prim.velocity(tau)[0, 0],
                         prim.acceleration(tau)[0, 0], prim.jerk(tau)[0, 0])

    samples = f.fly(3.5, ref)
    errors = np.array([np.linalg.norm(p - r) for _, p, r in samples])
    rms = float(np.sqrt(np.mean(errors**2)))
    assert rms < 0.10, f"RMS tracking error {rms:.3f} m"


def test_offboard_loss_holds_then_lands(flight_at):
    f = flight_at(START)
    f.loop.start(f.vehicle.t)
    f.fly(2.0, lambda t: Reference.hold(START))
    assert f.client.status.offboard
    stop = f.vehicle.t
    # The setpoint stream stops; the client keeps listening.
    samples = f.fly(1.5, lambda t: Reference.hold(START), send=False)
    status = f.client.status
    assert status.holding, f"main {status.main_mode} sub {status.sub_mode}"
    assert any("offboard lost" in text for _, text in status.statustext)
    held = [p for t, p, _ in samples if t > stop + 0.6]
    assert max(np.linalg.norm(p - START) for p in held) < 0.3
    # After hold_before_land_s the FC lands by itself and disarms on the ground.
    f.fly(12.0, lambda t: Reference.hold(START), send=False)
    status = f.client.status
    assert not status.armed
    assert status.landed_state == 1       # MAV_LANDED_STATE_ON_GROUND
    assert f.vehicle.fc.mode is FCMode.IDLE
    assert f.client.odometry.p[2] < 0.2


def test_lockstep_setpoint_takes_effect_exactly_its_latency_after_its_stamp(flight_at):
    """sim/lockstep.py: the FC applies a setpoint at stamp + latency in sim time, whenever
    it arrives, and tells who listens which stamp came in."""
    f = flight_at(START)
    fc, dt = f.vehicle.fc, f.world.dt
    latency = 1.5 * dt
    fc.setpoint_latency_s = latency
    heard = []
    fc.setpoint_listeners.append(heard.append)
    f.vehicle.advance(dt)
    stamp = f.vehicle.t
    f.client.send_rates_thrust(stamp, np.array([0.0, 0.3, 0.0]), 9.0)
    f.vehicle.advance(2 * dt)               # arrived; steps at stamp, stamp + dt: not due
    assert heard and abs(heard[0] - stamp) <= 1e-3
    assert fc.setpoint_rates[1] == 0.0
    f.vehicle.advance(dt)                   # the step at stamp + 2 dt >= stamp + latency
    assert fc.setpoint_rates[1] == pytest.approx(0.3, abs=1e-6)
    assert fc.setpoint_time == pytest.approx(stamp + 2 * dt, abs=1e-9)
    assert fc.odometry_sent_t is not None and fc.odometry_sent_t <= f.vehicle.t


def test_the_pilots_switch_to_offboard_needs_the_setpoint_stream(flight_at):
    """PX4 refuses OFFBOARD from the RC switch while no setpoints stream; with them it
    enters."""
    f = flight_at(START)
    fc = f.vehicle.fc
    f.vehicle.advance(0.5)
    assert fc.mode is FCMode.HOLD
    assert not fc.pilot_switch(FCMode.OFFBOARD)
    assert fc.mode is FCMode.HOLD
    f.fly(0.3, lambda t: Reference.hold(START))      # the stream, no handshake
    assert fc.pilot_switch(FCMode.OFFBOARD)
    assert fc.mode is FCMode.OFFBOARD


def test_odometry_streams_30_hz_until_the_companion_asks_for_more(flight_at):
    """PX4's Onboard link: ODOMETRY at 30 Hz by default; SET_MESSAGE_INTERVAL sets it and is
    acknowledged by name; other messages and 'off' are refused."""
    from coop_landing.link.mavlink import RateRequest, mav, result_name

    f = flight_at(START)
    stamps = []
    f.client.odometry_listeners.append(lambda od: stamps.append(od.t))

    def rate_over(seconds):
        del stamps[:]
        f.fly(seconds, lambda t: Reference.hold(START), send=False)
        return (len(stamps) - 1) / (stamps[-1] - stamps[0])

    f.client.heartbeat(f.vehicle.t)                             # the FC hears the client
    f.fly(0.2, lambda t: Reference.hold(START), send=False)
    assert rate_over(1.0) == pytest.approx(30.0, abs=1.0)
    request = RateRequest(f.client, 120.0)
    request.tick(f.vehicle.t)
    f.fly(0.1, lambda t: Reference.hold(START), send=False)
    assert request.tick(f.vehicle.t) == "MAV_RESULT_ACCEPTED" and request.accepted
    assert rate_over(1.0) == pytest.approx(120.0, abs=2.0)
    f.client.set_message_interval(mav.MAVLINK_MSG_ID_ATTITUDE, 50.0)
    f.fly(0.1, lambda t: Reference.hold(START), send=False)
    assert result_name(f.client.acks[mav.MAV_CMD_SET_MESSAGE_INTERVAL]) == \
        "MAV_RESULT_UNSUPPORTED"
    f.client._command(mav.MAV_CMD_SET_MESSAGE_INTERVAL, float(mav.MAVLINK_MSG_ID_ODOMETRY), -1.0)
    f.fly(0.1, lambda t: Reference.hold(START), send=False)
    assert result_name(f.client.acks[mav.MAV_CMD_SET_MESSAGE_INTERVAL]) == "MAV_RESULT_DENIED"
    assert rate_over(0.5) == pytest.approx(120.0, abs=3.0)          # unchanged
