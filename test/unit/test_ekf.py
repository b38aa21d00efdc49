"""The bidirectional EKF: consistency (NEES) on a simulated approach, fusion at the
measurement stamp under radio latency, and refusal of bad input."""
import numpy as np
import pytest

from coop_landing.bench.estimator import R_WORLD_DRONE_CAM, evaluate
from coop_landing.config import load_config
from coop_landing.estimation.ekf import BidirectionalEKF

CONFIG = load_config()


def fresh():
    ekf = BidirectionalEKF(CONFIG.estimator)
    ekf.initialise(0.0, [-5.0, 0.0, 5.0], [0.0, 0.0, 0.6], [1.0, 0.0, 0.0], 0.2, 0.2)
    return ekf


def test_consistent_and_timestamp_aware_beats_arrival_time_under_200_ms_latency():
    result = evaluate(CONFIG, radio_latency_s=0.2, runs=10, seed=100)
    aware, naive = result["timestamp_aware"], result["arrival_time"]
    lo, hi = aware["nees_band_95"]
    assert lo <= aware["mean_nees"] <= hi, aware
    assert aware["fraction_of_steps_in_band"] > 0.75
    assert aware["relative_rmse_m"] < 0.05
    assert aware["relative_rmse_m"] < naive["relative_rmse_m"] / 3
    assert naive["mean_nees"] > hi                   # arrival-time fusion is inconsistent
    assert aware["late_measurements_fused"] > 0


def test_out_of_order_arrival_gives_the_in_order_result():
    rng = np.random.default_rng(2)
    measurements = [(0.01 * k, rng.normal([5.0, 0.0, -4.4], 0.05)) for k in range(1, 60)]
    inputs = [(0.005 * k, np.array([1.2, 0.0, -0.8])) for k in range(1, 130)]
    in_order, shuffled = fresh(), fresh()
    for t, v in inputs:
        in_order.predict_to(t, v)
    for t, z in measurements:
        in_order.update_relative(t, z, R_WORLD_DRONE_CAM, 6.0, 615.0, "drone_camera")
    events = [("u", t, v) for t, v in inputs] + [("z", t, z) for t, z in measurements]
    # Deliver everything with up to 0.3 s of random delay, in arrival order.
    arrival = [(t + (rng.uniform(0, 0.3) if kind == "z" else 0.0), kind, t, x)
               for kind, t, x in events]
    for _, kind, t, x in sorted(arrival, key=lambda e: e[0]):
        if kind == "u":
            shuffled.predict_to(t, x)
        else:
            shuffled.update_relative(t, x, R_WORLD_DRONE_CAM, 6.0, 615.0, "drone_camera")
    shuffled.predict_to(inputs[-1][0], inputs[-1][1])
    np.testing.assert_allclose(shuffled.x, in_order.x, atol=1e-9)
    np.testing.assert_allclose(shuffled.P, in_order.P, atol=1e-12)
    assert shuffled.counters.fused_late > 0


@pytest.mark.parametrize("bad", [
    dict(z=[np.nan, 0.0, 0.0]), dict(z=[np.inf, 0.0, 0.0]), dict(t=np.nan),
    dict(depth=np.nan), dict(depth=-1.0), dict(z=[1.0, 2.0]),
])
def test_non_finite_or_malformed_input_leaves_the_state_alone(bad):
    ekf = fresh()
    ekf.predict_to(0.1, [1.0, 0.0, -1.0])
    x, P = ekf.x.copy(), ekf.P.copy()
    args = dict(t=0.12, z=[5.0, 0.0, -4.4], depth=6.0)
    args.update(bad)
    result = ekf.update_relative(args["t"], args["z"], R_WORLD_DRONE_CAM, args["depth"], 615.0,
                                 "drone_camera")
    assert not result.accepted
    np.testing.assert_array_equal(ekf.x, x)
    np.testing.assert_array_equal(ekf.P, P)
    assert ekf.counters.rejected_non_finite == 1
    assert not ekf.predict_to(0.2, [np.nan, 0.0, 0.0])


def test_outliers_are_gated_and_stale_measurements_refused():
    ekf = fresh()
    ekf.predict_to(0.5, [1.0, 0.0, -1.0])
    out = ekf.update_relative(0.5, [15.0, 3.0, 2.0], R_WORLD_DRONE_CAM, 6.0, 615.0,
                              "drone_camera")
    assert not out.accepted and out.reason == "innovation gated"
    ekf.predict_to(3.0, [1.0, 0.0, -1.0])
    old = ekf.update_relative(0.9, [5.0, 0.0, -2.0], R_WORLD_DRONE_CAM, 6.0, 615.0,
                              "drone_camera")
    assert not old.accepted and "history" in old.reason
    assert ekf.counters.rejected_gate == 1 and ekf.counters.rejected_too_old == 1


def test_fusion_weight_prefers_the_less_noisy_camera():
    ekf = fresh()
    ekf.update_relative(0.0, [5.0, 0.0, -4.4], R_WORLD_DRONE_CAM, 2.0, 615.0, "drone_camera")
    ekf.update_relative(0.0, [5.0, 0.0, -4.4], R_WORLD_DRONE_CAM, 6.0, 615.0,
                        "platform_camera", accel_platform_norm=3.0)
    # The platform camera sees from 3x as far with vibration: alpha = tr(R^p) / sum > 0.5.
    assert ekf.alpha > 0.8


def test_a_biased_velocity_report_does_not_overrule_the_cameras():
    """The platform reports 1.1 m/s while it drives 1.0 (wheel slip): with relative fixes
    from a camera, v_p goes to the truth and the bias state takes the 0.1 m/s; the vertical
    has no bias (an AGV on the ground)."""
    cfg = load_config().estimator
    ekf = BidirectionalEKF(cfg)
    v_true, bias = np.array([1.0, 0.0, 0.0]), np.array([0.1, 0.0, 0.0])
    ekf.initialise(0.0, np.zeros(3), np.array([5.0, 0.0, -4.0]), v_true + bias, 0.05, 0.15)
    rng = np.random.default_rng(0)
    R = 0.02**2 * np.eye(3)
    for k in range(1, 601):                          # 6 s at 100 Hz, the drone hovering
        t = 0.01 * k
        ekf.predict_to(t, np.zeros(3))
        ekf.update_drone_position(t, np.zeros(3), 0.01)
        if k % 5 == 0:
            ekf.update_platform_velocity(t, v_true + bias + rng.normal(0, 0.02, 3), 0.05)
        if k % 3 == 0:
            z = np.array([5.0, 0.0, -4.0]) + v_true * t + rng.normal(0, 0.02, 3)
            ekf.update_relative_covariance(t, z, R, "drone_camera")
    np.testing.assert_allclose(ekf.v_p, v_true, atol=0.02)
    np.testing.assert_allclose(ekf.x[9:12], bias, atol=0.02)
    assert ekf.P[11, 11] == 0.0
