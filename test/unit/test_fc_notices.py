"""Severity -> rosout level and the ODOMETRY frames the client reads (link/fc_notices.py)."""
import pytest

from coop_landing.link.fc_notices import ack_notice, log_level, odometry_frame_problem


@pytest.mark.parametrize("severity, level", [(0, "error"), (3, "error"), (4, "warn"),
                                             (5, "warn"), (6, "info"), (7, "debug")])
def test_severity_maps_to_rosout_levels(severity, level):
    assert log_level(severity) == level


def test_accepted_commands_are_info_and_others_warnings():
    assert ack_notice(0.0, 511, 0).severity == 6          # MAV_CMD_SET_MESSAGE_INTERVAL
    assert ack_notice(0.0, 511, 0).text == "MAV_CMD_SET_MESSAGE_INTERVAL: MAV_RESULT_ACCEPTED"
    assert ack_notice(0.0, 400, 4).severity == 4
    assert ack_notice(0.0, 400, 4).text == "MAV_CMD_COMPONENT_ARM_DISARM: MAV_RESULT_FAILED"


def test_odometry_frames():
    assert odometry_frame_problem(1, 12) is None and odometry_frame_problem(1, 1) is None
    assert "MAV_FRAME_LOCAL_FRD" in odometry_frame_problem(20, 12)
    assert "twist in MAV_FRAME_LOCAL_FRD" in odometry_frame_problem(1, 20)
    assert "MAV_FRAME 250" in odometry_frame_problem(250, 12)
