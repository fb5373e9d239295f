"""Re-linking a new track to a track the engine deleted a moment before: the choice of its values.

The rule is ``ReportConfig.link_*`` (cpp/include/pedtrack/runtime/relink.hpp), on in
``TrackerConfig.image_plane()`` with the values chosen here. This script is an independent
Python implementation of the same rule, applied to the default's frames with re-linking off
(tests/python/test_relink.py checks that the two give the same ids).

Without it, the image-plane default fragments a person's trajectory when a track dies during a run of misses
(an occlusion, a detector gap) and a new track is born when the person is detected again. This
script applies a re-linking rule to the default's own per-frame output. The rule is causal: it
decides at the new track's first reported frame, from what was known then.

Rule. Track m was reported at least once and then deleted by the engine (its last row in the
frame results). Track n is born after m's deletion and is first reported after m was. When n is
first reported, it is linked to m when all of these hold:

* the gap from m's last detection (misses = 0) to n's birth is at most ``max_gap`` seconds;
* n's birth box agrees with m's last detected box carried forward with m's velocity over the gap
  ((x, y) of the box's foot point, in units of m's box height h_m):
  |foot_n - (foot_m + v_m dt)| / h_m < tau + growth dt;
* n's birth box height is within a factor 1.5 of h_m.

Among several m, n takes the nearest. A linked n writes m's id from then on, and m can be linked
only once. Only ids change, so FP and FN stay as they are and MOTA moves only through IDSW.

Values. ``growth`` = 0.25 box heights per second, the velocity carry and the size factor 1.5 were
set by hand during the first in-sample frcnn probes. They are not varied here. ``max_gap`` and
``tau`` form the grid below, with "off" (no linking) among its values. On MOT15 train
``det/frcnn.txt`` each of the 11 sequences is held out in turn: the grid value with the best
combined score (IDF1, and separately HOTA) on the other 10 is chosen and scored on the held-out
sequence only. The value chosen by IDF1 on all 11 then runs unchanged on the HOG set (OpenCV's HOG
people detector on ADL-Rundle-6, scored on MOT17-09's ground truth with MOT17 rules, as
benchmarks/default_vs_peers.py scores it). HOG is a held-out detector. The ACF run (``det/det.txt``)
is labelled as looked at, because ACF numbers were seen while the rule was being made.

Usage: PEDTRACK_DATA=/path/to/shared/data python benchmarks/loso_relink.py
Writes results/loso_relink.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402

FAMILIES = ("HOTA", "CLEAR", "Identity")
#: None: no linking. Otherwise (max_gap [s], tau [box heights]).
GRID: tuple[tuple[float, float] | None, ...] = (
    None, (1.0, 0.15), (1.0, 0.3), (2.0, 0.15), (2.0, 0.3), (4.0, 0.15), (4.0, 0.3))
#: report.link_growth [box heights / s] and report.link_size_ratio: the configuration's values
#: (set by hand, see the docstring).
GROWTH = pt.ReportConfig().link_growth
SIZE_FACTOR = pt.ReportConfig().link_size_ratio


def record(det_path: Path, seqinfo: Path) -> dict[str, Any]:
    """Every track of every frame of the default's run with re-linking off (reported or not),
    and its result rows.

    Columns of ``rows``: frame, id, x1, y1, x2, y2, misses, vx, vy."""
    config = pt.TrackerConfig.image_plane()
    config.report.link_gap = 0.0  # the engine's ids: the rule is applied below
    runner = pt.SequenceRunner(det_path, seqinfo, config)
    parts = []
    while not runner.done:
        f = runner.step()
        if len(f) == 0:
            continue
        parts.append(np.column_stack([np.full(len(f), f.frame + 1), np.asarray(f.ids),
                                      np.asarray(f.boxes), np.asarray(f.misses),
                                      np.asarray(f.velocities)]))  # fmt: skip
    info = pt.read_seqinfo(seqinfo)
    return {"rows": np.vstack(parts) if parts else np.zeros((0, 9)),
            "result": runner.results(), "fps": float(info["frame_rate"])}  # fmt: skip


def foot(box: np.ndarray) -> np.ndarray:
    return np.array([0.5 * (box[0] + box[2]), box[3]])


def relink(rec: dict[str, Any], max_gap: float, tau: float) -> np.ndarray:
    """The result's ids with the rule of the module docstring applied."""
    rows, result, fps = rec["rows"], rec["result"], rec["fps"]
    tracks: dict[int, dict[str, Any]] = {}
    for i in np.unique(rows[:, 1]).astype(int):
        r = rows[rows[:, 1] == i]
        hit = np.flatnonzero(r[:, 6] == 0)
        last = hit[-1] if len(hit) else len(r) - 1
        tracks[i] = {"birth": r[0, 0], "death": r[-1, 0], "first_box": r[0, 2:6],
                     "hit_frame": r[last, 0], "hit_box": r[last, 2:6], "velocity": r[last, 7:9]}
    end = rows[:, 0].max() if len(rows) else 0
    ids = result["ids"]
    first_report = {int(i): result["frame"][ids == i].min() for i in np.unique(ids)}
    out = {i: i for i in tracks}
    linked: set[int] = set()
    for n in sorted(first_report, key=first_report.get):
        tn = tracks[n]
        best, best_d = None, np.inf
        for m, tm in tracks.items():
            if m == n or m in linked or m not in first_report or tm["death"] >= end:
                continue
            if not (tm["death"] < tn["birth"] and first_report[m] < first_report[n]):
                continue
            dt = (tn["birth"] - tm["hit_frame"]) / fps
            h = tm["hit_box"][3] - tm["hit_box"][1]
            if dt > max_gap or h <= 0:
                continue
            d = np.linalg.norm(foot(tn["first_box"]) - foot(tm["hit_box"]) - tm["velocity"] * dt) / h
            ratio = (tn["first_box"][3] - tn["first_box"][1]) / h
            if d < tau + GROWTH * dt and 1 / SIZE_FACTOR < ratio < SIZE_FACTOR and d < best_d:
                best, best_d = m, d
        if best is not None:
            linked.add(best)
            out[n] = out[best]
    return np.array([out[int(i)] for i in ids], dtype=np.int64)


