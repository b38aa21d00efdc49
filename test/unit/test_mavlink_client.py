"""The MAVLink client against a scripted vehicle on UDP loopback: ENU/FLU out of NED/FRD
on the wire, setpoints converted back, foreign systems and bad values ignored."""
import math
import os

import numpy as np
import pytest

os.environ.setdefault("MAVLINK20", "1")
from pymavlink import mavutil  # noqa: E402

from coop_landing.link.mavlink import MavlinkClient  # noqa: E402

NAN21 = [float("nan")] * 21


@pytest.fixture
def pair():
    vehicle = mavutil.mavlink_connection("udpin:127.0.0.1:0", source_system=1,
                                         source_component=1, dialect="common")
    port = vehicle.port.getsockname()[1]
    client = MavlinkClient(f"udpout:127.0.0.1:{port}", thrust_max_m_s2=2.33 * 9.81)
    client.heartbeat(0.0)                      # lets the vehicle learn our address
    assert vehicle.recv_match(type="HEARTBEAT", blocking=True, timeout=2.0) is not None
    client_port = client.conn.port.getsockname()[1]
    foreign = mavutil.mavlink_connection(f"udpout:127.0.0.1:{client_port}", source_system=7,
                                         source_component=1, dialect="common")
    yield vehicle, client, foreign
    client.close()
    vehicle.close()
    foreign.close()


def receive(client, t=1.0):
    for _ in range(200):
        if client.poll(t):
            return
    raise AssertionError("nothing received")


def test_odometry_arrives_in_enu_flu(pair):
    vehicle, client, _ = pair
    # Level, nose north (NED yaw 0), 1 m north, 2 m east, 3 m up; moving forward at 4 m/s
    # (FRD twist), rolling right at 0.1 rad/s.
    vehicle.mav.odometry_send(1000, 1, 12, 1.0, 2.0, -3.0, [1.0, 0, 0, 0], 4.0, 0.0, 0.0,
                              0.1, 0.0, 0.0, NAN21, NAN21)
    receive(client)
    od = client.odometry
    np.testing.assert_allclose(od.p, [2.0, 1.0, 3.0], atol=1e-6)
    np.testing.assert_allclose(od.v, [0.0, 4.0, 0.0], atol=1e-6)     # northwards in ENU
    np.testing.assert_allclose(od.R[:, 0], [0.0, 1.0, 0.0], atol=1e-6)  # nose north
    np.testing.assert_allclose(od.omega_body, [0.1, 0.0, 0.0], atol=1e-6)


def test_setpoint_goes_out_in_frd_with_normalised_thrust(pair):
    vehicle, client, _ = pair
    client.send_rates_thrust(0.5, np.array([0.1, 0.2, 0.3]), 9.81)
    msg = vehicle.recv_match(type="SET_ATTITUDE_TARGET", blocking=True, timeout=2.0)
    assert (msg.body_roll_rate, msg.body_pitch_rate, msg.body_yaw_rate) == pytest.approx(
        (0.1, -0.2, -0.3))
    assert msg.thrust == pytest.approx(1 / 2.33, rel=1e-6)     # hover at 1 / TWR
    assert msg.type_mask == 128
    with pytest.raises(ValueError):
        client.send_rates_thrust(0.5, np.array([math.nan, 0, 0]), 9.81)


def test_foreign_system_and_non_finite_odometry_are_ignored(pair):
    vehicle, client, foreign = pair
    foreign.mav.odometry_send(1000, 1, 12, 9.0, 9.0, -9.0, [1.0, 0, 0, 0], 0, 0, 0, 0, 0, 0,
                              NAN21, NAN21)
    vehicle.mav.odometry_send(1000, 1, 12, math.nan, 0.0, 0.0, [1.0, 0, 0, 0], 0, 0, 0, 0, 0,
                              0, NAN21, NAN21)
    for _ in range(100):
        client.poll(1.0)
        if client.foreign_messages and client.bad_messages:
            break
    assert client.odometry is None
    assert client.foreign_messages == 1 and client.bad_messages == 1


def drain(client, until, t=1.0):
    for _ in range(200):
        client.poll(t)
        if until():
            return
    raise AssertionError("not received")


