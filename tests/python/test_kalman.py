"""The Kalman bindings against a NumPy implementation of the same textbook equations."""

import numpy as np
import pytest

import pedtrack_cpp as pt


def numpy_predict(x, P, F, Q):
    return F @ x, F @ P @ F.T + Q


def numpy_update(x, P, z, H, R):
    # Textbook form with an explicit inverse: an independent route to the same numbers.
    S = H @ P @ H.T + R
    K = P @ H.T @ np.linalg.inv(S)
    nu = z - H @ x
    I_KH = np.eye(len(x)) - K @ H
    P_post = I_KH @ P @ I_KH.T + K @ R @ K.T
    d2 = float(nu @ np.linalg.solve(S, nu))
    loglik = -0.5 * (len(z) * np.log(2 * np.pi) + np.log(np.linalg.det(S)) + d2)
    return x + K @ nu, P_post, nu, S, K, d2, loglik


def random_spd(rng, n):
    A = rng.normal(size=(n, n))
    return A @ A.T + n * np.eye(n)


def test_matrices_match_numpy_closed_forms():
    dt, sq = 0.3, 0.836
    F = np.array([[1, dt, 0, 0], [0, 1, 0, 0], [0, 0, 1, dt], [0, 0, 0, 1]], float)
    np.testing.assert_array_equal(pt.cv_transition(dt), F)
    G = np.array([dt**2 / 2, dt])
    block = sq**2 * np.outer(G, G)
    Q = np.zeros((4, 4))
    Q[:2, :2] = block
    Q[2:, 2:] = block
    np.testing.assert_allclose(pt.cv_process_noise(sq, dt), Q, rtol=1e-14, atol=0)
    np.testing.assert_array_equal(pt.position_measurement_matrix(), [[1, 0, 0, 0], [0, 0, 1, 0]])
    np.testing.assert_allclose(pt.position_measurement_noise(0.141), 0.141**2 * np.eye(2))


def test_predict_and_update_agree_with_numpy():
    rng = np.random.default_rng(3)
    H = pt.position_measurement_matrix()
    for _ in range(300):
        x = rng.normal(size=4) * 5
        P = random_spd(rng, 4)
        dt = rng.uniform(0, 2)
        F, Q = pt.cv_transition(dt), pt.cv_process_noise(rng.uniform(0.1, 3), dt)
        m, C = pt.kalman_predict(x, P, F, Q)
        m_ref, C_ref = numpy_predict(x, P, F, Q)
        np.testing.assert_allclose(m, m_ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(C, C_ref, rtol=1e-12, atol=1e-12)
        R = random_spd(rng, 2)
        z = H @ m + rng.normal(size=2)
        out = pt.kalman_update(m, C, z, H, R)
        ref = numpy_update(m, C, z, H, R)
        for key, value in zip(
            ["mean", "covariance", "residual", "innovation_covariance", "gain"], ref[:5]
        ):
            np.testing.assert_allclose(out[key], value, rtol=1e-10, atol=1e-10, err_msg=key)
        assert out["mahalanobis2"] == pytest.approx(ref[5], rel=1e-10)
        assert out["log_likelihood"] == pytest.approx(ref[6], rel=1e-10)


def test_bad_inputs_raise_value_error_naming_the_argument():
    H = pt.position_measurement_matrix()
    R = pt.position_measurement_noise(1.0)
    with pytest.raises(ValueError, match=r"^mean must have shape \(4,\), got \(3,\)$"):
        pt.kalman_predict(np.zeros(3), np.eye(4), np.eye(4), np.eye(4))
    with pytest.raises(ValueError, match=r"^covariance must have shape \(4, 4\), got \(4, 3\)$"):
        pt.kalman_update(np.zeros(4), np.eye(4)[:, :3], np.zeros(2), H, R)
    with pytest.raises(ValueError, match=r"^measurement must be finite$"):
        pt.kalman_update(np.zeros(4), np.eye(4), np.array([np.nan, 0.0]), H, R)
    with pytest.raises(ValueError, match=r"^innovation covariance S is not positive definite$"):
        pt.kalman_update(np.zeros(4), -np.eye(4), np.zeros(2), H, R)
    with pytest.raises(ValueError, match=r"^dt must be non-negative and finite, got -1$"):
        pt.cv_transition(-1.0)
    with pytest.raises(ValueError, match=r"^sigma_r must be positive and finite, got 0$"):
        pt.position_measurement_noise(0.0)


def test_configs_expose_the_cpp_defaults_and_validate():
    assert pt.JipdaConfig().p_detect == 0.99
    assert pt.ExistenceConfig().w_confirm == 0.85
    assert pt.KinematicConfig(sigma_q=2.0).sigma_q == 2.0
    with pytest.raises(ValueError, match=r"^p_detect must be in \(0, 1\], got 1.5$"):
        pt.JipdaConfig(p_detect=1.5)
    with pytest.raises(TypeError, match="JipdaConfig has no field 'p_detekt'"):
        pt.JipdaConfig(p_detekt=0.5)
    assert pt.DetectionConfig().to_dict() == {"score_threshold": 0.95, "max_detections": 2048}
