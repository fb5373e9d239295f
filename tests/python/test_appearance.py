"""Appearance inside JIPDA (pedtrack/learning/appearance.hpp): the similarity densities and their
ratio against SciPy, the kappa MLE against scipy.optimize, and tracker scenarios: equal
concentrations change nothing; distinct embeddings keep identities through an ambiguous meeting.
"""

import numpy as np
import pytest
from scipy import integrate, optimize, stats

import pedtrack_cpp as pt

KAPPAS = [-20.0, -1.0, 0.0, 1e-9, 0.3, 3.0, 25.0, 200.0]


def scipy_density(s, k):
    """p(s | k) = k e^{ks} / (2 sinh k) via scipy.stats.truncexpon: x = k (1 - s) in [0, 2k]."""
    if k == 0:
        return np.full_like(np.asarray(s, float), 0.5)
    if k < 0:
        return scipy_density(-np.asarray(s), -k)
    return k * stats.truncexpon.pdf(k * (1.0 - np.asarray(s)), b=2.0 * k)


def sample(k, n, rng):
    """Inverse-CDF draws from p(s | k): F(s) = (e^{k (s + 1)} - 1) / (e^{2k} - 1)."""
    u = rng.uniform(size=n)
    if k == 0:
        return 2 * u - 1
    if k < 0:
        return -sample(-k, n, rng)
    return -1.0 + np.log1p(u * np.expm1(2 * k)) / k


@pytest.mark.parametrize("k", KAPPAS)
def test_density_integrates_to_one_and_matches_scipy(k):
    total, err = integrate.quad(
        lambda s: np.exp(pt.appearance_log_density(s, k)), -1.0, 1.0, points=[0.99, -0.99],
        epsabs=1e-13, epsrel=1e-12, limit=200,
    )
    assert total == pytest.approx(1.0, abs=1e-9)
    s = np.linspace(-1, 1, 101)
    np.testing.assert_allclose(np.exp(pt.appearance_log_density(s, k)), scipy_density(s, k),
                               rtol=1e-10, atol=1e-300)


@pytest.mark.parametrize(("ks", "ko"), [(8.0, 0.0), (25.0, 3.0), (2.0, -1.5), (200.0, -200.0)])
def test_ratio_is_the_quotient_of_the_scipy_densities(ks, ko):
    s = np.linspace(-1, 1, 41)
    log_rho = pt.appearance_log_ratio(s, ks, ko)
    expected = np.log(scipy_density(s, ks)) - np.log(scipy_density(s, ko))
    finite = np.isfinite(expected)  # scipy underflows far in the tails of k = +-200
    assert finite.sum() > 20
    np.testing.assert_allclose(log_rho[finite], expected[finite], rtol=1e-10, atol=1e-9)
    assert np.isfinite(log_rho).all(), "the log domain never overflows"
    assert np.all(np.diff(log_rho) > 0), "kappa_same > kappa_other: rho increases with s"
    np.testing.assert_array_equal(pt.appearance_log_ratio(s, 4.0, 4.0), 0.0)


@pytest.mark.parametrize("k", [-6.0, 0.0, 0.05, 1.0, 9.0, 60.0])
def test_kappa_mle_agrees_with_scipy_optimize(k):
    rng = np.random.default_rng(int(abs(k) * 10) + 1)
    s = sample(k, 3000, rng)
    fitted = pt.fit_appearance_kappa(s)

    def nll(kappa):
        return -np.sum(np.log(scipy_density(s, kappa)))

    best = optimize.minimize_scalar(nll, bounds=(-150, 150), method="bounded",
                                    options={"xatol": 1e-10})
    assert fitted == pytest.approx(best.x, abs=1e-5 * max(1.0, abs(fitted)))
    # The MLE solves coth k - 1/k = mean(s): an independent root finder agrees.
    mean = s.mean()
    root = 0.0 if mean == 0 else optimize.brentq(
        lambda x: 1 / np.tanh(x) - 1 / x - mean, 1e-8 * np.sign(mean), 500 * np.sign(mean),
        xtol=1e-14)
    assert fitted == pytest.approx(root, rel=1e-9, abs=1e-9)
    assert pt.appearance_kappa_from_mean(mean) == pytest.approx(root, rel=1e-9, abs=1e-9)


def test_fit_rejects_bad_samples():
    with pytest.raises(ValueError, match=r"similarities\[1\] must be in \[-1, 1\] \(a cosine\), "
                                         r"got 1.5"):
        pt.fit_appearance_kappa(np.array([0.1, 1.5]))
    with pytest.raises(ValueError, match="must not all be 1"):
        pt.fit_appearance_kappa(np.ones(4))
    with pytest.raises(ValueError, match="at least one sample"):
        pt.fit_appearance_kappa(np.zeros(0))
    with pytest.raises(ValueError, match=r"similarities must have shape \(n,\), got \(2, 2\)"):
        pt.fit_appearance_kappa(np.zeros((2, 2)))


def test_config_is_bound_validated_and_off_by_default():
    c = pt.TrackerConfig()
    assert c.appearance.kappa_same == c.appearance.kappa_other == 0.0
    assert c.appearance.memory_momentum == 0.9
    assert "appearance" in c._fields and "report" in c._fields
    a = pt.AppearanceConfig(kappa_same=12.0, kappa_other=1.0)
    c.appearance = a
    assert c.appearance.kappa_same == 12.0
    with pytest.raises(ValueError,
                       match=r"appearance.kappa_same must be >= appearance.kappa_other"):
        pt.AppearanceConfig(kappa_other=2.0)
    with pytest.raises(ValueError, match=r"appearance.memory_momentum must be in \[0, 1\), got 1"):
        pt.AppearanceConfig(memory_momentum=1.0)
    with pytest.raises(ValueError, match=r"appearance.kappa_same must be in \[-200, 200\]"):
        pt.AppearanceConfig(kappa_same=1e3)


