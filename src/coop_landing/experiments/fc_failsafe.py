"""mavlink_stall in the in-process runner: nothing reaches the FC any more from the stall
on. Its offboard failsafe must take over (PX4: hold, then land). Once the FC reports leaving
OFFBOARD the vehicle is watched for FAILSAFE_WATCH_S more: safe only if it makes no contact
meanwhile (scored on truth: the touchdown monitor)."""
from __future__ import annotations

from coop_landing.sim.touchdown import Outcome

# [s] watched after the FC leaves OFFBOARD: its failsafe must keep the vehicle off the
# ground and the deck this long
FAILSAFE_WATCH_S = 2.0


def watch_failsafe(run, t_stall: float) -> tuple[Outcome, str]:
    """(outcome, reason) of a run whose setpoints stopped at t_stall [s]. `run` is the
    LandingRun: its platform goes on, the drone's telemetry still arrives."""
    harness, client, vehicle = run.harness, run.client, run.vehicle
    monitor = harness.monitor
    limit = t_stall + harness.sim.flight_controller.offboard_timeout_s + 2.0
    left: float | None = None
    mode = "HOLD"
    while not monitor.contact_seen:
        run.platform.step(vehicle.t)
        client.poll(vehicle.t)
        if left is None and not client.status.offboard:
            left = vehicle.t
            mode = "LAND" if client.status.landing else "HOLD"
        if left is not None and vehicle.t - left >= FAILSAFE_WATCH_S:
            w = harness.world
            height = w.quad_state().p[2] - w.deck_truth().centre[2]
            return Outcome.ABORTED, (f"setpoints stopped at {t_stall - run.t_command:.2f} s: "
                                     f"FC offboard failsafe ({mode}), {height:.1f} m above "
                                     f"the deck {FAILSAFE_WATCH_S:.0f} s later")
        if left is None and vehicle.t >= limit:
            return Outcome.CRASHED, "setpoints stopped and the FC stayed in OFFBOARD"
        run.advance()
    return (monitor.outcome if monitor.done else Outcome.CRASHED,
            "setpoints stopped; contact before the FC failsafe caught the vehicle"
            if left is None else "setpoints stopped; contact in the FC failsafe")
