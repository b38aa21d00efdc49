"""The bidirectional EKF: consistency (NEES) on a simulated approach, fusion at the
measurement stamp under radio latency, and refusal of bad input."""
import numpy as np
import pytest

from coop_landing.bench.estimator import R_WORLD_DRONE_CAM, evaluate
from coop_landing.config import load_config
from coop_landing.estimation.ekf import ACC, BidirectionalEKF, N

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


def test_the_platform_moves_at_its_acceleration_between_measurements():
    ekf = BidirectionalEKF(CONFIG.estimator)
    x = np.zeros(N)
    x[3:6], x[6:9], x[ACC] = [1.0, 2.0, -0.5], [1.5, 0.2, 0.0], [-0.8, 0.3, 0.0]
    x_new, _ = ekf._predict(x, np.zeros((N, N)), np.zeros(3), 0.5)
    np.testing.assert_allclose(x_new[3:6], [1.0 + 0.75 - 0.1, 2.0 + 0.1 + 0.0375, -0.5],
                               atol=1e-12)
    np.testing.assert_allclose(x_new[6:9], [1.5 - 0.4, 0.2 + 0.15, 0.0], atol=1e-12)
    np.testing.assert_allclose(x_new[ACC], x[ACC])


def test_the_platform_s_covariance_grows_as_its_continuous_model_s():
    """From P = 0, 100 steps over T: the white acceleration q (p: q T^3/3, v: q T) plus the
    acceleration's random walk j through the triple integrator (p: j T^5/20, p-v: j T^4/8,
    v: j T^3/3, p-a: j T^3/6, v-a: j T^2/2, a: j T) in the horizontal; no a_p vertically."""
    cfg = CONFIG.estimator
    q, j = cfg.q_platform_accel_m2_s3, cfg.q_platform_jerk_m2_s5
    ekf = BidirectionalEKF(cfg)
    x, P, T = np.zeros(N), np.zeros((N, N)), 1.7
    for _ in range(100):
        x, P = ekf._predict(x, P, np.zeros(3), T / 100)
    px, vx, ax = 3, 6, 13
    expected = {(px, px): q * T**3 / 3 + j * T**5 / 20, (px, vx): q * T**2 / 2 + j * T**4 / 8,
                (vx, vx): q * T + j * T**3 / 3, (px, ax): j * T**3 / 6,
                (vx, ax): j * T**2 / 2, (ax, ax): j * T,
                (5, 5): q * T**3 / 3, (8, 8): q * T, (15, 15): 0.0}
    for (r, c), value in expected.items():
        assert P[r, c] == pytest.approx(value, rel=1e-9, abs=1e-15), (r, c)
        assert P[c, r] == pytest.approx(value, rel=1e-9, abs=1e-15), (c, r)


def test_a_braking_platform_s_acceleration_is_learnt():
    """The AGV at 1.5 m/s brakes at 0.8 m/s^2 from t = 1 s on; velocity reports (3 cm/s)
    at 20 Hz, the drone camera's fixes (2 cm) at 30 Hz, the drone hovering: a second into
    the braking a_p has it within 0.15 m/s^2 and v_p the speed within 3 cm/s."""
    cfg = CONFIG.estimator
    ekf = BidirectionalEKF(cfg)
    rng = np.random.default_rng(3)
    ekf.initialise(0.0, np.zeros(3), np.array([5.0, 0.0, -4.0]), [1.5, 0.0, 0.0], 0.05, 0.03)
    p, v, dt = np.array([5.0, 0.0, -4.0]), 1.5, 0.01
    for k in range(1, 201):
        t = k * dt
        a = -0.8 if t > 1.0 else 0.0
        p[0] += v * dt + a * dt**2 / 2
        v += a * dt
        ekf.predict_to(t, np.zeros(3))
        ekf.update_drone_position(t, np.zeros(3), 0.01)
        if k % 5 == 0:
            ekf.update_platform_velocity(t, [v + rng.normal(0, 0.03), rng.normal(0, 0.03),
                                             0.0], 0.03)
        if k % 3 == 0:
            ekf.update_relative_covariance(t, p + rng.normal(0, 0.02, 3), 0.02**2 * np.eye(3),
                                           "drone_camera")
    assert ekf.a_p[0] == pytest.approx(-0.8, abs=0.15)
    assert ekf.v_p[0] == pytest.approx(v, abs=0.03)
    assert ekf.a_p[2] == 0.0 and ekf.P[15, 15] == 0.0


def rot_z(psi):
    c, s = np.cos(psi), np.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_the_turned_observation_s_jacobian_is_its_derivative():
    """z^p = R_z(psi_e) (p_p - p_b): the Jacobian at a state against central differences."""
    rng = np.random.default_rng(4)
    x = rng.normal(0.0, 2.0, N)
    x[12] = 0.3
    z = rng.normal(0.0, 1.0, 3)
    nu, H = BidirectionalEKF._turned(x, z)
    np.testing.assert_allclose(nu, z - rot_z(x[12]) @ (x[3:6] - x[0:3]), atol=1e-12)
    for i in range(N):
        dx = np.zeros(N)
        dx[i] = 1e-6
        numeric = (BidirectionalEKF._turned(x - dx, z)[0]
                   - BidirectionalEKF._turned(x + dx, z)[0]) / 2e-6
        np.testing.assert_allclose(H[:, i], numeric, atol=1e-8, err_msg=f"state {i}")


