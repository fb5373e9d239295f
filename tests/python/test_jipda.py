"""Tests of pedtrack_cpp.jipda_association against independent oracles written from the paper's
equations (Sec. "Joint Integrated Probabilistic Data Association"):

  P(A) = C prod_{j in T0} (1 - P_D P_G r_j) prod_{j in T1} P_D P_G r_j g_ij / lambda
  P(H^j, H_i^j | Z) = sum_{A in A(i,j)} P(A)
  P(H^j, H_0^j | Z) = (1 - P_D P_G) r_j / (1 - P_D P_G r_j) sum_{A in A(0,j)} P(A)
  r_j^+ = P(H^j, H_0^j | Z) + sum_i P(H^j, H_i^j | Z),  beta = P(...) / r_j^+

* brute force: every joint event from itertools.product over each track's choices;
* a partition-function oracle for large clusters: Z by a plain dynamic programme over tracks in
  their given order, keyed by the frozenset of used measurements still gated by a later track,
  and every marginal as a ratio of partition functions with a track (and a measurement) removed:
  P(A(i, j)) = w_ij Z(-j, -i) / Z, P(A(0, j)) = a_j Z(-j) / Z. It shares no code or idea of the
  engine's ordering, bitmasks, scaling or backward pass.
"""

import itertools
import math
import random
import re

import numpy as np
import pytest

import pedtrack_cpp as pt


def _finish(r, pd, pg, miss_marginal, joint):
    """eq:p_exist_not_detected .. eq:beta_a_posteriori from the event marginals."""
    t, m = joint.shape
    beta = np.zeros((t, m + 1))
    existence = np.zeros(t)
    for j in range(t):
        p0 = (1.0 - pd * pg) * r[j] / (1.0 - pd * pg * r[j]) * miss_marginal[j]
        post = p0 + joint[j].sum()
        existence[j] = post
        if post == 0.0:
            beta[j, 0] = 1.0
        else:
            beta[j, 0] = p0 / post
            beta[j, 1:] = joint[j] / post
    return beta, existence


def brute_force(g, r, pd, pg, lam):
    t, m = g.shape
    choices = [[-1] + [i for i in range(m) if g[j, i] > 0.0] for j in range(t)]
    total = 0.0
    miss = np.zeros(t)
    joint = np.zeros((t, m))
    for event in itertools.product(*choices):
        taken = [i for i in event if i >= 0]
        if len(taken) != len(set(taken)):
            continue
        weight = 1.0
        for j, i in enumerate(event):
            if i < 0:
                weight *= 1.0 - pd * pg * r[j]
            else:
                weight *= pd * pg * r[j] * g[j, i] / lam
        total += weight
        for j, i in enumerate(event):
            if i < 0:
                miss[j] += weight
            else:
                joint[j, i] += weight
    miss /= total
    joint /= total
    beta, existence = _finish(r, pd, pg, miss, joint)
    return beta, existence, joint


def partition_oracle(g, r, pd, pg, lam):
    t, m = g.shape
    gated = [set(np.flatnonzero(g[j] > 0.0).tolist()) for j in range(t)]

    def z(skip_track=None, skip_meas=None):
        tracks = [j for j in range(t) if j != skip_track]
        states = {frozenset(): 1.0}
        for k, j in enumerate(tracks):
            later = set().union(*[gated[q] for q in tracks[k + 1 :]])
            nxt = {}
            for used, weight in states.items():
                key = frozenset(used & later)
                nxt[key] = nxt.get(key, 0.0) + weight * (1.0 - pd * pg * r[j])
                for i in gated[j]:
                    if i in used or i == skip_meas:
                        continue
                    key = frozenset((used | {i}) & later)
                    w = pd * pg * r[j] * g[j, i] / lam
                    nxt[key] = nxt.get(key, 0.0) + weight * w
            states = nxt
        return sum(states.values())

    total = z()
    miss = np.zeros(t)
    joint = np.zeros((t, m))
    for j in range(t):
        rest = z(skip_track=j)
        miss[j] = (1.0 - pd * pg * r[j]) * rest / total
        for i in gated[j]:
            joint[j, i] = pd * pg * r[j] * g[j, i] / lam * z(skip_track=j, skip_meas=i) / total
    beta, existence = _finish(r, pd, pg, miss, joint)
    return beta, existence, joint


