"""The demo: track a synthetic scene with JIPDA and with kinematic GNN, evaluate, draw.

``run_demo(out_dir)`` needs no data. It builds the synthetic scene of
``pedtrack_cpp.synthetic`` (walkers in a 1920 x 1080 image, missed detections and clutter),
writes it in the MOTChallenge layout, tracks it with both methods of the image-plane preset
(``TrackerConfig.image_plane()``) through the same sequence runner as ``pedtrack track`` and
``pedtrack-mot``, evaluates both with TrackEval and draws ground truth against each tracker's
tracks. Files written under ``out_dir``::

    data/<seq>/seqinfo.ini, data/<seq>/gt/gt.txt, data/<seq>/det/det.txt   the scene
    results/<tracker>/<seq>.txt                                            MOTChallenge results
    metrics.json        {"scene": SceneConfig fields, "trackers": {tracker: metrics}}
    demo.png            foot-point trajectories: ground truth, JIPDA, GNN (one colour per id)

The synthetic detector's scores carry no information (walkers and clutter alike score in
[0.95, 1]), so the score threshold is set to the lowest score: every detection is used.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ._core import TrackerConfig, config_for_sequence, track_sequence
from .mot import write_sequence_results
from .synthetic import SceneConfig, make_scene

__all__ = ["SEQUENCE", "TRACKERS", "format_metrics", "run_demo", "write_scene"]

#: Name of the synthetic sequence (its folder under ``data/`` and its result file's stem).
SEQUENCE = "synthetic"
#: The trackers the demo compares: result folder name -> (TrackerConfig.method, label).
TRACKERS = {"jipda": ("jipda", "JIPDA"), "gnn": ("gnn", "GNN (kinematic)")}
#: Metrics printed in the demo's table (all are in metrics.json).
TABLE_METRICS = ("HOTA", "MOTA", "IDF1", "IDSW", "FP", "FN", "MT", "ML")


def _format_rows(rows: np.ndarray, integer_columns: int) -> str:
    """MOTChallenge text: the first ``integer_columns`` columns as integers, the rest as the
    shortest text that reads back to the same float."""
    lines = []
    for row in rows:
        ints = [str(int(v)) for v in row[:integer_columns]]
        floats = [repr(float(v)) if v != int(v) else str(int(v)) for v in row[integer_columns:]]
        lines.append(",".join(ints + floats))
    return "".join(line + "\n" for line in lines)


def write_scene(scene: Any, split_dir: str | os.PathLike[str], name: str = SEQUENCE) -> Path:
    """Write a ``synthetic.Scene`` as the sequence folder ``<split_dir>/<name>/`` (seqinfo.ini,
    gt/gt.txt, det/det.txt in the MOTChallenge 2015 layout) and return that folder."""
    c = scene.config
    root = Path(split_dir) / name
    (root / "gt").mkdir(parents=True, exist_ok=True)
    (root / "det").mkdir(parents=True, exist_ok=True)
    (root / "seqinfo.ini").write_text(
        f"[Sequence]\nname={name}\nimDir=img1\nframeRate={c.frame_rate:g}\n"
        f"seqLength={c.frames}\nimWidth={c.width}\nimHeight={c.height}\nimExt=.jpg\n"
    )
    (root / "gt" / "gt.txt").write_text(_format_rows(scene.gt, 2))
    (root / "det" / "det.txt").write_text(_format_rows(scene.detections, 2))
    return root


def format_metrics(metrics: Mapping[str, Mapping[str, float | int]]) -> str:
    """A fixed-width table, one row per tracker: percentages with 3 decimals, counts as ints."""
    names = [n for n in TABLE_METRICS if all(n in m for m in metrics.values())]
    rows = [["Tracker", *names]]
    for label, values in metrics.items():
        rows.append([label] + [
            f"{values[n]:.3f}" if isinstance(values[n], float) else str(values[n]) for n in names
        ])  # fmt: skip
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "".join(
        "  ".join([r[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(r[1:], widths[1:])])
        + "\n"
        for r in rows
    )


def _foot_tracks(rows: np.ndarray) -> dict[int, np.ndarray]:
    """id -> (n, 2) foot points (x, y) in frame order of MOTChallenge rows."""
    out = {}
    for ident in np.unique(rows[:, 1]).astype(int):
        r = rows[rows[:, 1] == ident]
        r = r[np.argsort(r[:, 0], kind="stable")]
        out[ident] = np.column_stack([r[:, 2] + r[:, 4] / 2, r[:, 3] + r[:, 5]])
    return out


def _draw(path: Path, scene: Any, panels: list[tuple[str, np.ndarray]]) -> None:
    from matplotlib import colormaps
    from matplotlib.figure import Figure  # Agg canvas for PNG, no GUI backend, no global state

    c = scene.config
    fig = Figure(figsize=(6 * len(panels), 3.9), layout="constrained")
    cmap = colormaps["tab20"]
    for k, (title, rows) in enumerate(panels):
        ax = fig.add_subplot(1, len(panels), k + 1)
        for ident, feet in _foot_tracks(rows).items():
            ax.plot(feet[:, 0], feet[:, 1], "-", lw=1.2, color=cmap(ident % 20))
            ax.plot(feet[-1, 0], feet[-1, 1], "o", ms=2.5, color=cmap(ident % 20))
        ax.set_xlim(0, c.width)
        ax.set_ylim(c.height, 0)
        ax.set_aspect("equal")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("foot x [px]")
        if k == 0:
            ax.set_ylabel("foot y [px]")
    fig.savefig(path, dpi=90)


def run_demo(
    out_dir: str | os.PathLike[str],
    *,
    scene_config: SceneConfig = SceneConfig(),
    draw: bool = True,
) -> dict[str, dict[str, float | int]]:
    """Run the demo (see the module docstring) into ``out_dir``.

    Returns ``{tracker: metrics}`` for the trackers of ``TRACKERS`` (keys ``"jipda"``,
    ``"gnn"``), each the COMBINED row of ``pedtrack_cpp.evaluation.evaluate`` (HOTA, MOTA, IDF1
    ... as percentages, IDSW, FP, FN ... as counts). Needs the ``eval`` extra (TrackEval,
    matplotlib).
    """
    missing = [m for m in ("trackeval", "matplotlib")[: 2 if draw else 1]
               if importlib.util.find_spec(m) is None]  # fmt: skip
    if missing:  # say so before anything is written
        raise ImportError(f"the demo needs {' and '.join(missing)}: pip install "
                          "'pedtrack-cpp[eval]'")  # fmt: skip
    from .evaluation import COMBINED, evaluate

    root = Path(out_dir)
    scene = make_scene(scene_config)
    seq_dir = write_scene(scene, root / "data")
    det, seqinfo = seq_dir / "det" / "det.txt", seq_dir / "seqinfo.ini"
    metrics: dict[str, dict[str, float | int]] = {}
    panels = [(f"ground truth ({len(np.unique(scene.gt[:, 1]))} ids)", scene.gt)]
    for name, (method, label) in TRACKERS.items():
        config = config_for_sequence(TrackerConfig.image_plane(), seqinfo)
        config.method = method
        result = track_sequence(det, seqinfo, config, area_from_seqinfo=False)
        results_dir = root / "results" / name
        write_sequence_results(results_dir, SEQUENCE, result["frame"], result["ids"],
                               result["boxes"], result["scores"])  # fmt: skip
        metrics[name] = evaluate(root / "data", results_dir, [SEQUENCE])[COMBINED]
        rows = np.column_stack([result["frame"], result["ids"], result["boxes"]])
        m = metrics[name]
        panels.append((f"{label}: MOTA {m['MOTA']:.1f}, IDF1 {m['IDF1']:.1f}", rows))
    report = {"scene": dataclasses.asdict(scene.config), "trackers": metrics}
    (root / "metrics.json").write_text(json.dumps(report, indent=2) + "\n")
    if draw:
        _draw(root / "demo.png", scene, panels)
    return metrics
