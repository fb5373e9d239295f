"""pedtrack_cpp.models.losses: the angular loss against a direct NumPy formula and gradcheck."""

import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from pedtrack_cpp.models import angular_loss  # noqa: E402
from pedtrack_cpp.models.defaults import ANGULAR_ALPHA, ANGULAR_MARGIN  # noqa: E402


def unit(rng, n, d):
    x = rng.standard_normal((n, d))
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def numpy_loss(r, p, q, alpha, m):
    """L = max(0, m + |r - p|^2 - 4 tan^2(alpha) |q - (r + p)/2|^2), row by row."""
    out = []
    for ri, pi, qi in zip(r, p, q):
        c = [(a + b) / 2 for a, b in zip(ri, pi)]
        rp = sum((a - b) ** 2 for a, b in zip(ri, pi))
        qc = sum((a - b) ** 2 for a, b in zip(qi, c))
        out.append(max(0.0, m + rp - 4 * math.tan(alpha) ** 2 * qc))
    return np.array(out)


@pytest.mark.parametrize("alpha_deg, margin", [(45.0, 4.0), (36.0, 0.0), (30.0, 1.5)])
def test_matches_numpy_formula(alpha_deg, margin):
    rng = np.random.default_rng(3)
    r, p, q = unit(rng, 40, 8), unit(rng, 40, 8), unit(rng, 40, 8)
    alpha = math.radians(alpha_deg)
    expected = numpy_loss(r, p, q, alpha, margin)
    t = [torch.from_numpy(a) for a in (r, p, q)]
    got = angular_loss(*t, alpha=alpha, margin=margin, reduction="none")
    np.testing.assert_allclose(got.numpy(), expected, rtol=1e-12, atol=1e-12)
    assert float(angular_loss(*t, alpha=alpha, margin=margin)) == pytest.approx(expected.mean())
    assert float(angular_loss(*t, alpha=alpha, margin=margin, reduction="sum")) == \
        pytest.approx(expected.sum())
    # both branches of the hinge are exercised
    assert (expected == 0).any() and (expected > 0).any()


def test_default_zero_loss_regions_on_unit_vectors():
    """Documented: with alpha = 45 deg, m = 4, r = p has zero loss iff r.q <= 1/2."""
    assert ANGULAR_ALPHA == pytest.approx(math.pi / 4) and ANGULAR_MARGIN == 4.0
    r = torch.tensor([[1.0, 0.0, 0.0]], dtype=torch.float64)
    for s in (0.3, 0.49, 0.51, 0.9):
        q = torch.tensor([[s, math.sqrt(1 - s * s), 0.0]], dtype=torch.float64)
        loss = float(angular_loss(r, r, q))
        assert (loss == 0.0) == (s <= 0.5), s
    # an orthogonal negative: zero loss iff r.p >= 0
    q = torch.tensor([[0.0, 0.0, 1.0]], dtype=torch.float64)
    for s in (-0.2, 0.1):
        p = torch.tensor([[s, math.sqrt(1 - s * s), 0.0]], dtype=torch.float64)
        assert (float(angular_loss(r, p, q)) == 0.0) == (s >= 0), s


def test_gradcheck_float64():
    rng = np.random.default_rng(7)
    # a margin big enough that every triplet is inside the hinge (the max is not differentiable
    # at 0), and random unit vectors
    args = [torch.tensor(unit(rng, 6, 5), dtype=torch.float64, requires_grad=True)
            for _ in range(3)]
    assert bool((angular_loss(*args, margin=20.0, reduction="none") > 0).all())
    assert torch.autograd.gradcheck(lambda r, p, q: angular_loss(r, p, q, margin=20.0), args)
    assert torch.autograd.gradcheck(
        lambda r, p, q: angular_loss(r, p, q, margin=20.0, reduction="none"), args)


def test_gradient_pushes_negative_away_from_centre():
    r = torch.tensor([[1.0, 0.0]], dtype=torch.float64)
    p = torch.tensor([[0.8, 0.6]], dtype=torch.float64)
    q = torch.tensor([[0.96, 0.28]], dtype=torch.float64, requires_grad=True)
    loss = angular_loss(r, p, q)
    assert float(loss.detach()) > 0
    loss.backward()
    c = (r + p) / 2
    # gradient descent moves q along +(q - c)
    step = -q.grad
    assert float((step * (q.detach() - c)).sum()) > 0


def test_rejects_bad_arguments():
    x = torch.zeros(2, 3)
    with pytest.raises(ValueError, match=r"alpha must be in \(0, pi/2\) radians, got 2"):
        angular_loss(x, x, x, alpha=2.0)
    with pytest.raises(ValueError, match="margin must be non-negative, got -1"):
        angular_loss(x, x, x, margin=-1.0)
    with pytest.raises(ValueError, match="must all be B x D"):
        angular_loss(x, x, torch.zeros(3, 3))
    with pytest.raises(ValueError, match="reduction must be"):
        angular_loss(x, x, x, reduction="max")