def random_scene(rng, max_tracks=8, max_meas=8, max_events=2000):
    """A scene with random gates (zeros), existences (0 and 1 included), P_D, P_G and clutter.
    Gates are dropped at random until the product of the tracks' choice counts is at most
    max_events, which keeps itertools.product affordable."""
    t = rng.randint(1, max_tracks)
    m = rng.randint(0, max_meas)
    density = rng.uniform(0.1, 0.9)
    g = np.zeros((t, m))
    for j in range(t):
        for i in range(m):
            if rng.random() < density:
                g[j, i] = math.exp(rng.uniform(-3.0, 3.0))
    while math.prod(1 + int(np.count_nonzero(row)) for row in g) > max_events:
        nz = np.argwhere(g > 0.0)
        j, i = nz[rng.randrange(len(nz))]
        g[j, i] = 0.0
    r = np.array([rng.choice([0.0, 1.0, rng.random(), rng.random(), rng.random()]) for _ in range(t)])
    pd = rng.choice([1.0, rng.uniform(0.3, 1.0)])
    pg = rng.uniform(0.3, 0.999)
    lam = math.exp(rng.uniform(-3.0, 3.0))
    return g, r, pd, pg, lam


def band(rng, tracks, width=3):
    """Track j gates measurements j .. j + width - 1: one chain-shaped cluster."""
    g = np.zeros((tracks, tracks + width - 1))
    for j in range(tracks):
        for k in range(width):
            g[j, j + k] = rng.uniform(0.05, 3.0)
    return g


def assert_close(result, beta, existence, joint, tol):
    np.testing.assert_allclose(result.beta, beta, rtol=0.0, atol=tol)
    np.testing.assert_allclose(result.existence, existence, rtol=0.0, atol=tol)
    np.testing.assert_allclose(result.joint, joint, rtol=0.0, atol=tol)
    np.testing.assert_allclose(
        result.measurement_unassigned, 1.0 - joint.sum(axis=0), rtol=0.0, atol=tol
    )


def test_matches_brute_force_on_random_scenes():
    rng = random.Random(1234)
    multi_track_clusters = 0
    for _ in range(2000):
        g, r, pd, pg, lam = random_scene(rng)
        result = pt.jipda_association(g, r, pd, pg, lam)
        beta, existence, joint = brute_force(g, r, pd, pg, lam)
        assert_close(result, beta, existence, joint, 1e-9)
        np.testing.assert_allclose(result.beta.sum(axis=1), 1.0, rtol=0.0, atol=1e-12)
        assert result.approximated_clusters == 0
        multi_track_clusters += result.largest_cluster > 1
    assert multi_track_clusters > 500  # the scenes exercise joint events, not only singletons


def test_clusters_are_the_components_of_the_validation_graph():
    rng = random.Random(99)
    for _ in range(300):
        g, r, pd, pg, lam = random_scene(rng)
        result = pt.jipda_association(g, r, pd, pg, lam)
        t = g.shape[0]
        # Independent components: tracks linked when they gate a common measurement.
        label = list(range(t))
        for a in range(t):
            for b in range(a + 1, t):
                if np.any((g[a] > 0.0) & (g[b] > 0.0)):
                    old, new = label[b], label[a]
                    label = [new if x == old else x for x in label]
        firsts = sorted({min(k for k in range(t) if label[k] == x) for x in label})
        expected = [firsts.index(min(k for k in range(t) if label[k] == label[j])) for j in range(t)]
        assert result.cluster_of_track == expected
        assert result.cluster_sizes == [expected.count(c) for c in range(len(firsts))]
        assert result.largest_cluster == max(result.cluster_sizes)
        # Solving each cluster on its own gives the same answer.
        for c in range(len(firsts)):
            rows = [j for j in range(t) if expected[j] == c]
            sub = pt.jipda_association(g[rows], r[rows], pd, pg, lam)
            np.testing.assert_allclose(sub.beta, result.beta[rows], rtol=0.0, atol=1e-12)
            np.testing.assert_allclose(sub.existence, result.existence[rows], rtol=0.0, atol=1e-12)


