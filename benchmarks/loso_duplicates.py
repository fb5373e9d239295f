"""Duplicate tracks: the choice of the same-target test's probability, leave-one-sequence-out.

The rule is ``JipdaConfig.duplicate_test`` (cpp/include/pedtrack/runtime/duplicates.hpp). Two
confirmed tracks that took the same most likely detection this frame, and whose kinematic states
pass the chi-square(4) same-target test at probability p, are taken as one target, and the weaker
of the two ends. ``TrackerConfig.image_plane()`` turns it on with the value chosen here.

Values. The grid holds "off" (p = 0) and the test levels 0.5, 0.9, 0.95, 0.99 and 0.999. On MOT15
train ``det/frcnn.txt``, each of the 11 sequences is held out in turn. The grid value with the
best combined score on the other 10 (IDF1, and separately HOTA) is chosen and scored on the
held-out sequence alone. The value chosen by IDF1 on all 11 is then run unchanged on two more
sets. One is the HOG set: OpenCV's HOG people detector on ADL-Rundle-6, scored on MOT17-09's
ground truth under MOT17 rules, as benchmarks/default_vs_peers.py scores it. The other is MOT15's
ACF ``det/det.txt``. Both were looked at while the rule's form was settled (same detection and a
4-D test, against a position-only test and a box-overlap test), and the labels say so.

Usage: PEDTRACK_DATA=/path/to/shared/data python benchmarks/loso_duplicates.py
Writes results/loso_duplicates.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402

FAMILIES = ("HOTA", "CLEAR", "Identity")
#: jipda.duplicate_test values; 0 is "off".
GRID: tuple[float, ...] = (0.0, 0.5, 0.9, 0.95, 0.99, 0.999)


def config(p: float) -> Any:
    """The image-plane default with the duplicate test at probability ``p``."""
    c = pt.TrackerConfig.image_plane()
    c.jipda.duplicate_test = p
    return c


def label(p: float) -> str:
    return "off" if p == 0.0 else f"p {p:g}"


def run_set(split: Path, detector: str, seqs: list[str], ev: mc.FastEvaluator,
            grid: tuple[float, ...]) -> dict[float, dict[str, Any]]:
    """``per[p][sequence]``: the evaluator's result of the default at ``p`` on each sequence."""
    per: dict[float, dict[str, Any]] = {}
    for p in grid:
        per[p] = {}
        for s in seqs:
            r = pt.track_sequence(mc.detection_path(split, s, detector), mc.seqinfo(split, s),
                                  config(p))
            per[p][s] = ev.sequence(s, r["frame"], r["ids"], r["boxes"])
    return per


def row(m: dict[str, float]) -> str:
    return (f"{m['HOTA']:.2f} | {m['MOTA']:.2f} | {m['IDF1']:.2f} | {int(m['FP'])} | "
            f"{int(m['FN'])} | {int(m['IDSW'])}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    record: dict[str, Any] = {}
    lines = ["# Duplicate tracks: the same-target test's probability (MOT15 frcnn LOSO)", "",
             "    PEDTRACK_DATA=... python benchmarks/loso_duplicates.py", "",
             "The rule and how its value was set are in the docstring of "
             "benchmarks/loso_duplicates.py. `TrackerConfig.image_plane()` runs with "
             "`jipda.duplicate_test` at each value. In the `held out` rows, each frcnn sequence "
             "is scored with the value chosen on the other 10, and the 11 are combined. In the "
             "`in-sample` rows, one value runs on all 11.", ""]
    seqs = mc.sequences(split, "frcnn")
    ev = mc.FastEvaluator(split, seqs, FAMILIES)
    per = run_set(split, "frcnn", seqs, ev, GRID)
    lines += ["## frcnn (11 sequences)", "",
              "| row | HOTA | MOTA | IDF1 | FP | FN | IDSW | chosen |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for crit in ("IDF1", "HOTA"):
        m, chosen = mc.leave_one_sequence_out(ev, seqs, GRID, per, crit)
        picks = "; ".join(f"{label(p)} ({sum(v == p for v in chosen.values())} folds)"
                          for p in GRID if p in chosen.values())
        lines.append(f"| held out, chosen by {crit} | {row(m)} | {picks} |")
        record[f"frcnn held out by {crit}"] = {"metrics": m,
                                               "chosen": {s: label(v) for s, v in chosen.items()}}
    for p in GRID:
        m = mc.summary(ev.combine(per[p]))
        lines.append(f"| {label(p)}, in-sample | {row(m)} | |")
        record[f"frcnn {label(p)}"] = m
    choice = max(GRID, key=lambda p: mc.summary(ev.combine(per[p]))["IDF1"])
    lines += [""] + mc.idf1_change_lines(
        seqs, per, [(p, label(p)) for p in GRID],
        "per sequence: IDF1 with the rule off, and the change at each value")
    lines += ["", f"## Other detectors, with the value chosen by IDF1 on all 11 frcnn sequences "
              f"({label(choice)})", "",
              "| set | evaluation | row | HOTA | MOTA | IDF1 | FP | FN | IDSW |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    gt_split = mc.hog_gt_split(split)
    if gt_split is not None:
        for p in (0.0, choice):
            r = pt.track_sequence(mc.HOG_DETECTIONS, mc.seqinfo(split, mc.HOG_FOOTAGE), config(p))
            full = mc.evaluate_rows(gt_split, mc.HOG_GT, r["frame"], r["ids"], r["boxes"],
                                    r["scores"])
            m = {k: full[k] for k in mc.HEADLINE}
            lines.append(f"| hog | looked at while the rule's form was settled | {label(p)} | "
                         f"{row(m)} |")
            record[f"hog {label(p)}"] = m
    acf = mc.sequences(split, "det")
    ev_acf = mc.FastEvaluator(split, acf, FAMILIES)
    per_acf = run_set(split, "det", acf, ev_acf, (0.0, choice))
    for p in (0.0, choice):
        m = mc.summary(ev_acf.combine(per_acf[p]))
        lines.append(f"| det (ACF) | looked at while the rule's form was settled | {label(p)} | "
                     f"{row(m)} |")
        record[f"det {label(p)}"] = m
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "loso_duplicates.md").write_text("\n".join(lines) + "\n")
    (args.out / "loso_duplicates.json").write_text(json.dumps(record, indent=1, default=float)
                                                   + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