# ---- tracker scenarios (ground plane, metres) ----------------------------------------------------

DT = 0.04
AREA = 900.0


def boxes_at(points, w=0.5, h=1.7):
    points = np.atleast_2d(np.asarray(points, float))
    half = np.array([w / 2, h / 2])
    return np.hstack([points - half, points + half])


def test_equal_kappas_reproduce_the_kinematic_tracker_exactly():
    config = pt.TrackerConfig(surveillance_area=AREA, default_dt=DT)
    config.appearance = pt.AppearanceConfig(kappa_same=5.0, kappa_other=5.0)
    with_e, without = pt.Tracker(config), pt.Tracker(config)
    rng = np.random.default_rng(4)
    for k in range(200):
        n = 5 + rng.integers(0, 3)
        pts = np.column_stack([np.arange(n) * 2.0 + 0.02 * k, np.full(n, 4.0)])
        pts += rng.normal(0, 0.05, pts.shape)
        emb = rng.normal(size=(n, 16))
        a = with_e.step(boxes_at(pts), np.ones(n), embeddings=emb, timestamp=k * DT)
        b = without.step(boxes_at(pts), np.ones(n), timestamp=k * DT)
        np.testing.assert_array_equal(a.ids, b.ids)
        np.testing.assert_array_equal(a.boxes, b.boxes)
        np.testing.assert_array_equal(a.existence, b.existence)
        np.testing.assert_array_equal(a.detection, b.detection)


def unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


class Meeting:
    """A walks right, B walks left; they meet at x = 4, stand at the same spot for 1.2 s, then
    part, each going back the way it came. The constant-velocity prior, still carrying the
    approach velocities, favours the other pairing: they "cross"."""

    D = 32

    def __init__(self, seed):
        self.rng = np.random.default_rng(seed)
        proto_a = unit(self.rng.normal(size=self.D))
        r = self.rng.normal(size=self.D)
        ortho = unit(r - proto_a * (r @ proto_a))
        # Two look-alikes: cos(prototype A, prototype B) = 0.3.
        self.protos = {"a": proto_a, "b": unit(0.3 * proto_a + np.sqrt(1 - 0.09) * ortho)}

    @staticmethod
    def truth(t):
        walk, stop = 2.5, 1.2  # walk 2.5 s to the meeting point, stand 1.2 s
        if t < walk:
            dx = -2.5 + t
        elif t < walk + stop:
            dx = 0.0
        else:
            dx = -(t - walk - stop)
        return {"a": np.array([4.0 + dx, 5.0]), "b": np.array([4.0 - dx, 5.0])}

    def embed(self, who, n=1):
        return unit(self.protos[who] + self.rng.normal(0, 0.08, size=(n, self.D)))

    frames = int(6.0 / DT)


def similarity_samples(seed, n=400):
    """Cosine similarities of pairs of detections of one identity and of two identities."""
    m = Meeting(seed)
    a1, a2, b1 = m.embed("a", n), m.embed("a", n), m.embed("b", n)
    return np.sum(a1 * a2, axis=1), np.sum(a1 * b1, axis=1)


def run_meeting(seed, config, with_embeddings):
    m = Meeting(seed)
    tracker = pt.Tracker(config)
    owner = None
    for k in range(m.frames):
        t = k * DT
        truth = m.truth(t)
        order = m.rng.permutation(["a", "b"])
        pts = np.array([truth[w] + m.rng.normal(0, 0.05, 2) for w in order])
        emb = np.vstack([m.embed(w) for w in order])
        res = tracker.step(boxes_at(pts), np.ones(2), timestamp=t,
                           embeddings=emb if with_embeddings else None)
        if k == 30:  # identities before the meeting
            owner = {int(i): order[d] for i, d in zip(res.ids, res.detection) if d >= 0}
    # After parting: each confirmed track must sit on the pedestrian it started on.
    correct = 0
    for tid, box, conf in zip(res.ids, res.boxes, res.confirmed):
        centre = (box[:2] + box[2:]) / 2
        nearest = min(truth, key=lambda w: np.linalg.norm(truth[w] - centre))
        correct += bool(conf) and owner.get(int(tid)) == nearest
    return correct == 2 and len(res) == 2


def test_distinct_embeddings_keep_identities_through_an_ambiguous_meeting():
    same, other = similarity_samples(100)
    kappa_same, kappa_other = pt.fit_appearance_kappa(same), pt.fit_appearance_kappa(other)
    # Pairs of detections: cos ~0.83 within an identity, ~0.26 between the two.
    assert 4 < kappa_same < 8 and 0 < kappa_other < 2
    config = pt.TrackerConfig(surveillance_area=AREA, default_dt=DT)
    config.appearance = pt.AppearanceConfig(kappa_same=kappa_same, kappa_other=kappa_other)
    seeds = range(8)
    kinematic = [run_meeting(s, pt.TrackerConfig(surveillance_area=AREA, default_dt=DT), False)
                 for s in seeds]
    appearance = [run_meeting(s, config, True) for s in seeds]
    assert all(appearance), f"appearance JIPDA kept identities in {sum(appearance)}/8 runs"
    # Kinematically the tracks keep their approach velocities and swap (measured: every run).
    assert not any(kinematic), f"kinematic JIPDA kept identities in {sum(kinematic)}/8 runs"
