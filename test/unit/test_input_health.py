"""A node's inputs as a diagnostic level (ros/input_health.py): rate, stamp age, silence,
drops; a topic not heard from yet is not an error."""
from coop_landing.config import load_config
from coop_landing.ros.input_health import ERROR, OK, WARN, InputHealth
from coop_landing.ros.node import input_expectations


def fed(rate_hz, seconds, expect=100.0, age=0.0, max_age=None, start=0.0):
    h = InputHealth()
    h.expect("odometry", expect, max_age)
    n = int(rate_hz * seconds)
    for i in range(n):
        t = start + i / rate_hz
        h.arrived("odometry", t, t - age)
    return h, start + (n - 1) / rate_hz


def test_at_its_rate_it_is_ok():
    h, t = fed(100.0, 3.0)
    level, message, values = h.verdict(t)
    assert (level, message) == (OK, "inputs OK")
    assert values["odometry rate"].startswith("100.0 Hz")


def test_slower_than_four_fifths_of_its_rate_warns():
    h, t = fed(30.0, 3.0)          # PX4's default ODOMETRY rate against the controller's 100
    level, message, _ = h.verdict(t)
    assert level == WARN and "odometry at 30 Hz < 80" in message
    assert fed(85.0, 3.0)[0].verdict(fed(85.0, 3.0)[1])[0] == OK


def test_the_first_second_is_not_judged_on_its_rate():
    h, t = fed(30.0, 0.5)
    assert h.verdict(t)[0] == OK


def test_silence_after_it_started_is_an_error_and_before_it_is_not():
    h, t = fed(100.0, 2.0)
    assert h.verdict(t + 0.04)[0] == OK
    level, message, _ = h.verdict(t + 0.6)      # 5 periods, at least 0.5 s
    assert level == ERROR and "odometry silent for 0.6 s" in message
    quiet = InputHealth()
    quiet.expect("odometry", 100.0)
    assert quiet.verdict(10.0)[0] == OK


def test_old_stamps_warn():
    h, t = fed(100.0, 2.0, age=0.3, max_age=0.1)
    level, message, values = h.verdict(t)
    assert level == WARN and "stamped 0.30 s before arrival > 0.1 s" in message
    assert values["odometry stamp age"] == "0.300 s"


def test_a_drop_warns_for_one_window():
    h, t = fed(100.0, 2.0)
    h.dropped("odometry", t)
    assert h.verdict(t)[0] == WARN and "1 malformed on odometry" in h.verdict(t)[1]
    for i in range(1, 101):                    # a second more at the rate
        h.arrived("odometry", t + 0.01 * i, t + 0.01 * i)
    assert h.verdict(t + 1.0)[0] == OK


def test_expectations_come_from_the_configuration():
    c = load_config()
    e = input_expectations(c)
    assert e["mavros/odometry"] == (c.controller.rate_hz, c.supervisor.odometry_too_old_s)
    assert e["radio/platform_state"][0] == c.radio.platform_state_rate_hz
