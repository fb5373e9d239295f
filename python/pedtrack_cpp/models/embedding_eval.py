"""Evaluating the correspondence embedding (paper Fig. 3).

For every sequence, each kept ground-truth box (considered pedestrian rows with visibility >=
``min_visibility``, frames whose image exists) is cropped and embedded. The similarity of two
unit embeddings is their scalar product mapped to [0, 1], ``(1 + e_i . e_j) / 2``. For each
frame gap g:

* positives: the same identity in frames f and f + g;
* negatives: different identities in frames f and f + g;
* ROC AUC: the probability that a random positive pair is more similar than a random negative
  pair at the same gap (Mann-Whitney U statistic, ties count 1/2);
* rank-1: for each box in frame f whose identity is also in frame f + g, whether the most
  similar box of frame f + g has its identity.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import json
import os
from collections.abc import Sequence as SequenceABC
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

import numpy as np
import torch

from . import _deps
from .crops import crop_and_resize, read_frame
from .defaults import CROP_SIZE, EMBED_BATCH_SIZE, EVAL_GAPS, MIN_VISIBILITY
from .detector import resolve_device
from .embedding import EmbeddingNet
from .mot import Sequence

DEFAULT_GAPS = EVAL_GAPS


def roc_auc(positive: np.ndarray, negative: np.ndarray) -> float:
    """ROC AUC P(pos > neg) + P(pos == neg) / 2 via average ranks; NaN if either is empty."""
    pos = np.asarray(positive, dtype=np.float64).ravel()
    neg = np.asarray(negative, dtype=np.float64).ravel()
    if pos.size == 0 or neg.size == 0:
        return float("nan")
    values = np.concatenate([pos, neg])
    unique, inverse, counts = np.unique(values, return_inverse=True, return_counts=True)
    first_rank = np.cumsum(counts) - counts + 1  # rank (from 1) of each unique value's first
    average_rank = first_rank + (counts - 1) / 2.0
    ranks = average_rank[inverse]
    u = ranks[: pos.size].sum() - pos.size * (pos.size + 1) / 2.0
    return float(u / (pos.size * neg.size))


@dataclass
class GapResult:
    gap: int
    positive: np.ndarray  # (P,) mapped similarities of same-identity pairs
    negative: np.ndarray  # (N,) mapped similarities of different-identity pairs
    auc: float
    rank1: float
    queries: int

    def summary(self) -> dict[str, float]:
        return {"gap": self.gap, "auc": self.auc, "rank1": self.rank1, "queries": self.queries,
                "positive_pairs": int(self.positive.size),
                "negative_pairs": int(self.negative.size),
                "positive_mean": float(np.mean(self.positive)) if self.positive.size else np.nan,
                "negative_mean": float(np.mean(self.negative)) if self.negative.size else np.nan}


@dataclass
class EmbeddingEvaluation:
    """Similarity distributions and scores per frame gap (see the module docstring)."""

    gaps: list[GapResult]
    sequences: list[str] = field(default_factory=list)
    boxes: int = 0

    def summary(self) -> dict:
        return {"sequences": self.sequences, "boxes": self.boxes,
                "gaps": [g.summary() for g in self.gaps]}

    def save_json(self, path: Union[str, os.PathLike]) -> None:
        Path(path).write_text(json.dumps(self.summary(), indent=2) + "\n")

    def plot(self, path: Union[str, os.PathLike], *, title: str = "") -> None:
        """Histograms of the similarities per gap vs different identities, as a PNG."""
        figure = _deps.matplotlib_figure()
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        fig = figure.Figure(figsize=(6.4, 4.0), dpi=120)
        FigureCanvasAgg(fig)
        ax = fig.add_subplot(1, 1, 1)
        bins = np.linspace(0.0, 1.0, 51)
        negatives = np.concatenate([g.negative for g in self.gaps])
        if negatives.size:
            ax.hist(negatives, bins=bins, density=True, color="0.6", alpha=0.6,
                    label="different identities")
        for g in self.gaps:
            if g.positive.size:
                ax.hist(g.positive, bins=bins, density=True, histtype="step", linewidth=1.6,
                        label=f"same identity, {g.gap} frame{'s' if g.gap > 1 else ''} apart "
                              f"(AUC {g.auc:.3f})")
        ax.set_xlabel("similarity (1 + scalar product) / 2")
        ax.set_ylabel("density")
        ax.set_xlim(0.0, 1.0)
        if title:
            ax.set_title(title)
        ax.legend(loc="upper left", fontsize="small")
        fig.tight_layout()
        fig.savefig(str(path))


def embed_sequence(net: EmbeddingNet, seq: Sequence, *, min_visibility: float = MIN_VISIBILITY,
                   frames: Optional[SequenceABC[int]] = None,
                   device: Union[None, str, torch.device] = None, batch_size: int = EMBED_BATCH_SIZE
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Embed the kept gt boxes of ``frames`` (default: all frames with images)
    -> frames (N,), ids (N,), embeddings (N, D) float32."""
    dev = resolve_device(device)
    gt = seq.gt.subset(seq.gt.pedestrians(min_visibility=min_visibility))
    allowed = seq.available_frames()
    if frames is not None:
        allowed = np.intersect1d(allowed, np.asarray(frames))
    keep = np.isin(gt.frames, allowed)
    gt = gt.subset(np.flatnonzero(keep))
    crops = np.zeros((len(gt), CROP_SIZE[0], CROP_SIZE[1], 3), dtype=np.uint8)
    for frame in np.unique(gt.frames):
        image = read_frame(seq.frame_path(int(frame)))
        for i in np.flatnonzero(gt.frames == frame):
            crops[i] = crop_and_resize(image, gt.boxes[i])
    net.eval().to(dev, memory_format=torch.channels_last)
    out = []
    with torch.inference_mode():
        for i in range(0, len(crops), batch_size):
            x = torch.from_numpy(crops[i:i + batch_size]).to(dev).permute(0, 3, 1, 2).float() / 255
            x = x.contiguous(memory_format=torch.channels_last)
            out.append(net(x).float().cpu().numpy())
    emb = np.concatenate(out) if out else np.zeros((0, net.embedding_dim), np.float32)
    return gt.frames, gt.ids, emb


