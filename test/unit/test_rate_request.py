"""link/mavlink.py RateRequest: asks until answered, names the result, ignores old acks."""
from coop_landing.link.mavlink import RateRequest, mav


class FakeClient:
    def __init__(self) -> None:
        self.acks = {mav.MAV_CMD_SET_MESSAGE_INTERVAL: mav.MAV_RESULT_DENIED}   # an old one
        self.asked = []

    def set_message_interval(self, message_id, rate_hz):
        self.acks.pop(mav.MAV_CMD_SET_MESSAGE_INTERVAL, None)
        self.asked.append((message_id, rate_hz))


def test_an_old_ack_is_not_the_answer_and_the_result_is_named():
    c = FakeClient()
    r = RateRequest(c, 120.0, retry_s=0.5, tries=3)
    assert r.tick(0.0) is None and c.asked == [(mav.MAVLINK_MSG_ID_ODOMETRY, 120.0)]
    assert r.tick(0.2) is None and len(c.asked) == 1          # waits for the answer
    c.acks[mav.MAV_CMD_SET_MESSAGE_INTERVAL] = mav.MAV_RESULT_ACCEPTED
    assert r.tick(0.3) == "MAV_RESULT_ACCEPTED" and r.accepted


def test_no_answer_after_the_tries_is_named():
    c = FakeClient()
    r = RateRequest(c, 120.0, retry_s=0.5, tries=3)
    for k in range(8):
        r.tick(0.5 * k)
    assert len(c.asked) == 3 and not r.accepted
    assert r.outcome == "no COMMAND_ACK after 3 requests"