def test_odometry_in_other_frames_is_dropped_and_named_once(pair):
    vehicle, client, _ = pair
    for _ in range(3):       # pose in MAV_FRAME_LOCAL_FRD (20): an arbitrary heading
        vehicle.mav.odometry_send(1000, 20, 12, 1.0, 2.0, -3.0, [1.0, 0, 0, 0], 0, 0, 0, 0,
                                  0, 0, NAN21, NAN21)
    drain(client, lambda: sum(client.rejected.values()) == 3)
    assert client.odometry is None
    (reason, count), = client.rejected.items()
    assert count == 3 and "MAV_FRAME_LOCAL_FRD" in reason
    notices = [n for n in client.notices if "LOCAL_FRD" in n.text]
    assert len(notices) == 1 and notices[0].severity == 3            # MAV_SEVERITY_ERROR


def test_twist_in_the_local_frame_is_read_as_such(pair):
    vehicle, client, _ = pair
    yaw = math.pi / 2        # nose east; moving north at 4 m/s, given in LOCAL_NED (1)
    q = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    vehicle.mav.odometry_send(1000, 1, 1, 0.0, 0.0, -3.0, q, 4.0, 0.0, 0.0, 0, 0, 0,
                              NAN21, NAN21)
    drain(client, lambda: client.odometry is not None)
    np.testing.assert_allclose(client.odometry.v, [0.0, 4.0, 0.0], atol=1e-6)


def test_reset_counter_change_is_counted_and_said(pair):
    vehicle, client, _ = pair
    for counter in (4, 4, 5):
        vehicle.mav.odometry_send(1000, 1, 12, 0.0, 0.0, -3.0, [1.0, 0, 0, 0], 0, 0, 0, 0, 0,
                                  0, NAN21, NAN21, counter)
    drain(client, lambda: client.odometry_resets == 1)
    (notice,) = [n for n in client.notices if "reset_counter" in n.text]
    assert "4 -> 5" in notice.text and notice.severity == 4          # MAV_SEVERITY_WARNING


def test_statustext_and_command_acks_become_named_notices(pair):
    vehicle, client, _ = pair
    vehicle.mav.statustext_send(4, b"Arming denied: throttle above center")
    vehicle.mav.command_ack_send(176, 1)      # MAV_CMD_DO_SET_MODE, MAV_RESULT_TEMPORARILY_REJECTED
    drain(client, lambda: len(client.notices) == 2)
    texts = [(n.severity, n.text) for n in client.notices]
    assert (4, "FCU: Arming denied: throttle above center") in texts
    assert (4, "MAV_CMD_DO_SET_MODE: MAV_RESULT_TEMPORARILY_REJECTED") in texts


def request_sent_at(vehicle, t):
    """The client's TIMESYNC request of time t (the fixture's heartbeat at 0 sent one too)."""
    for _ in range(10):
        req = vehicle.recv_match(type="TIMESYNC", blocking=True, timeout=2.0)
        assert req is not None and req.tc1 == 0
        if req.ts1 == int(round(t * 1e9)):
            return req
    raise AssertionError(f"no TIMESYNC request of {t} s")


def test_timesync_stamps_odometry_on_our_clock(pair):
    """The vehicle's clock is 100 s behind ours: once TIMESYNC has answered, odometry
    carries the vehicle's measurement time on our clock, not its arrival time."""
    vehicle, client, _ = pair
    behind = 100.0
    t = 200.0
    for _ in range(5):
        client.heartbeat(t)                    # sends TIMESYNC(0, t) while no offset
        req = request_sent_at(vehicle, t)
        vehicle.mav.timesync_send(int((t + 0.002 - behind) * 1e9), req.ts1)
        answers = client.timesync.answers
        drain(client, lambda n=answers: client.timesync.answers > n, t=t + 0.004)
        t += 0.1
    assert client.timesync.offset_s == pytest.approx(behind, abs=1e-6)
    measured = t - 0.030                           # 30 ms before it arrives
    vehicle.mav.odometry_send(int((measured - behind) * 1e6), 1, 12, 0.0, 0.0, -3.0,
                              [1.0, 0, 0, 0], 0, 0, 0, 0, 0, 0, NAN21, NAN21)
    drain(client, lambda: client.odometry is not None, t=t)
    assert client.odometry.t == pytest.approx(measured, abs=1e-5)


