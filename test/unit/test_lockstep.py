"""sim/lockstep.py: who owes what when, waiting without timers, silence and re-joining."""
import math
import threading

import pytest

from coop_landing.sim.lockstep import Lockstep, LockstepError

LATENCY = 0.0083


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_nothing_owed_before_a_participant_first_answers():
    ls = Lockstep(["a"], LATENCY, 1.0)
    ls.gave("a", 0.0)
    assert ls.owing(1.0) == []            # not taking part yet
    ls.answered("a", 0.0)
    ls.gave("a", 0.01)
    assert ls.owing(0.01 + LATENCY - 1e-4) == []   # not due yet
    assert ls.owing(0.01 + LATENCY) == ["a"]
    ls.answered("a", 0.01)
    assert ls.owing(1.0) == []


def test_a_participant_of_its_own_latency_is_due_by_it():
    # The radios answer each /clock before the next step (half a step, 1/480 s), the
    # others their latency after their input.
    ls = Lockstep(["radio", "a"], LATENCY, 1.0, latencies={"radio": 1 / 480})
    ls.answered("radio", 0.0)
    ls.answered("a", 0.0)
    ls.gave("radio", 0.5)
    ls.gave("a", 0.5)
    assert ls.owing(0.5) == []
    assert ls.owing(0.5 + 1 / 240) == ["radio"]
    assert ls.owing(0.5 + LATENCY) == ["radio", "a"]
    ls.answered("radio", 0.5)
    assert ls.owing(0.5 + LATENCY) == ["a"]


def test_an_answer_covers_every_earlier_input_to_within_the_tolerance():
    ls = Lockstep(["a"], LATENCY, 1.0, tolerance_s=1.5e-3)
    ls.answered("a", -1.0)
    for k in range(5):
        ls.gave("a", 0.0125 + k / 120.0)
    ls.answered("a", 0.012 + 4 / 120.0)   # the newest, stamped to the millisecond
    assert ls.owing(10.0) == []


def test_wait_returns_once_an_answer_arrives_from_another_thread():
    ls = Lockstep(["a", "b"], LATENCY, 5.0)
    ls.answered("a", 0.0)
    ls.answered("b", 0.0)
    ls.gave("a", 0.1)
    ls.gave("b", 0.1)
    ls.answered("b", 0.1)
    threading.Timer(0.05, ls.answered, ("a", 0.1)).start()
    assert ls.wait(0.2) == []
    assert ls.waits == 1 and 0.0 < ls.waited_s < 5.0
    assert ls.participants["a"].timeouts == 0


def test_poll_answers_count_before_any_wait():
    ls = Lockstep(["c"], LATENCY, 5.0)
    ls.answered("c", 0.0)
    ls.gave("c", 0.1)
    assert ls.wait(0.2, poll=lambda: ls.answered("c", 0.1)) == []
    assert ls.waits == 0


def test_a_silent_participant_is_dropped_after_the_grace_and_rejoins_on_answering():
    clock = FakeClock()
    ls = Lockstep(["a"], LATENCY, 0.5, wall_clock=clock)
    ls.answered("a", 0.0)
    ls.gave("a", 0.1)

    def poll():
        clock.t += 0.2                     # each wake costs 0.2 s of wall time

    assert ls.wait(0.2, poll=poll) == ["a"]
    p = ls.participants["a"]
    assert not p.engaged and p.timeouts == 1
    ls.gave("a", 0.2)                      # not owed while dropped
    assert ls.owing(1.0) == []
    ls.answered("a", 0.15)                 # answers again: takes part, owes from now on
    ls.gave("a", 0.3)
    assert ls.owing(1.0) == ["a"]
    assert "dropped 1x" in ls.summary()


def test_bad_settings_and_names_are_named():
    with pytest.raises(LockstepError, match="latency_s"):
        Lockstep(["a"], -1.0, 1.0)
    with pytest.raises(LockstepError, match="grace_s"):
        Lockstep(["a"], 0.01, math.nan)
    with pytest.raises(LockstepError, match="at least one"):
        Lockstep([], 0.01, 1.0)
    with pytest.raises(LockstepError, match="radio: latency must be finite"):
        Lockstep(["radio"], 0.01, 1.0, latencies={"radio": math.nan})
    with pytest.raises(LockstepError, match="latencies for unknown participants b"):
        Lockstep(["a"], 0.01, 1.0, latencies={"b": 0.0})
    ls = Lockstep(["a"], 0.01, 1.0)
    with pytest.raises(LockstepError, match="unknown participant 'b'"):
        ls.answered("b", 0.0)
    with pytest.raises(LockstepError, match="non-finite"):
        ls.answered("a", math.inf)
