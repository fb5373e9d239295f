"""The ground plane in Python: tracking in metres from a calibration, fitting an image-to-ground
homography from ground truth, 3D evaluation on ground distance and a bird's-eye plot.

The maps themselves (camera, undistortion, ray-plane intersection, homography, covariance
propagation, surveillance area) are the C++ ones (``pedtrack/geometry/ground_plane.hpp``,
``pedtrack/io/calibration_file.hpp``); this module adds the sequence-level steps.

Conventions: ground positions are world (x, y) in metres on the plane z = 0; boxes are
(left, top, width, height) pixels; the foot point of a box is its bottom centre
(left + width / 2, top + height). Result files carry the world x, y in columns 8-9 (the 3DMOT2015
convention) beside the image box.

3D evaluation (``evaluate_ground_plane``): per frame, a ground-truth object and a track are a
candidate match when their ground distance is at most ``max_dist`` metres (1 m, the 3DMOT2015
threshold); CLEAR MOT (MOTA, MOTP) and the identity metrics (IDF1) are computed by py-motmetrics
(Heindl, github.com/cheind/py-motmetrics) on those distances. MOTP is reported as
``(1 - mean matched distance / max_dist) * 100`` (the devkit's 3D form) beside the mean distance
in metres.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from . import _optional
from ._core import (
    FootPointNoise,
    GroundPlane,
    SequenceRunner,
    config_for_ground_plane,
    foot_points_to_ground,
    read_calibration,
    read_detections,
    read_ground_truth,
    read_results,
    read_seqinfo,
)

__all__ = [
    "GroundPlane",
    "convex_hull",
    "detection_foot_points",
    "evaluate_ground_plane",
    "fit_homography",
    "foot_points",
    "format_ground_table",
    "ground_truth_world",
    "homography_from_ground_truth",
    "plot_birds_eye",
    "read_calibration",
    "track_sequence_ground",
    "write_homography",
]

Pathish = str | os.PathLike[str]


#: Largest ground distance of a match [m]: the 3DMOT2015 threshold.
MAX_DIST = 1.0

def foot_points(boxes_ltwh: np.ndarray) -> np.ndarray:
    """(N, 2) bottom centres (left + width / 2, top + height) of (N, 4) boxes [px]."""
    b = np.asarray(boxes_ltwh, dtype=np.float64).reshape(-1, 4)
    return np.column_stack([b[:, 0] + 0.5 * b[:, 2], b[:, 1] + b[:, 3]])


# ---- tracking --------------------------------------------------------------------------------


def detection_foot_points(detections: Pathish) -> np.ndarray:
    """(N, 2) foot points (bottom centre) [px] of a detection file's boxes: where the
    surveillance area is measured (``config_for_ground_plane``, GroundPlane.clutter_area_at)."""
    return foot_points(read_detections(detections)["boxes"])


def track_sequence_ground(detections: Pathish, seqinfo: Pathish, config: Any, calibration: Any,
                          *, noise: Any = None, configured: bool = False) -> dict:
    """Track a detection file on the ground plane of ``calibration`` (``read_calibration``).

    ``config`` gets ``config_for_ground_plane`` (surveillance area from the calibration, time step
    from seqinfo.ini) unless ``configured`` (the caller did it); each detection's foot point is
    mapped to the ground with a covariance propagated from ``noise`` (``FootPointNoise()``,
    default). Detections whose foot point sees no ground (on or above the horizon) are left out
    and counted in ``stats["off_ground"]``; the calibration's area polygon only sizes the
    clutter density. Returns what ``track_sequence`` returns plus ``world`` (R, 2)
    float64 x, y [m] of each reported row.
    """
    if not configured:
        config = config_for_ground_plane(config, seqinfo, calibration)
    runner = SequenceRunner(detections, seqinfo, config, area_from_seqinfo=False)
    runner.use_ground_plane(calibration.plane, noise if noise is not None else FootPointNoise(),
                            f"calibration {calibration.describe()}")
    runner.run()
    result = runner.results()
    result.setdefault("world", np.zeros((0, 2)))
    return result


# ---- homography from ground truth -------------------------------------------------------------


def _normalising_transform(points: np.ndarray) -> np.ndarray:
    """Hartley's similarity: centroid to the origin, mean distance sqrt(2)."""
    centre = points.mean(axis=0)
    spread = np.sqrt(((points - centre) ** 2).sum(axis=1)).mean()
    if not spread > 0:
        raise ValueError("homography fit needs points that are not all the same")
    s = math.sqrt(2.0) / spread
    return np.array([[s, 0.0, -s * centre[0]], [0.0, s, -s * centre[1]], [0.0, 0.0, 1.0]])


