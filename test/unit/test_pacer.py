"""sim_world's pacing against the wall clock (sim/pacer.py): on time it waits for the clock,
behind it catches up no faster than the bound, and forgives only the lag beyond max_lag_s."""
import pytest

from coop_landing.sim.pacer import RealTimePacer

DT = 1.0 / 240.0


def run_loop(pacer, step_cost_s, steps, stall_at=None, stall_s=0.0):
    """Step a virtual loop (no sleeping): each step costs step_cost_s of wall time, one step
    stalls for stall_s more. Returns (sim_elapsed, wall) after every step."""
    wall, trace = 0.0, []
    for k in range(1, steps + 1):
        start = wall
        wall += step_cost_s + (stall_s if k == stall_at else 0.0)
        wall += pacer.pause(k * DT, start, wall)
        trace.append((k * DT, wall))
    return trace


def test_on_time_the_loop_waits_for_the_wall_clock():
    pacer = RealTimePacer(DT)
    # A step that took 1 ms of its 4.17 ms: the rest is the pause.
    assert pacer.pause(DT, 0.0, 0.001) == pytest.approx(DT - 0.001, abs=1e-12)
    trace = run_loop(pacer, 0.001, 480)
    sim, wall = trace[-1]
    assert wall == pytest.approx(sim, abs=1e-9)            # real-time factor 1 exactly
    assert pacer.lag_events == 0 and pacer.forgiven_s == 0.0


def test_real_time_factor_scales_the_schedule():
    pacer = RealTimePacer(DT, real_time_factor=0.5)
    sim, wall = run_loop(pacer, 0.001, 240)[-1]
    assert wall == pytest.approx(2.0 * sim, abs=1e-9)


def test_a_stall_within_the_bound_is_caught_up_at_no_more_than_twice_real_time():
    pacer = RealTimePacer(DT, max_lag_s=0.1, catch_up_speed=2.0)
    trace = run_loop(pacer, 0.001, 480, stall_at=10, stall_s=0.06)
    # After the stall every step takes at least dt / 2 of wall time ...
    walls = [w for _, w in trace]
    gaps = [b - a for a, b in zip(walls[10:-1], walls[11:], strict=True)]
    assert min(gaps) >= DT / 2.0 - 1e-12
    # ... and sim time is back on the wall clock: the stall cost nothing in the end.
    sim, wall = trace[-1]
    assert wall == pytest.approx(sim, abs=1e-9)
    assert pacer.lag_events == 0 and pacer.forgiven_s == 0.0
    # Closed form: a 60 ms lag shrinks by dt/2 per step at 2x, so ~29 steps to recover.
    behind = [w - s for s, w in trace]
    recovered = next(k for k in range(10, len(trace)) if behind[k] <= 1e-9)
    assert recovered - 9 == pytest.approx(0.06 / (DT / 2.0), abs=2)


def test_only_the_lag_beyond_the_bound_is_forgiven():
    pacer = RealTimePacer(DT, max_lag_s=0.1)
    trace = run_loop(pacer, 0.001, 960, stall_at=10, stall_s=0.35)
    assert pacer.lag_events == 1
    # The step that stalled was 0.35 s + 1 ms - dt late; all but 0.1 s of it is given up.
    assert pacer.forgiven_s == pytest.approx(0.35 + 0.001 - DT - 0.1, abs=1e-9)
    sim, wall = trace[-1]
    assert wall - sim == pytest.approx(pacer.forgiven_s, abs=1e-9)


def test_a_loop_too_slow_for_real_time_runs_flat_out_and_counts_its_lag():
    pacer = RealTimePacer(DT, max_lag_s=0.1)
    trace = run_loop(pacer, 2 * DT, 480)        # every step costs twice its sim time
    sim, wall = trace[-1]
    assert wall == pytest.approx(2 * sim, abs=1e-9)    # no pauses: as fast as it can
    assert pacer.forgiven_s == pytest.approx(sim - 0.1, abs=1e-9)


@pytest.mark.parametrize("kwargs, name", [
    ({"dt": 0.0}, "dt"),
    ({"real_time_factor": -1.0}, "real_time_factor"),
    ({"max_lag_s": float("nan")}, "max_lag_s"),
    ({"catch_up_speed": 0.5}, "catch_up_speed"),
])
def test_bad_settings_are_named(kwargs, name):
    args = {"dt": DT, **kwargs}
    with pytest.raises(ValueError, match=name):
        RealTimePacer(**args)
