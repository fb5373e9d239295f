"""Detection rate against visibility: the data behind the occlusion model's f(v).

The occlusion model (cpp/include/pedtrack/learning/occlusion.hpp) lowers a track's detection
probability to P_D f(v), v the visible fraction of its box. This measures f on data that the
ground-plane targets never see: MOT17-09's ground truth (each box has a visibility in [0, 1])
against MOT15 ADL-Rundle-6's frcnn.txt (a Faster R-CNN on the same 525 frames; the MOT15 ACF
detections are not read). A ground-truth box (pedestrian, not ignored) counts as detected when a
one-to-one assignment (Hungarian, maximum total IoU) gives it a detection with IoU >= 0.5. The rate
of each visibility bin is divided by the rate of the boxes at visibility >= 0.9, and two models are
compared with it: f(v) = v (no constant) and f(v) = min(1, v / v_full) with v_full fitted by least
squares on the boxes.

    PYTHONPATH=python python benchmarks/occlusion_detection_rate.py --data ../shared/data
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import linear_sum_assignment, minimize_scalar

from pedtrack_cpp import _core


def iou(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU of every pair of boxes (x1, y1, x2, y2), len(a) x len(b)."""
    iw = np.minimum(a[:, None, 2], b[None, :, 2]) - np.maximum(a[:, None, 0], b[None, :, 0])
    ih = np.minimum(a[:, None, 3], b[None, :, 3]) - np.maximum(a[:, None, 1], b[None, :, 1])
    iw, ih = np.clip(iw, 0.0, None), np.clip(ih, 0.0, None)
    inter = iw * ih
    area = lambda x: (x[:, 2] - x[:, 0]) * (x[:, 3] - x[:, 1])  # noqa: E731
    return inter / (area(a)[:, None] + area(b)[None, :] - inter)


def detected_by_visibility(gt_path: Path, det_path: Path, min_score: float) -> tuple:
    gt = np.loadtxt(gt_path, delimiter=",", ndmin=2)
    gt = gt[(gt[:, 6] == 1) & (gt[:, 7] == 1)]  # considered pedestrians
    det = _core.read_detections(det_path)
    boxes_of = lambda rows: np.c_[rows[:, 0], rows[:, 1], rows[:, 0] + rows[:, 2],  # noqa: E731
                                  rows[:, 1] + rows[:, 3]]  # fmt: skip
    visibility, hit = [], []
    for frame in np.unique(gt[:, 0]).astype(int):
        g = gt[gt[:, 0] == frame]
        d = boxes_of(det["boxes"][(det["frame"] == frame) & (det["scores"] >= min_score)])
        h = np.zeros(len(g))
        if len(d):
            m = iou(boxes_of(g[:, 2:6]), d)
            rows, cols = linear_sum_assignment(-m)
            h[rows[m[rows, cols] >= 0.5]] = 1.0
        visibility.append(g[:, 8])
        hit.append(h)
    return np.concatenate(visibility), np.concatenate(hit)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="../shared/data", type=Path)
    parser.add_argument("--min-score", type=float, default=-np.inf,
                        help="keep detections scoring at least this (default: all, as the "
                             "ground-plane and image defaults do)")  # fmt: skip
    args = parser.parse_args(argv)
    v, hit = detected_by_visibility(args.data / "MOT17" / "train" / "MOT17-09" / "gt" / "gt.txt",
                                    args.data / "MOT15" / "train" / "ADL-Rundle-6" / "det"
                                    / "frcnn.txt", args.min_score)  # fmt: skip
    base = hit[v >= 0.9].mean()
    # least squares of a min(1, v / v_full) to the 0/1 outcomes, a profiled out in closed form
    def loss(v_full: float) -> float:
        f = np.minimum(1.0, v / v_full)
        a = (f @ hit) / (f @ f)
        return float(((hit - a * f) ** 2).sum())
    v_full = minimize_scalar(loss, bounds=(0.05, 1.0), method="bounded").x
    print(f"MOT17-09 gt vs MOT15 ADL-Rundle-6 frcnn.txt (score >= {args.min_score}), IoU >= 0.5: "
          f"{len(v)} boxes, rate at visibility >= 0.9: {base:.3f}")  # fmt: skip
    print(f"fitted v_full = {v_full:.3f}")
    print(f"{'visibility':<12}{'boxes':>7}{'rate':>7}{'rate / base':>13}{'f = v':>8}"
          f"{'f = min(1, v / v_full)':>24}")  # fmt: skip
    edges = np.linspace(0.0, 1.0, 11)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (v >= lo) & ((v < hi) if hi < 1.0 else (v <= hi))
        if not sel.any():
            continue
        mid = v[sel].mean()
        rate = hit[sel].mean()
        print(f"{lo:.1f} - {hi:.1f}  {sel.sum():7d}{rate:7.3f}{rate / base:13.3f}{mid:8.3f}"
              f"{min(1.0, mid / v_full):24.3f}")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