def fit_homography(image_points: np.ndarray, ground_points: np.ndarray) -> np.ndarray:
    """The 3 x 3 H with ground ~ H (u, v, 1) by the normalised direct linear transform (Hartley
    and Zisserman, *Multiple View Geometry*, 2nd ed., Alg. 4.2): both point sets normalised,
    the 2N x 9 system A h = 0 solved by SVD (the right singular vector of the smallest singular
    value), denormalised. H is scaled to unit Frobenius norm with w > 0 at the given points (the
    sign GroundPlane.from_homography expects). Needs N >= 4 points in general position."""
    img = np.asarray(image_points, dtype=np.float64).reshape(-1, 2)
    gnd = np.asarray(ground_points, dtype=np.float64).reshape(-1, 2)
    if len(img) != len(gnd):
        raise ValueError(f"image_points and ground_points must have the same length, got "
                         f"{len(img)} and {len(gnd)}")  # fmt: skip
    if len(img) < 4:
        raise ValueError(f"a homography needs at least 4 point pairs, got {len(img)}")
    if not (np.isfinite(img).all() and np.isfinite(gnd).all()):
        raise ValueError("homography points must be finite")
    ti, tg = _normalising_transform(img), _normalising_transform(gnd)
    a = np.c_[img, np.ones(len(img))] @ ti.T
    b = np.c_[gnd, np.ones(len(gnd))] @ tg.T
    zero = np.zeros((len(a), 3))
    rows_x = np.hstack([a, zero, -b[:, [0]] * a])  # X w' - x' (h3 . a) = 0
    rows_y = np.hstack([zero, a, -b[:, [1]] * a])
    _, sv, vt = np.linalg.svd(np.vstack([rows_x, rows_y]))
    if sv[-2] <= 1e-12 * sv[0]:
        raise ValueError("homography fit is degenerate (points collinear or repeated)")
    hn = vt[-1].reshape(3, 3)
    h = np.linalg.solve(tg, hn @ ti)
    h /= np.linalg.norm(h)
    w = np.c_[img, np.ones(len(img))] @ h[2]
    if np.median(w) < 0:
        h = -h
    return h


def ground_truth_world(gt_path: Pathish) -> dict:
    """Rows of a MOTChallenge gt.txt to evaluate (consider = 1) that carry world coordinates
    (not -1, -1, -1): frame, id (R,) int64, boxes (R, 4) [px], world (R, 2) x, y [m]."""
    gt = read_ground_truth(gt_path)
    world = gt["world"]
    if world.shape[1] < 2:
        raise ValueError(f"'{gt_path}' has no world coordinates (9-field ground truth)")
    known = ~np.all(world == -1.0, axis=1)
    keep = (gt["consider"] == 1) & known
    return {"frame": gt["frame"][keep], "id": gt["id"][keep], "boxes": gt["boxes"][keep],
            "world": world[keep, :2]}  # fmt: skip


def homography_from_ground_truth(seq_dir: Pathish) -> dict:
    """Fit the image-to-ground homography of a sequence from its gt rows with world coordinates
    (foot points against world x, y). Returns homography (3, 3), the reprojection errors
    (pixels: world mapped to the image by H^-1 against the foot points; metres: foot points
    mapped by H against the world positions; median, mean, max, and the number of rows) and
    area (K, 2), the convex hull of the gt world positions [m]. Raises ValueError when the
    sequence has fewer than 4 rows with world coordinates."""
    seq = Path(seq_dir)
    gt_path = seq / "gt" / "gt.txt"
    gt = ground_truth_world(gt_path)
    if len(gt["frame"]) < 4:
        raise ValueError(f"'{gt_path}' has {len(gt['frame'])} rows with world coordinates; a "
                         "homography needs at least 4 (MOT15 has them for PETS09-S2L1, "
                         "TUD-Stadtmitte, ETH-Bahnhof and ETH-Sunnyday)")  # fmt: skip
    feet = foot_points(gt["boxes"])
    h = fit_homography(feet, gt["world"])
    plane = GroundPlane.from_homography(h)
    pixel_err = np.linalg.norm(plane.to_image(gt["world"]) - feet, axis=1)
    metre_err = np.linalg.norm(plane.to_ground(feet) - gt["world"], axis=1)

    def summary(e: np.ndarray) -> dict:
        return {"median": float(np.median(e)), "mean": float(e.mean()), "max": float(e.max())}

    return {"homography": h, "rows": len(feet), "pixels": summary(pixel_err),
            "metres": summary(metre_err), "area": convex_hull(gt["world"])}  # fmt: skip


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (K, 2) of (N, 2) points, counter-clockwise (Andrew's monotone chain)."""
    pts = sorted(set(map(tuple, np.asarray(points, dtype=np.float64).reshape(-1, 2))))
    if len(pts) < 3:
        return np.asarray(pts, dtype=np.float64).reshape(-1, 2)

    def cross(o: tuple, a: tuple, b: tuple) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple] = []
    upper: list[tuple] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.asarray(lower[:-1] + upper[:-1], dtype=np.float64)


