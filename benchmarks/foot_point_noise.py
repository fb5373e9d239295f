"""Foot-point pixel noise of public detections: the data behind FootPointNoise.sigma.

The ground plane maps each detection's foot point (bottom centre of its box) to metres with a
covariance J Sigma_px J^T, Sigma_px = diag((x_ratio sigma h)^2, (sigma h)^2), h the box height
(cpp/include/pedtrack/geometry/ground_plane.hpp). This measures sigma and x_ratio on the MOT15
train sequences that have no world ground truth, so none of the ground-plane benchmark's
sequences (PETS09-S2L1, TUD-Stadtmitte) is read: per frame, a one-to-one assignment (Hungarian,
maximum total IoU) pairs gt boxes (considered) with detections; a pair with IoU >= 0.5 gives the
foot point's offset (detection minus gt) in gt box heights, vertically and horizontally. The
pooled standard deviation over both public detectors (frcnn.txt and the ACF det.txt) is the
measured sigma; the ratio of the horizontal to the vertical one is x_ratio. IoU >= 0.5 keeps
the matched boxes only, so the tail of grossly misplaced boxes is not in these figures.

    PYTHONPATH=python python benchmarks/foot_point_noise.py --data ../shared/data \\
        --out benchmarks/results/foot_point_noise.md
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from occlusion_detection_rate import iou
from scipy.optimize import linear_sum_assignment

from pedtrack_cpp import _core

#: The sequences of benchmarks/ground_plane_pets.py: not read here.
GROUND_SEQUENCES = ("PETS09-S2L1", "TUD-Stadtmitte")
DETECTORS = ("frcnn.txt", "det.txt")


def corners(boxes: np.ndarray) -> np.ndarray:
    """left, top, width, height -> x1, y1, x2, y2."""
    return np.c_[boxes[:, :2], boxes[:, :2] + boxes[:, 2:4]]


def foot_offsets(gt_path: Path, det_path: Path) -> np.ndarray:
    """(N, 2) foot-point offsets (horizontal, vertical) of matched detections [gt box heights]."""
    gt = _core.read_ground_truth(gt_path)
    det = _core.read_detections(det_path)
    keep = gt["consider"] == 1
    g_frame, g_box = gt["frame"][keep], corners(gt["boxes"][keep])
    d_box = corners(det["boxes"])
    out = []
    for frame in np.unique(g_frame):
        g = g_box[g_frame == frame]
        d = d_box[det["frame"] == frame]
        if len(d) == 0:
            continue
        m = iou(g, d)
        rows, cols = linear_sum_assignment(-m)
        ok = m[rows, cols] >= 0.5
        gi, di = rows[ok], cols[ok]
        h = g[gi, 3] - g[gi, 1]
        du = 0.5 * (d[di, 0] + d[di, 2]) - 0.5 * (g[gi, 0] + g[gi, 2])
        dv = d[di, 3] - g[gi, 3]
        out.append(np.c_[du / h, dv / h])
    return np.concatenate(out) if out else np.zeros((0, 2))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="../shared/data", type=Path)
    parser.add_argument("--out", type=Path, help="also write the table as Markdown")
    args = parser.parse_args(argv)
    split = args.data / "MOT15" / "train"
    lines = ["| detections | sequence | boxes | vertical bias | vertical sd | horizontal sd |",
             "| --- | --- | ---: | ---: | ---: | ---: |"]  # fmt: skip
    pooled = []
    for det in DETECTORS:
        for seq_dir in sorted(p for p in split.iterdir() if p.is_dir()):
            det_path = seq_dir / "det" / det
            if seq_dir.name in GROUND_SEQUENCES or not det_path.is_file():
                continue
            off = foot_offsets(seq_dir / "gt" / "gt.txt", det_path)
            pooled.append(off)
            lines.append(f"| {det} | {seq_dir.name} | {len(off)} | {np.mean(off[:, 1]):+.3f} | "
                         f"{np.std(off[:, 1]):.3f} | {np.std(off[:, 0]):.3f} |")
    allo = np.concatenate(pooled)
    sigma, sx = float(np.std(allo[:, 1])), float(np.std(allo[:, 0]))
    lines.append(f"| both | pooled | {len(allo)} | {np.mean(allo[:, 1]):+.3f} | {sigma:.3f} | "
                 f"{sx:.3f} |")
    noise = _core.FootPointNoise()
    summary = (f"Measured sigma {sigma:.3f} box heights, x_ratio {sx / sigma:.2f}; "
               f"FootPointNoise() has sigma {noise.sigma:.3f}, x_ratio {noise.x_ratio:.2f}.")
    print("\n".join(lines) + "\n\n" + summary)
    if args.out is not None:
        args.out.write_text(
            "# Foot-point pixel noise of the public detections\n\n"
            "benchmarks/foot_point_noise.py: MOT15 train without the ground-plane sequences "
            f"({', '.join(GROUND_SEQUENCES)}); detections matched to gt boxes at IoU >= 0.5; "
            "offsets of the foot point (detection minus gt) in gt box heights.\n\n"
            + "\n".join(lines) + "\n\n" + summary + "\n")
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
