"""Training triplets for the correspondence embedding (paper Sec. II-C).

From MOT16/17 ground truth (``pedtrack_cpp.models.mot``), keeping only considered pedestrian
rows (class 1) with visibility >= 0.5 ("we removed all training samples with occlusion level
greater than 50 %"), each triplet holds

* a reference box r;
* a positive p: the same identity, 1 to ``max_gap`` (default 4, "less than 5") frames away;
* a negative q: with probability ``easy_negative_prob`` an easy negative, i.e. a random box in
  the reference's frame that intersects no ground-truth box of that frame (any row of the file,
  whatever its class, visibility or flag); otherwise a random box of a random other identity
  of the same sequence.

Easy negatives are drawn once per frame at construction (a pool of ``easy_per_frame`` boxes
whose heights and aspect ratios are drawn from the sequence's kept boxes), so a fixed set of
crops serves every epoch. Everything is deterministic given ``seed``: ``epoch(e)`` returns the
same triplets for the same (seed, e).
"""

from __future__ import annotations

from collections.abc import Sequence as SequenceABC
from dataclasses import dataclass
from typing import Optional

import numpy as np

from .defaults import (EASY_NEGATIVE_PROB, EASY_NEGATIVES_PER_FRAME, MAX_POSITIVE_GAP,
                       MIN_VISIBILITY)
from .mot import Sequence

EASY_IDENTITY = -1
"""Identity of easy negatives (background boxes)."""


@dataclass(frozen=True)
class BoxRef:
    """A box to crop: sequence index, frame (from 1), (x, y, w, h) pixels, identity (-1: none)."""

    sequence: int
    frame: int
    box: tuple[float, float, float, float]
    identity: int


@dataclass(frozen=True)
class Triplet:
    reference: BoxRef
    positive: BoxRef
    negative: BoxRef

    @property
    def easy(self) -> bool:
        return self.negative.identity == EASY_IDENTITY