def write_homography(path: Pathish, homography: np.ndarray, area: np.ndarray | None = None,
                     extra: dict | None = None) -> Path:
    """Write a homography calibration file ({"homography", "units": "m", "area"}, readable by
    read_calibration) atomically (temporary file + rename)."""
    out = Path(path)
    doc: dict[str, Any] = {"homography": np.asarray(homography).tolist(), "units": "m"}
    if area is not None:
        doc["area"] = np.asarray(area).tolist()
    if extra:
        doc.update(extra)
    tmp = out.with_name(f".{out.name}.tmp{os.getpid()}")
    tmp.write_text(json.dumps(doc, indent=2) + "\n")
    os.replace(tmp, out)
    return out


# ---- 3D evaluation ---------------------------------------------------------------------------


def _motmetrics() -> Any:
    return _optional.optional_import("motmetrics", _optional.EVAL_HINT,
                                     "pedtrack eval --ground-plane")  # fmt: skip


def _results_world(path: Path) -> dict:
    res = read_results(path)
    world = res["world"]
    if world.shape[1] != 2:
        raise ValueError(f"'{path}' has no world coordinates: ground-plane evaluation needs x, y "
                         "in columns 8-9 (pedtrack track --calibration writes them)")
    unknown = np.all(world == -1.0, axis=1)
    if unknown.any():
        line = int(res["line"][np.argmax(unknown)])
        raise ValueError(f"{path}:{line}: world x, y are -1 (unknown); ground-plane evaluation "
                         "needs every row's world position")  # fmt: skip
    return {"frame": res["frame"], "id": res["id"], "world": world}


def _accumulate(gt: dict, hyp: dict, max_dist: float) -> Any:
    mm = _motmetrics()
    acc = mm.MOTAccumulator(auto_id=False)
    frames = np.union1d(gt["frame"], hyp["frame"])
    for f in frames:
        g, h = gt["frame"] == f, hyp["frame"] == f
        gw, hw = gt["world"][g], hyp["world"][h]
        d = np.sqrt(((gw[:, None, :] - hw[None, :, :]) ** 2).sum(axis=2))
        d[d > max_dist] = np.nan
        acc.update(gt["id"][g].tolist(), hyp["id"][h].tolist(), d, frameid=int(f))
    return acc


#: Metrics reported, motmetrics' names -> ours.
_METRICS = {"mota": "MOTA", "motp": "MOTP_m", "idf1": "IDF1", "num_switches": "IDSW",
            "num_false_positives": "FP", "num_misses": "FN", "recall": "Rcll",
            "precision": "Prcn", "mostly_tracked": "MT", "mostly_lost": "ML",
            "num_objects": "GT"}  # fmt: skip


def evaluate_ground_plane(gt_split_dir: Pathish, results_dir: Pathish,
                          sequences: Sequence[str] | None = None, *,
                          max_dist: float = MAX_DIST) -> dict[str, dict[str, float]]:
    """CLEAR MOT and IDF1 on ground distance (see the module docstring) for each sequence
    <results_dir>/<seq>.txt against <gt_split_dir>/<seq>/gt/gt.txt (rows with world
    coordinates), plus ``COMBINED``. Default sequences: every result file whose sequence has gt
    with world coordinates. Returns {seq: {MOTA, MOTP, MOTP_m, IDF1, IDSW, FP, FN, Rcll, Prcn,
    MT, ML, GT}} with MOTA, MOTP, IDF1, Rcll, Prcn in percent."""
    mm = _motmetrics()
    if not (max_dist > 0 and math.isfinite(max_dist)):
        raise ValueError(f"--max-dist must be positive and finite, got {max_dist}")
    split, results = Path(gt_split_dir), Path(results_dir)
    if sequences is None:
        sequences = sorted(p.stem for p in results.glob("*.txt")
                           if (split / p.stem / "gt" / "gt.txt").is_file())  # fmt: skip
    if not sequences:
        raise ValueError(f"no result files in '{results}' with ground truth in '{split}'")
    accs, names = [], []
    for seq in sequences:
        gt_path, res_path = split / seq / "gt" / "gt.txt", results / f"{seq}.txt"
        for p in (gt_path, res_path):
            if not p.is_file():
                raise FileNotFoundError(f"sequence '{seq}': '{p}' does not exist")
        gt = ground_truth_world(gt_path)
        if len(gt["frame"]) == 0:
            raise ValueError(f"'{gt_path}' has no rows with world coordinates")
        accs.append(_accumulate(gt, _results_world(res_path), max_dist))
        names.append(seq)
    mh = mm.metrics.create()
    summary = mh.compute_many(accs, names=names, metrics=list(_METRICS),
                              generate_overall=len(accs) > 1)  # fmt: skip
    out: dict[str, dict[str, float]] = {}
    for name, row in summary.iterrows():
        key = "COMBINED" if name == "OVERALL" else str(name)
        m = {ours: float(row[theirs]) for theirs, ours in _METRICS.items()}
        for pct in ("MOTA", "IDF1", "Rcll", "Prcn"):
            m[pct] *= 100.0
        m["MOTP"] = (1.0 - m["MOTP_m"] / max_dist) * 100.0
        out[key] = m
    if "COMBINED" not in out:
        out["COMBINED"] = dict(out[names[0]])
    return out


