"""Angular loss with a margin (paper Sec. II-B, Eq. 1; Wang et al., ICCV 2017).

For a reference embedding r, a positive p (same identity) and a negative q, with c = (r + p)/2:

    L_ang = max(0, m + ||r - p||^2 - 4 tan^2(alpha) ||q - c||^2)

(squared norms, as in Wang et al.'s Eq. 5; the paper prints the norms without the square). The
batch loss is the mean over triplets. The gradient pushes q away from c along q - c, which also
lowers r.q and p.q.

On unit vectors (the embedding's output) with s_p = r.p and s_n = r.q = p.q:
||r - p||^2 = 2 (1 - s_p), ||c||^2 = (1 + s_p) / 2, ||q - c||^2 = 1 + (1 + s_p)/2 - 2 q.c.
With the defaults alpha = 45 deg (4 tan^2 alpha = 4) and m = 4 (``defaults.ANGULAR_*``): a
perfect positive (s_p = 1) has zero loss iff s_n <= 1/2 (negative at least 60 deg away); an
orthogonal negative (q.r = q.p = 0) has zero loss iff s_p >= 0. Larger m or smaller alpha
demand more separation.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import math

import torch

from .defaults import ANGULAR_ALPHA, ANGULAR_MARGIN


def angular_loss(
    reference: torch.Tensor,
    positive: torch.Tensor,
    negative: torch.Tensor,
    *,
    alpha: float = ANGULAR_ALPHA,
    margin: float = ANGULAR_MARGIN,
    reduction: str = "mean",
) -> torch.Tensor:
    """Angular loss with margin of (B, D) reference, positive and negative embeddings.

    Args:
        reference, positive, negative: (B, D) float tensors, usually unit vectors (the loss does
            not normalise them).
        alpha: angle in radians, in (0, pi/2).
        margin: m >= 0.
        reduction: ``"mean"`` (a scalar, the default), ``"sum"`` or ``"none"`` (B,).
    """
    if not 0.0 < alpha < math.pi / 2:
        raise ValueError(f"alpha must be in (0, pi/2) radians, got {alpha}")
    if not margin >= 0.0:
        raise ValueError(f"margin must be non-negative, got {margin}")
    shape = reference.shape
    if reference.ndim != 2 or positive.shape != shape or negative.shape != shape:
        raise ValueError(f"reference, positive and negative must all be B x D, got "
                         f"{tuple(reference.shape)}, {tuple(positive.shape)}, "
                         f"{tuple(negative.shape)}")
    centre = 0.5 * (reference + positive)
    k = 4.0 * math.tan(alpha) ** 2
    per_triplet = torch.clamp(
        margin + (reference - positive).pow(2).sum(1) - k * (negative - centre).pow(2).sum(1),
        min=0.0)
    if reduction == "mean":
        return per_triplet.mean()
    if reduction == "sum":
        return per_triplet.sum()
    if reduction == "none":
        return per_triplet
    raise ValueError(f"reduction must be 'mean', 'sum' or 'none', got {reduction!r}")