def test_single_track_is_the_ipda_update():
    rng = random.Random(5)
    for _ in range(200):
        m = rng.randint(0, 6)
        g = np.array([[rng.choice([0.0, math.exp(rng.uniform(-3, 3))]) for _ in range(m)]])
        r = rng.random()
        pd, pg, lam = rng.uniform(0.2, 1.0), rng.uniform(0.2, 0.99), rng.uniform(0.1, 5.0)
        # IPDA (Musicki 1994): with delta = P_D P_G (1 - sum_i g_i / lambda),
        # r^+ = (1 - delta) r / (1 - delta r), beta_i = P_D P_G g_i / lambda / (1 - delta),
        # beta_0 = (1 - P_D P_G) / (1 - delta).
        s = g[0].sum() / lam
        delta = pd * pg * (1.0 - s)
        result = pt.jipda_association(g, np.array([r]), pd, pg, lam)
        assert result.existence[0] == pytest.approx((1.0 - delta) * r / (1.0 - delta * r), abs=1e-12)
        assert result.beta[0, 0] == pytest.approx((1.0 - pd * pg) / (1.0 - delta), abs=1e-12)
        np.testing.assert_allclose(
            result.beta[0, 1:], pd * pg * g[0] / lam / (1.0 - delta), rtol=0.0, atol=1e-12
        )


def test_zero_and_full_existence():
    g = np.array([[1.0, 0.5], [0.7, 2.0]])
    result = pt.jipda_association(g, np.array([0.0, 1.0]), 1.0, 0.9, 0.3)
    assert result.existence[0] == 0.0
    assert result.beta[0].tolist() == [1.0, 0.0, 0.0]
    assert result.existence[1] == pytest.approx(1.0, abs=1e-15)
    assert np.all(result.joint[0] == 0.0)


@pytest.mark.parametrize("tracks", [20, 25, 30])
def test_large_band_clusters_are_exact(tracks):
    rng = random.Random(tracks)
    g = band(rng, tracks)
    r = np.array([rng.uniform(0.05, 1.0) for _ in range(tracks)])
    pd, pg, lam = 0.95, 0.99, 0.8
    result = pt.jipda_association(g, r, pd, pg, lam)
    assert result.largest_cluster == tracks
    assert result.approximated_clusters == 0
    assert_close(result, *partition_oracle(g, r, pd, pg, lam), 1e-9)