def heading_run(psi_true, both_s, platform_only_s, seed=0):
    """The drone hovering at the origin, the platform driving at 1 m/s 5 m ahead and 4 m
    below; z^b (true relative, 2 cm) at 10 Hz while both cameras see (both_s), z^p turned
    by the AGV's heading error psi_true (2 cm) at 30 Hz throughout, and the AGV's velocity
    reports turned by it too (it drives along the heading it believes)."""
    cfg = load_config().estimator
    ekf = BidirectionalEKF(cfg)
    v = np.array([1.0, 0.0, 0.0])
    rel0 = np.array([5.0, 1.0, -4.0])
    # Started as from a plain GNSS fix: where the platform is comes from the cameras.
    ekf.initialise(0.0, np.zeros(3), rel0 + [0.6, -0.8, 0.4], v, 0.05, 0.1,
                   sigma_platform_m=1.0)
    rng = np.random.default_rng(seed)
    R = 0.02**2 * np.eye(3)
    steps = int(round(100 * (both_s + platform_only_s)))
    for k in range(1, steps + 1):
        t = 0.01 * k
        ekf.predict_to(t, np.zeros(3))
        ekf.update_drone_position(t, np.zeros(3), 0.01)
        rel = rel0 + v * t
        if k % 10 == 0:
            ekf.update_platform_velocity(t, rot_z(psi_true) @ v + rng.normal(0, 0.02, 3),
                                         0.05)
        if k % 10 == 0 and t <= both_s:
            ekf.update_relative_covariance(t, rel + rng.normal(0, 0.02, 3), R, "drone_camera")
        if k % 3 == 0:
            z = rot_z(psi_true) @ rel + rng.normal(0, 0.02, 3)
            ekf.update_relative_covariance(t, z, R, "platform_camera")
    return ekf, rel0 + v * 0.01 * steps


def test_the_agv_heading_error_is_learnt_while_both_cameras_see_and_kept_after():
    """The bidirectional EKF's own case: z^p comes turned by the AGV's 1.7 deg heading
    error (7-8 cm across a 5-6 m line of sight), z^b does not. While both cameras see,
    psi_e is learnt; when only z^p is left (the drone camera loses the deck near
    touchdown) the relative estimate stays on the truth, not on the turned z^p."""
    psi = 0.03
    ekf, rel = heading_run(psi, both_s=4.0, platform_only_s=2.0)
    sigma = np.sqrt(ekf.P[12, 12])
    assert abs(ekf.heading_error - psi) < max(3 * sigma, 0.003), (ekf.heading_error, sigma)
    assert sigma < 0.01
    err = ekf.relative()[0] - rel
    assert np.linalg.norm(err) < 0.03, err
    # With z^p alone from the start, psi_e has nothing to be learnt from: the estimate
    # follows the turned z^p, off by about psi |rel| across the line of sight.
    blind, rel = heading_run(psi, both_s=0.0, platform_only_s=6.0)
    off = np.linalg.norm(blind.relative()[0] - rel)
    assert off > 0.1, off
    blind_sigma = np.sqrt(blind.P[12, 12])
    assert blind_sigma > 10 * sigma and abs(blind.heading_error - psi) < 3 * blind_sigma


def test_a_start_from_a_turned_z_p_carries_the_heading_error():
    """Started from a first z^p (no fix of the AGV), p_p = p_b + R_z(-psi_e) z: the
    relative covariance holds the heading error's share across the line of sight and is
    correlated with psi_e, so that z^p alone does not learn psi_e (it cannot: every z^p
    shares it), and the first true z^b after 2 s of z^p is not gated out."""
    cfg = load_config().estimator
    sigma_psi = cfg.heading_error_sigma_rad
    psi, v, rel0 = 0.035, np.array([1.0, 0.0, 0.0]), np.array([5.0, 1.0, -4.0])
    R = 0.02**2 * np.eye(3)
    ekf = BidirectionalEKF(cfg)
    z0 = rot_z(psi) @ rel0
    ekf.initialise(0.0, np.zeros(3), z0, v, 0.05, 0.1, relative_covariance=R, turned=True)
    w = np.array([-z0[1], z0[0], 0.0])
    np.testing.assert_allclose(ekf.relative()[1], R + sigma_psi**2 * np.outer(w, w),
                               atol=1e-12)
    np.testing.assert_allclose(ekf.P[3:6, 12], -sigma_psi**2 * w, atol=1e-12)
    rng = np.random.default_rng(1)
    for k in range(1, 201):
        t = 0.01 * k
        ekf.predict_to(t, np.zeros(3))
        ekf.update_drone_position(t, np.zeros(3), 0.01)
        if k % 10 == 0:
            ekf.update_platform_velocity(t, rot_z(psi) @ v + rng.normal(0, 0.02, 3), 0.05)
        if k % 3 == 0:
            ekf.update_relative_covariance(t, rot_z(psi) @ (rel0 + v * t)
                                           + rng.normal(0, 0.02, 3), R, "platform_camera")
    assert np.sqrt(ekf.P[12, 12]) > 0.5 * sigma_psi          # nothing to learn it from
    rel, S = ekf.relative()
    err = rel - (rel0 + v * 2.0)
    assert err @ np.linalg.solve(S, err) < 11.34             # chi2_3 99 %: honest
    gated = ekf.counters.rejected_gate
    ekf.update_relative_covariance(2.0, rel0 + v * 2.0, R, "drone_camera")
    assert ekf.counters.rejected_gate == gated               # the true z^b is taken
    assert np.linalg.norm(ekf.relative()[0] - (rel0 + v * 2.0)) < 0.05