def test_timesync_ignores_slow_and_foreign_answers_and_answers_the_vehicle(pair):
    vehicle, client, _ = pair
    client.heartbeat(10.0)
    req = request_sent_at(vehicle, 10.0)
    vehicle.mav.timesync_send(123, req.ts1)                 # answered 0.5 s later: too slow
    vehicle.mav.timesync_send(456, req.ts1 + 17)            # not one of our requests
    vehicle.mav.timesync_send(0, 777)                       # the vehicle syncing to us
    drain(client, lambda: client.timesync.answers == 1 and client.timesync.too_slow == 1,
          t=10.5)
    assert client.timesync.offset_s is None
    answer = vehicle.recv_match(type="TIMESYNC", blocking=True, timeout=2.0)
    assert answer.ts1 == 777 and answer.tc1 == int(10.5e9)


def test_timesync_follows_a_clock_step():
    from coop_landing.link.timesync import TimeSync
    ts = TimeSync()
    for k in range(5):                          # vehicle 100 s behind, 2 ms round trips
        t = 10.0 + k
        ts1 = ts.request(t)
        assert ts.on_answer(t + 0.002, int((t + 0.001 - 100.0) * 1e9), ts1)
    assert ts.offset_s == pytest.approx(100.0, abs=1e-6) and ts.steps == 0
    t = 20.0                                    # our clock stepped 3 s forward (NTP)
    ts1 = ts.request(t)
    assert ts.on_answer(t + 0.002, int((t + 0.001 - 103.0) * 1e9), ts1)
    assert ts.offset_s == pytest.approx(103.0, abs=1e-6) and ts.steps == 1
    assert ts.request(5.0) is not None           # and back: requests go on at once


def test_acks_meant_for_another_station_are_not_ours(pair):
    vehicle, client, _ = pair
    vehicle.mav.command_ack_send(176, 4, 0, 0, 255, 190)    # for a ground station (255)
    vehicle.mav.command_ack_send(176, 0)                    # broadcast: ours
    drain(client, lambda: 176 in client.acks)
    assert client.acks[176] == 0
    assert [n.text for n in client.notices] == ["MAV_CMD_DO_SET_MODE: MAV_RESULT_ACCEPTED"]


def test_touchdown_disarm_is_forced_retried_and_stops_once_disarmed(pair):
    from coop_landing.link.mavlink import PX4_MAIN_OFFBOARD, TouchdownDisarm

    vehicle, client, _ = pair
    disarm = TouchdownDisarm(client, retry_s=0.5, attempts=3)
    client.status.armed, client.status.main_mode = True, PX4_MAIN_OFFBOARD
    disarm.tick(0.0, motors_cut=False)
    assert disarm.requests == 0                      # flying: never
    disarm.tick(1.0, motors_cut=True)                # the cut begins, armed in OFFBOARD
    msg = vehicle.recv_match(type="COMMAND_LONG", blocking=True, timeout=2.0)
    assert msg.command == mavutil.mavlink.MAV_CMD_COMPONENT_ARM_DISARM
    assert (msg.param1, msg.param2) == (0.0, 21196.0)   # disarm, PX4's force
    disarm.tick(1.2, motors_cut=True)
    assert disarm.requests == 1                      # not before retry_s
    disarm.tick(1.5, motors_cut=True)
    assert disarm.requests == 2
    client.status.armed = False                      # the heartbeat says disarmed
    disarm.tick(2.0, motors_cut=True)
    client.status.armed = True                       # a pilot re-arms; cut setpoints go on
    for k in range(10):
        disarm.tick(2.5 + k, motors_cut=True)
    assert disarm.requests == 2                      # never again


def test_touchdown_disarm_only_for_a_cut_that_begins_in_offboard_and_gives_up(pair):
    from coop_landing.link.mavlink import PX4_MAIN_OFFBOARD, TouchdownDisarm

    _, client, _ = pair
    disarm = TouchdownDisarm(client, retry_s=0.5, attempts=3)
    client.status.armed, client.status.main_mode = True, 0     # a pilot's mode
    for k in range(5):
        disarm.tick(float(k), motors_cut=True)
    assert disarm.requests == 0
    client.status.main_mode = PX4_MAIN_OFFBOARD                # OFFBOARD mid-cut: no
    disarm.tick(6.0, motors_cut=True)
    assert disarm.requests == 0
    disarm.tick(7.0, motors_cut=False)
    for k in range(10):                                        # a new cut; the FC refuses
        disarm.tick(8.0 + k, motors_cut=True)
    assert disarm.requests == 3                                # attempts, then gives up
