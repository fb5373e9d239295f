"""linear_assignment against scipy.optimize.linear_sum_assignment (an independent oracle)."""

import re

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

import pedtrack_cpp as pt


def oracle(cost):
    """(assigned, total) of the largest, then cheapest, matching of allowed (finite) pairs.

    +inf is replaced by BIG > 2 * sum(|finite costs|): any matching with one more finite pair is
    then cheaper, so SciPy's optimum has the most finite pairs and the least cost among those.
    """
    if cost.size == 0:
        return 0, 0.0
    finite = np.isfinite(cost)
    big = 2.0 * np.abs(cost[finite]).sum() + 1.0
    rows, cols = linear_sum_assignment(np.where(finite, cost, big))
    keep = finite[rows, cols]
    return int(keep.sum()), float(cost[rows[keep], cols[keep]].sum())


def check_matching(cost, row_to_col, col_to_row, total):
    n_rows, n_cols = cost.shape
    assert row_to_col.dtype == np.int64 and row_to_col.shape == (n_rows,)
    assert col_to_row.dtype == np.int64 and col_to_row.shape == (n_cols,)
    rows = np.flatnonzero(row_to_col >= 0)
    cols = row_to_col[rows]
    assert np.all(row_to_col[row_to_col < 0] == -1)
    assert np.all(col_to_row[col_to_row < 0] == -1)
    assert np.all(cols < n_cols)
    np.testing.assert_array_equal(col_to_row[cols], rows)
    assert (col_to_row >= 0).sum() == rows.size
    assert np.all(np.isfinite(cost[rows, cols])), "a forbidden pair was assigned"
    assert total == pytest.approx(cost[rows, cols].sum(), rel=1e-12, abs=1e-12)
    return rows.size


def random_shape(rng):
    u = rng.random()
    if u < 0.02:
        return 0, int(rng.integers(0, 6))
    if u < 0.04:
        return int(rng.integers(1, 6)), 0
    if u < 0.10:
        return 1, int(rng.integers(1, 40))
    if u < 0.16:
        return int(rng.integers(1, 40)), 1
    if u < 0.97:
        return tuple(int(n) for n in rng.integers(1, 25, size=2))
    return int(rng.integers(40, 81)), int(rng.integers(40, 121))


def random_cost(rng, shape, kind):
    if kind == "uniform":
        cost = rng.uniform(-50.0, 50.0, size=shape)
    elif kind == "integer_ties":
        cost = rng.integers(0, 4, size=shape).astype(np.float64)
    elif kind == "forbidden":
        cost = rng.uniform(0.0, 10.0, size=shape)
        cost[rng.random(shape) < rng.uniform(0.1, 0.9)] = np.inf
    elif kind == "forbidden_ties":
        cost = rng.integers(-2, 3, size=shape).astype(np.float64)
        cost[rng.random(shape) < rng.uniform(0.1, 0.9)] = np.inf
    else:  # "gated": Mahalanobis-like distances, outside-gate pairs forbidden
        cost = rng.chisquare(2, size=shape)
        cost[cost > 9.21] = np.inf
    return cost


KINDS = ["uniform", "integer_ties", "forbidden", "forbidden_ties", "gated"]


@pytest.mark.parametrize("kind", KINDS)
def test_total_cost_matches_scipy(kind):
    rng = np.random.default_rng(KINDS.index(kind))
    for _ in range(2000):  # 10,000 matrices over the five kinds
        cost = random_cost(rng, random_shape(rng), kind)
        row_to_col, col_to_row, total = pt.linear_assignment(cost)
        assigned = check_matching(cost, row_to_col, col_to_row, total)
        want_assigned, want_total = oracle(cost)
        assert assigned == want_assigned, cost
        assert total == pytest.approx(want_total, rel=1e-9, abs=1e-9), cost


def test_large_rectangular_matches_scipy():
    rng = np.random.default_rng(99)
    for shape in [(80, 120), (120, 80), (100, 100)]:
        cost = rng.random(shape)
        row_to_col, col_to_row, total = pt.linear_assignment(cost)
        rows, cols = linear_sum_assignment(cost)
        assert check_matching(cost, row_to_col, col_to_row, total) == min(shape)
        assert total == pytest.approx(cost[rows, cols].sum(), rel=1e-12)


@pytest.mark.parametrize("shape", [(0, 0), (0, 4), (3, 0)])
def test_empty(shape):
    row_to_col, col_to_row, total = pt.linear_assignment(np.zeros(shape))
    np.testing.assert_array_equal(row_to_col, -np.ones(shape[0], dtype=np.int64))
    np.testing.assert_array_equal(col_to_row, -np.ones(shape[1], dtype=np.int64))
    assert total == 0.0


def test_rows_that_cannot_be_assigned_are_minus_one():
    inf = np.inf
    cost = np.array([[0.0, 100.0, inf], [0.0, inf, inf], [inf, inf, inf]])
    row_to_col, col_to_row, total = pt.linear_assignment(cost)
    assert row_to_col.tolist() == [1, 0, -1]
    assert col_to_row.tolist() == [1, 0, -1]
    assert total == 100.0


def test_constant_matrix_gives_identity():
    row_to_col, _, _ = pt.linear_assignment(np.ones((5, 7)))
    assert row_to_col.tolist() == [0, 1, 2, 3, 4]


def test_accepts_integer_and_non_contiguous_arrays():
    rng = np.random.default_rng(5)
    cost = rng.integers(0, 9, size=(6, 8))
    assert pt.linear_assignment(cost)[2] == oracle(cost.astype(float))[1]
    view = rng.random((8, 6)).T
    assert pt.linear_assignment(view)[2] == pytest.approx(oracle(np.ascontiguousarray(view))[1])


@pytest.mark.parametrize(
    ("cost", "message"),
    [
        (np.zeros(3), "cost must have shape (rows, cols), got (3,)"),
        (np.zeros((2, 2, 2)), "cost must have shape (rows, cols), got (2, 2, 2)"),
        (np.array([[0.0, 1.0, 2.0], [3.0, 4.0, np.nan]]),
         "cost[1, 2] is nan; use +inf to forbid a pair"),
        (np.array([[0.0, -np.inf], [1.0, 2.0], [3.0, 4.0]]),
         "cost[0, 1] is -inf; use +inf to forbid a pair"),
        (np.array([[1e300]]),
         "cost[0, 0] is 1e+300; finite costs must have magnitude at most 1e+290"),
    ],
)
def test_bad_input_raises_value_error(cost, message):
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        pt.linear_assignment(cost)