def test_large_shuffled_overlapping_cluster_is_exact():
    # 24 tracks, each gating 3 measurements drawn from a window of 5 around it, then tracks and
    # measurements shuffled: the engine has to find a narrow order by itself.
    rng = random.Random(77)
    t, m = 24, 28
    g = np.zeros((t, m))
    for j in range(t):
        for i in rng.sample(range(j, j + 5), 3):
            g[j, i] = rng.uniform(0.05, 3.0)
    r = np.array([rng.uniform(0.05, 1.0) for _ in range(t)])
    pd, pg, lam = 0.9, 0.95, 1.3
    reference = partition_oracle(g, r, pd, pg, lam)  # natural order: narrow
    pt_perm = rng.sample(range(t), t)
    pm_perm = rng.sample(range(m), m)
    shuffled = pt.jipda_association(g[np.ix_(pt_perm, pm_perm)], r[pt_perm], pd, pg, lam)
    assert shuffled.approximated_clusters == 0
    beta = reference[0][pt_perm][:, [0] + [1 + i for i in pm_perm]]
    np.testing.assert_allclose(shuffled.beta, beta, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(shuffled.existence, reference[1][pt_perm], rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(
        shuffled.joint, reference[2][np.ix_(pt_perm, pm_perm)], rtol=0.0, atol=1e-9
    )


def test_approximation_is_reported_and_close_on_sparse_scenes():
    rng = random.Random(8)
    # A path-shaped validation graph (track j gates j and j + 1) is a tree: belief propagation is
    # exact there.
    g = band(rng, 15, width=2)
    r = np.array([rng.uniform(0.05, 1.0) for _ in range(15)])
    exact = pt.jipda_association(g, r, 0.95, 0.99, 0.8)
    approx = pt.jipda_association(g, r, 0.95, 0.99, 0.8, max_exact_nodes=1)
    assert exact.approximated_clusters == 0 and approx.approximated_clusters == 1
    assert approx.hypothesis_nodes == 0
    np.testing.assert_allclose(approx.beta, exact.beta, rtol=0.0, atol=1e-9)
    # A sparse loopy scene: 40 tracks in pairs/triples of overlapping gates with clutter-level
    # weights. Documented tolerance: 0.03 on beta and existence (measured: 0.018 and 0.010).
    g = np.zeros((40, 62))
    for j in range(40):
        for i in rng.sample(range(int(1.5 * j), int(1.5 * j) + 4), 2):
            g[j, i] = rng.uniform(0.05, 2.0)
    r = np.array([rng.uniform(0.3, 1.0) for _ in range(40)])
    exact = pt.jipda_association(g, r, 0.9, 0.99, 1.0)
    approx = pt.jipda_association(g, r, 0.9, 0.99, 1.0, max_exact_nodes=1)
    assert exact.approximated_clusters == 0
    ungated_tracks = int(np.sum(~np.any(g > 0.0, axis=1)))  # closed form, never approximated
    assert approx.approximated_clusters == len(approx.cluster_sizes) - ungated_tracks
    np.testing.assert_allclose(approx.beta, exact.beta, rtol=0.0, atol=0.03)
    np.testing.assert_allclose(approx.existence, exact.existence, rtol=0.0, atol=0.03)
    np.testing.assert_allclose(approx.beta.sum(axis=1), 1.0, rtol=0.0, atol=1e-12)


def test_result_arrays_and_default_bound():
    g = np.array([[1.0, 0.0, 2.0], [0.0, 0.5, 1.0]])
    result = pt.jipda_association(g, np.array([0.5, 0.8]), 0.9, 0.9, 1.0)
    assert result.beta.shape == (2, 4) and result.beta.dtype == np.float64
    assert result.existence.shape == (2,)
    assert result.joint.shape == (2, 3)
    assert result.measurement_unassigned.shape == (3,)
    assert result.cluster_of_track == [0, 0]
    assert result.hypothesis_nodes > 0
    assert "JipdaResult(tracks=2" in repr(result)
    default = pt.JipdaConfig().max_exact_nodes
    assert re.search(rf"max_exact_nodes: [^=]+ = {default}[,)]", pt.jipda_association.__doc__)
    assert pt.JipdaConfig(max_exact_nodes=7).max_exact_nodes == 7
    # Non-contiguous and integer inputs are accepted (copied).
    again = pt.jipda_association(np.asfortranarray(g), [0.5, 0.8], 0.9, 0.9, 1.0)
    np.testing.assert_array_equal(again.beta, result.beta)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"p_detect": 1.5}, r"^p_detect must be in \(0, 1\], got 1.5$"),
        ({"p_detect": 0.0}, r"^p_detect must be in \(0, 1\], got 0$"),
        ({"p_gate": 1.0}, r"^p_gate must be in \(0, 1\), got 1$"),
        ({"clutter_density": 0.0}, r"^clutter_density must be positive and finite, got 0$"),
        ({"clutter_density": math.inf}, r"^clutter_density must be positive and finite, got inf$"),
        ({"max_exact_nodes": 0}, r"^max_exact_nodes must be at least 1, got 0$"),
        ({"existence": np.array([0.5, -0.1])}, r"^existence\[1\] must be in \[0, 1\], got -0.1$"),
        ({"existence": np.array([math.nan, 0.5])}, r"^existence\[0\] must be in \[0, 1\], got nan$"),
        (
            {"existence": np.array([0.5, 0.5, 0.5])},
            r"^existence must have 2 entries \(one per row of likelihood\), got 3$",
        ),
        (
            {"likelihood": np.array([[1.0, 0.0, 2.0], [0.0, math.nan, 1.0]])},
            r"^likelihood\[1, 1\] must be finite and >= 0, got nan$",
        ),
        (
            {"likelihood": np.array([[1.0, 0.0, -2.0], [0.0, 1.0, 1.0]])},
            r"^likelihood\[0, 2\] must be finite and >= 0, got -2$",
        ),
        (
            {"likelihood": np.array([[1.0, 0.0, math.inf], [0.0, 1.0, 1.0]])},
            r"^likelihood\[0, 2\] must be finite and >= 0, got inf$",
        ),
        ({"likelihood": np.ones(3)}, r"^likelihood must have shape \(T, M\), got \(3,\)$"),
        ({"existence": np.ones((2, 1))}, r"^existence must have shape \(T,\), got \(2, 1\)$"),
    ],
)
def test_bad_inputs_raise_value_error(kwargs, message):
    args = {
        "likelihood": np.array([[1.0, 0.0, 2.0], [0.0, 0.5, 1.0]]),
        "existence": np.array([0.5, 0.8]),
        "p_detect": 0.9,
        "p_gate": 0.9,
        "clutter_density": 1.0,
    }
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        pt.jipda_association(**args)