def evaluate_embedding(
    net: EmbeddingNet,
    sequences: SequenceABC[Sequence],
    *,
    gaps: SequenceABC[int] = DEFAULT_GAPS,
    min_visibility: float = MIN_VISIBILITY,
    device: Union[None, str, torch.device] = None,
    batch_size: int = EMBED_BATCH_SIZE,
    frames: Optional[SequenceABC[SequenceABC[int]]] = None,
    progress: bool = False,
) -> EmbeddingEvaluation:
    """Similarity distributions, ROC AUC and rank-1 per frame gap over ``sequences``.

    ``frames`` optionally restricts each sequence to the given frame numbers (e.g. held-out
    frames of a training sequence).
    """
    if frames is not None and len(frames) != len(sequences):
        raise ValueError(f"frames must list frames for each of the {len(sequences)} sequences, "
                         f"got {len(frames)} lists")
    pos: dict[int, list[np.ndarray]] = {g: [] for g in gaps}
    neg: dict[int, list[np.ndarray]] = {g: [] for g in gaps}
    hits: dict[int, int] = {g: 0 for g in gaps}
    queries: dict[int, int] = {g: 0 for g in gaps}
    boxes = 0
    tqdm = _deps.tqdm().tqdm
    for k, seq in enumerate(tqdm(sequences, desc="embedding", disable=not progress, leave=False)):
        box_frames, ids, emb = embed_sequence(
            net, seq, min_visibility=min_visibility, device=device, batch_size=batch_size,
            frames=None if frames is None else frames[k])
        boxes += len(box_frames)
        for g in gaps:
            for f in np.unique(box_frames):
                a = np.flatnonzero(box_frames == f)
                b = np.flatnonzero(box_frames == f + g)
                if a.size == 0 or b.size == 0:
                    continue
                sim = (1.0 + emb[a] @ emb[b].T) / 2.0
                same = ids[a][:, None] == ids[b][None, :]
                pos[g].append(sim[same])
                neg[g].append(sim[~same])
                for row in np.flatnonzero(same.any(axis=1)):
                    queries[g] += 1
                    hits[g] += bool(same[row, int(np.argmax(sim[row]))])
    results = []
    for g in gaps:
        p = np.concatenate(pos[g]) if pos[g] else np.zeros(0)
        n = np.concatenate(neg[g]) if neg[g] else np.zeros(0)
        results.append(GapResult(g, p, n, roc_auc(p, n),
                                 hits[g] / queries[g] if queries[g] else float("nan"),
                                 queries[g]))
    return EmbeddingEvaluation(results, [s.name for s in sequences], boxes)