def boxes_intersect(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether (x, y, w, h) boxes ``a`` (4,) and ``b`` (N, 4) share interior area -> (N,) bool."""
    b = np.asarray(b, dtype=np.float64).reshape(-1, 4)
    return ((a[0] < b[:, 0] + b[:, 2]) & (b[:, 0] < a[0] + a[2])
            & (a[1] < b[:, 1] + b[:, 3]) & (b[:, 1] < a[1] + a[3]))


class TripletSampler:
    """Deterministic triplet sampling over MOTChallenge sequences (see the module docstring).

    Args:
        sequences: sequences with MOT16/17 ground truth (visibility column required).
        frames: per sequence, the frame numbers that may be used (default: all frames whose
            image exists), e.g. to split training and validation frames.
        min_visibility, max_gap, easy_negative_prob: see the module docstring.
        easy_per_frame: size of each frame's easy-negative pool.
        seed: seed of every random choice.
    """

    def __init__(
        self,
        sequences: SequenceABC[Sequence],
        *,
        frames: Optional[SequenceABC[SequenceABC[int]]] = None,
        min_visibility: float = MIN_VISIBILITY,
        max_gap: int = MAX_POSITIVE_GAP,
        easy_negative_prob: float = EASY_NEGATIVE_PROB,
        easy_per_frame: int = EASY_NEGATIVES_PER_FRAME,
        seed: int = 0,
    ) -> None:
        if frames is not None and len(frames) != len(sequences):
            raise ValueError(f"frames must list frames for each of the {len(sequences)} "
                             f"sequences, got {len(frames)} lists")
        if max_gap < 1:
            raise ValueError(f"max_gap must be at least 1, got {max_gap}")
        if not 0.0 <= easy_negative_prob <= 1.0:
            raise ValueError(f"easy_negative_prob must be in [0, 1], got {easy_negative_prob}")
        self.sequences = list(sequences)
        self.min_visibility = min_visibility
        self.max_gap = max_gap
        self.easy_negative_prob = easy_negative_prob
        self.seed = seed
        #: Per sequence, the kept ground-truth boxes (BoxRef) and, per reference index, the
        #: indices of its positives.
        self.kept: list[list[BoxRef]] = []
        self._positives: list[list[np.ndarray]] = []
        self._by_identity: list[dict[int, np.ndarray]] = []
        self.easy_pool: list[dict[int, list[BoxRef]]] = []
        pool_rng = np.random.default_rng([seed, 0])
        for s, seq in enumerate(self.sequences):
            if not seq.gt.has_visibility:
                raise ValueError(f"sequence {seq.name}: ground truth has no visibility column "
                                 f"(MOT16/17 format needed)")
            allowed = seq.available_frames() if frames is None else np.asarray(frames[s])
            gt = seq.gt
            rows = gt.pedestrians(min_visibility=min_visibility)
            rows = rows[np.isin(gt.frames[rows], allowed)]
            refs = [BoxRef(s, int(gt.frames[r]), tuple(float(v) for v in gt.boxes[r]),
                           int(gt.ids[r])) for r in rows]
            f = gt.frames[rows]
            ids = gt.ids[rows]
            positives = []
            for i in range(len(rows)):
                gap = np.abs(f - f[i])
                positives.append(np.flatnonzero((ids == ids[i]) & (gap >= 1) & (gap <= max_gap)))
            self.kept.append(refs)
            self._positives.append(positives)
            self._by_identity.append({int(k): np.flatnonzero(ids == k) for k in np.unique(ids)})
            self.easy_pool.append(self._easy_pool(s, allowed, rows, easy_per_frame, pool_rng))

    def _easy_pool(self, s: int, allowed: np.ndarray, rows: np.ndarray, per_frame: int,
                   rng: np.random.Generator) -> dict[int, list[BoxRef]]:
        seq = self.sequences[s]
        pool: dict[int, list[BoxRef]] = {}
        if per_frame <= 0 or rows.size == 0:
            return pool
        height, width = seq.image_size()
        heights = seq.gt.boxes[rows, 3]
        aspects = seq.gt.boxes[rows, 2] / seq.gt.boxes[rows, 3]
        for frame in np.sort(allowed):
            frame_boxes = seq.gt.boxes[seq.gt.frames == frame]
            found: list[BoxRef] = []
            for _ in range(50 * per_frame):
                if len(found) == per_frame:
                    break
                k = rng.integers(heights.size)
                h = min(float(heights[k]), height - 1.0)
                w = min(h * float(aspects[k]), width - 1.0)
                box = np.array([rng.uniform(0, width - w), rng.uniform(0, height - h), w, h])
                if not boxes_intersect(box, frame_boxes).any():
                    found.append(BoxRef(s, int(frame), tuple(float(v) for v in box),
                                        EASY_IDENTITY))
            if found:
                pool[int(frame)] = found
        return pool

    def references(self) -> list[tuple[int, int]]:
        """(sequence, kept-box index) of every box that can be a reference: it has a positive
        and its sequence has another identity."""
        out = []
        for s, refs in enumerate(self.kept):
            if len(self._by_identity[s]) < 2:
                continue
            out += [(s, i) for i in range(len(refs)) if self._positives[s][i].size]
        return out

    def epoch(self, epoch: int = 0, *, limit: Optional[int] = None) -> list[Triplet]:
        """One triplet per reference (shuffled), or ``limit`` of them; deterministic."""
        rng = np.random.default_rng([self.seed, 1, epoch])
        refs = self.references()
        order = rng.permutation(len(refs))
        if limit is not None:
            order = order[:limit]
        out = []
        for k in order:
            s, i = refs[int(k)]
            kept = self.kept[s]
            ref = kept[i]
            pos = kept[int(rng.choice(self._positives[s][i]))]
            neg = None
            easy = self.easy_pool[s].get(ref.frame)
            if easy and rng.random() < self.easy_negative_prob:
                neg = easy[int(rng.integers(len(easy)))]
            if neg is None:
                others = [k2 for k2 in self._by_identity[s] if k2 != ref.identity]
                other = others[int(rng.integers(len(others)))]
                neg = kept[int(rng.choice(self._by_identity[s][other]))]
            out.append(Triplet(ref, pos, neg))
        return out

    def all_boxes(self) -> list[BoxRef]:
        """Every box a triplet can use (kept ground truth and easy pools), for pre-cropping."""
        out = [b for refs in self.kept for b in refs]
        out += [b for pool in self.easy_pool for boxes in pool.values() for b in boxes]
        return out
