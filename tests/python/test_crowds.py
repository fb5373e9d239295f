"""Association probabilities in a crowd against Stone Soup's JPDA with EHM2 (Horridge and
Maskell's exact tree; an independent implementation installed by scripts/setup.sh), where the two
models agree: every track exists (existence 1, so JIPDA is JPDA), the same P_D, clutter density
and gate (chi^2 quantile of P_G; both drop a pair outside it), the same predicted measurement
and innovation covariance (Stone Soup's Kalman predictor and updater compute them)."""

from __future__ import annotations

import datetime

import numpy as np
import pytest
from scipy.stats import chi2, multivariate_normal

import pedtrack_cpp as pt

stonesoup = pytest.importorskip("stonesoup")  # benchmarks/requirements.txt, installed by setup

P_D, P_G, CLUTTER_DENSITY = 0.9, 0.99, 0.05  # clutter: 0.05 per m^2


def crowd(seed: int, walkers: int, side: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Track priors (means [x, vx, y, vy], covariances) and one frame of detections: walkers in a
    side x side m square, detected with P_D, sigma 0.15 m, plus Poisson clutter."""
    rng = np.random.default_rng(seed)
    pos = rng.uniform(0, side, (walkers, 2))
    vel = rng.normal(0, 1.0, (walkers, 2))
    means = np.column_stack([pos[:, 0], vel[:, 0], pos[:, 1], vel[:, 1]])
    covs = np.array([np.diag([0.05, 0.3, 0.05, 0.3]) for _ in range(walkers)])
    true = pos + 0.1 * vel
    seen = true[rng.random(walkers) < P_D]
    seen = seen + rng.normal(0, 0.15, seen.shape)
    clutter = rng.uniform(0, side, (rng.poisson(CLUTTER_DENSITY * side * side), 2))
    return means, covs, np.vstack([seen, clutter])


@pytest.mark.parametrize("seed, walkers, side", [(0, 30, 8.0), (1, 60, 12.0), (2, 12, 3.0)])
def test_jipda_with_existence_one_equals_stone_soup_jpda_ehm2(seed, walkers, side):
    from stonesoup.dataassociator.probability import JPDAwithEHM2
    from stonesoup.hypothesiser.probability import PDAHypothesiser
    from stonesoup.models.measurement.linear import LinearGaussian
    from stonesoup.models.transition.linear import (CombinedLinearGaussianTransitionModel,
                                                    ConstantVelocity)
    from stonesoup.predictor.kalman import KalmanPredictor
    from stonesoup.types.detection import Detection, MissedDetection
    from stonesoup.types.state import GaussianState
    from stonesoup.types.track import Track
    from stonesoup.updater.kalman import KalmanUpdater

    means, covs, z = crowd(seed, walkers, side)
    t0 = datetime.datetime(2026, 1, 1)
    t1 = t0 + datetime.timedelta(seconds=0.1)
    transition = CombinedLinearGaussianTransitionModel([ConstantVelocity(0.5)] * 2)
    measurement = LinearGaussian(ndim_state=4, mapping=(0, 2), noise_covar=np.eye(2) * 0.15**2)
    predictor = KalmanPredictor(transition)
    updater = KalmanUpdater(measurement)
    tracks = [Track([GaussianState(m.reshape(4, 1), c, timestamp=t0)]) for m, c in zip(means, covs)]
    detections = [Detection(row.reshape(2, 1), timestamp=t1, measurement_model=measurement)
                  for row in z]
    hypothesiser = PDAHypothesiser(predictor, updater, clutter_spatial_density=CLUTTER_DENSITY,
                                   prob_detect=P_D, prob_gate=P_G)
    hypotheses = JPDAwithEHM2(hypothesiser).associate(set(tracks), set(detections), t1)

    # Our likelihood matrix from the same predicted measurement and S: g = N(z; z^, S) / P_G
    # inside the chi^2 gate, 0 outside.
    gamma = chi2.ppf(P_G, 2)
    g = np.zeros((len(tracks), len(z)))
    for j, track in enumerate(tracks):
        mp = updater.predict_measurement(predictor.predict(track, timestamp=t1))
        zhat, s = np.asarray(mp.state_vector, float).ravel(), np.asarray(mp.covar, float)
        d = z - zhat
        d2 = np.einsum("ij,jk,ik->i", d, np.linalg.inv(s), d)
        inside = d2 <= gamma
        g[j, inside] = multivariate_normal(zhat, s).pdf(z[inside]) / P_G
    result = pt.jipda_association(g, np.ones(len(tracks)), P_D, P_G, CLUTTER_DENSITY)
    assert max(result.cluster_sizes) >= 3  # a crowd: tracks share measurements
    assert result.approximated_clusters == 0  # every cluster exact, as EHM2

    index = {id(det): i for i, det in enumerate(detections)}
    for j, track in enumerate(tracks):
        beta = np.zeros(len(z) + 1)  # column 0: missed, as pedtrack's beta
        for h in hypotheses[track]:
            col = 0 if isinstance(h.measurement, MissedDetection) else 1 + index[id(h.measurement)]
            beta[col] = float(h.probability)
        np.testing.assert_allclose(result.beta[j], beta, rtol=1e-9, atol=1e-12,
                                   err_msg=f"track {j}")
    np.testing.assert_allclose(result.existence, 1.0)