def format_ground_table(report: dict[str, dict[str, float]], max_dist: float) -> str:
    """A text table of evaluate_ground_plane's report."""
    cols = ["MOTA", "MOTP", "MOTP_m", "IDF1", "IDSW", "FP", "FN", "Rcll", "Prcn", "MT", "ML"]
    width = max(len(k) for k in report) + 2
    lines = [f"ground plane, match within {max_dist:g} m (MOTP_m: mean matched distance [m])",
             "sequence".ljust(width) + "".join(c.rjust(9) for c in cols)]
    for seq, m in report.items():
        cells = []
        for c in cols:
            v = m[c]
            cells.append(f"{v:9.3f}" if c == "MOTP_m" else
                         f"{v:9.1f}" if c in ("MOTA", "MOTP", "IDF1", "Rcll", "Prcn") else
                         f"{int(v):9d}")  # fmt: skip
        lines.append(seq.ljust(width) + "".join(cells))
    return "\n".join(lines) + "\n"


# ---- bird's-eye plot -------------------------------------------------------------------------


def plot_birds_eye(gt: dict | None, tracks: dict, path: Pathish, *, title: str = "",
                   area: np.ndarray | None = None,
                   footprints: dict[str, np.ndarray] | None = None) -> Path:
    """Draw ground-truth trajectories (left) beside tracked ones (right) from above: each id's
    world (x, y) [m] over time as a line in its own colour. ``gt`` and ``tracks`` are dicts with
    id (R,) and world (R, 2) sorted by frame (``gt`` None: an empty left panel); ``area`` an
    optional polygon drawn on both; ``footprints`` {camera: ground polygon} (the ground each
    camera sees, fusion.camera_footprints) drawn and named on both."""
    from matplotlib import colormaps

    figure = _optional.matplotlib_figure()  # an Agg canvas; pyplot's backend is untouched
    fig = figure.Figure(figsize=(12, 6))
    axes = fig.subplots(1, 2, sharex=True, sharey=True)
    cmap = colormaps["tab20"]
    if gt is None:
        gt = {"id": np.zeros(0, np.int64), "world": np.zeros((0, 2))}
    for ax, data, label in ((axes[0], gt, "ground truth"), (axes[1], tracks, "ground-plane JIPDA")):
        for k, (name, poly) in enumerate((footprints or {}).items()):
            if len(poly) >= 3:
                closed = np.vstack([poly, poly[:1]])
                ax.fill(closed[:, 0], closed[:, 1], color=f"C{k % 10}", alpha=0.08)
                ax.plot(closed[:, 0], closed[:, 1], "-", lw=0.6, color=f"C{k % 10}")
                ax.annotate(name, poly.mean(axis=0), fontsize=7, color=f"C{k % 10}")
        ids = np.unique(data["id"])
        for k, i in enumerate(ids):
            w = data["world"][data["id"] == i]
            ax.plot(w[:, 0], w[:, 1], "-", lw=1.2, color=cmap(k % 20))
            ax.plot(w[-1, 0], w[-1, 1], "o", ms=3, color=cmap(k % 20))
        if area is not None and len(area) >= 3:
            poly = np.vstack([area, area[:1]])
            ax.plot(poly[:, 0], poly[:, 1], "k--", lw=0.8)
        ax.set_title(f"{label} ({len(ids)} ids)")
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("y [m]")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    return out