def label(v: tuple[float, float] | None) -> str:
    return "off" if v is None else f"gap {v[0]:g} s, tau {v[1]:g}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    record_out: dict[str, Any] = {}
    lines = ["# Re-linking a new track to a recently deleted one (probe, MOT15 frcnn LOSO)", "",
             "    PEDTRACK_DATA=... python benchmarks/loso_relink.py", "",
             "The rule and how its values were set: the docstring of benchmarks/loso_relink.py. "
             "It runs on the default's own frames (`TrackerConfig.image_plane()` with "
             "`report.link_gap` 0); only ids change. `held out`: each frcnn sequence scored with the value chosen on the other "
             "10, combined over the 11. `in-sample`: one value on all 11.", ""]
    seqs = mc.sequences(split, "frcnn")
    ev = mc.FastEvaluator(split, seqs, FAMILIES)
    recs = {s: record(mc.detection_path(split, s, "frcnn"), mc.seqinfo(split, s)) for s in seqs}
    per: dict[Any, dict[str, Any]] = {}
    for v in GRID:
        per[v] = {}
        for s in seqs:
            r = recs[s]["result"]
            ids = r["ids"] if v is None else relink(recs[s], *v)
            per[v][s] = ev.sequence(s, r["frame"], ids, r["boxes"])
    lines += ["## frcnn (11 sequences)", "", "| row | HOTA | MOTA | IDF1 | IDSW | chosen |",
              "| --- | --- | --- | --- | --- | --- |"]
    for crit in ("IDF1", "HOTA"):
        m, chosen = mc.leave_one_sequence_out(ev, seqs, GRID, per, crit)
        picks = "; ".join(sorted({label(v) for v in chosen.values()}))
        lines.append(f"| held out, chosen by {crit} | {m['HOTA']:.2f} | {m['MOTA']:.2f} | "
                     f"{m['IDF1']:.2f} | {m['IDSW']} | {picks} |")
        record_out[f"frcnn held out by {crit}"] = {"metrics": m,
                                                   "chosen": {s: label(v) for s, v in chosen.items()}}
    for v in GRID:
        m = mc.summary(ev.combine(per[v]))
        lines.append(f"| {label(v)}, in-sample | {m['HOTA']:.2f} | {m['MOTA']:.2f} | "
                     f"{m['IDF1']:.2f} | {m['IDSW']} | |")
        record_out[f"frcnn {label(v)}"] = m
    choice = max(GRID, key=lambda v: mc.summary(ev.combine(per[v]))["IDF1"])
    lines += [""] + mc.idf1_change_lines(
        seqs, per, [(v, label(v)) for v in GRID],
        "per sequence: IDF1 without linking, and the change at each value")
    lines += ["",
              f"## Other detectors, with the value chosen by IDF1 on all 11 frcnn sequences "
              f"({label(choice)})", "", "| set | evaluation | row | HOTA | MOTA | IDF1 | IDSW |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    # HOG: the detector no value was chosen on; MOT17-09's ground truth, MOT17 rules.
    gt_split = mc.hog_gt_split(split)
    if gt_split is not None:
        rec = record(mc.HOG_DETECTIONS, mc.seqinfo(split, mc.HOG_FOOTAGE))
        r = rec["result"]
        for v in (None, choice):
            ids = r["ids"] if v is None else relink(rec, *v)
            m = mc.evaluate_rows(gt_split, mc.HOG_GT, r["frame"], ids, r["boxes"], r["scores"])
            lines.append(f"| hog | held out | {label(v)} | {m['HOTA']:.2f} | {m['MOTA']:.2f} | "
                         f"{m['IDF1']:.2f} | {m['IDSW']} |")
            record_out[f"hog {label(v)}"] = {k: m[k] for k in mc.HEADLINE}
    acf = mc.sequences(split, "det")
    ev_acf = mc.FastEvaluator(split, acf, FAMILIES)
    recs_acf = {s: record(mc.detection_path(split, s, "det"), mc.seqinfo(split, s)) for s in acf}
    for v in (None, choice):
        res = {}
        for s in acf:
            r = recs_acf[s]["result"]
            ids = r["ids"] if v is None else relink(recs_acf[s], *v)
            res[s] = ev_acf.sequence(s, r["frame"], ids, r["boxes"])
        m = mc.summary(ev_acf.combine(res))
        lines.append(f"| det (ACF) | looked at while the rule was made | {label(v)} | "
                     f"{m['HOTA']:.2f} | {m['MOTA']:.2f} | {m['IDF1']:.2f} | {m['IDSW']} |")
        record_out[f"det {label(v)}"] = m
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "loso_relink.md").write_text("\n".join(lines) + "\n")
    (args.out / "loso_relink.json").write_text(json.dumps(record_out, indent=1, default=float)
                                               + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
