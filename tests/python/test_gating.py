"""Chi-square gating against SciPy (an independent implementation: Cephes' igami)."""

import re

import numpy as np
import pytest
from scipy import stats

import pedtrack_cpp as pt

P_GATE_GRID = np.unique(
    np.concatenate([np.linspace(0.5, 0.99, 50), 1.0 - np.logspace(-2, -5, 16)])
)


@pytest.mark.parametrize("dof", range(1, 11))
def test_chi2_quantile_matches_scipy(dof):
    ours = np.array([pt.chi2_quantile(float(p), dof) for p in P_GATE_GRID])
    np.testing.assert_allclose(ours, stats.chi2.ppf(P_GATE_GRID, dof), rtol=1e-9, atol=0)


@pytest.mark.parametrize("dof", [1, 2, 3, 7, 25, 100])
def test_chi2_quantile_matches_scipy_in_the_tails(dof):
    ps = np.concatenate([np.logspace(-10, -1, 19), 1.0 - np.logspace(-1, -12, 23)])
    ours = np.array([pt.chi2_quantile(float(p), dof) for p in ps])
    np.testing.assert_allclose(ours, stats.chi2.ppf(ps, dof), rtol=1e-9, atol=0)


@pytest.mark.parametrize("dof", [1, 2, 4, 9, 50])
def test_chi2_cdf_matches_scipy(dof):
    xs = np.concatenate([np.logspace(-6, 2.5, 60), [0.0]])
    ours = np.array([pt.chi2_cdf(float(x), dof) for x in xs])
    np.testing.assert_allclose(ours, stats.chi2.cdf(xs, dof), rtol=1e-12, atol=1e-300)


def test_gate_threshold_is_the_quantile_of_p_gate():
    for dim in (1, 2, 3, 4):
        for p in P_GATE_GRID:
            assert pt.gate_threshold(float(p), dim) == pt.chi2_quantile(float(p), dim)
    # The paper's P_G = 0.99 for a 2-D position measurement.
    assert pt.gate_threshold(pt.JipdaConfig().p_gate, 2) == pytest.approx(
        stats.chi2.ppf(0.99, 2), rel=1e-12
    )


def test_validation_matrix_is_d2_below_threshold():
    rng = np.random.default_rng(1)
    d2 = rng.exponential(4.0, size=(6, 9))
    d2[0, 0] = np.nan
    threshold = pt.gate_threshold(0.9, 2)
    v = pt.validation_matrix(d2, threshold)
    assert v.dtype == np.bool_
    assert v.shape == (6, 9)
    np.testing.assert_array_equal(v, d2 <= threshold)
    assert pt.validation_matrix(np.zeros((0, 3)), 1.0).shape == (0, 3)
    # A non-contiguous view is accepted (copied).
    np.testing.assert_array_equal(pt.validation_matrix(d2.T, threshold), d2.T <= threshold)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: pt.chi2_quantile(1.5, 2), "p must be in (0, 1), got 1.5"),
        (lambda: pt.chi2_quantile(0.0, 2), "p must be in (0, 1), got 0"),
        (lambda: pt.chi2_quantile(float("nan"), 2), "p must be in (0, 1), got nan"),
        (lambda: pt.chi2_quantile(0.5, 0), "dof must be >= 1, got 0"),
        (lambda: pt.chi2_cdf(1.0, -1), "dof must be >= 1, got -1"),
        (lambda: pt.chi2_cdf(float("nan"), 2), "x must not be nan, got nan"),
        (lambda: pt.gate_threshold(1.5, 2), "p_gate must be in (0, 1), got 1.5"),
        (lambda: pt.gate_threshold(0.99, 0), "measurement_dim must be >= 1, got 0"),
        (lambda: pt.validation_matrix(np.zeros(3), 1.0),
         "d2 must have shape (tracks, measurements), got (3,)"),
        (lambda: pt.validation_matrix(np.zeros((2, 2)), -1.0), "threshold must be >= 0, got -1"),
    ],
)
def test_errors_name_the_argument_and_value(call, message):
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        call()
