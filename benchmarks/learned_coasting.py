"""Learned coasting: the image default's rows without a detection, written only where the stream
shows that its predictions hold (``ReportConfig.learn_coasting``,
cpp/include/pedtrack/runtime/coasting.hpp), against writing every such row up to
``report.max_misses`` (2).

This script is an independent Python implementation of the rule, applied to the frames of the
default run with the rule off (tests/python/test_coasting.py checks that it keeps exactly the rows
the engine writes with the rule on):

* a track with k >= 1 consecutive misses is written at its predicted box (coasting);
* when a track that coasted k frames is detected again, its last coasted box carried forward with
  its velocity to that frame either overlaps the box it is updated to with IoU >= 0.5 or not: one
  trial, agreeing or not, at each level 1..min(k, max_misses); a track deleted while coasting is no
  trial;
* a row with k misses is written only while (1 + agreeing trials) / (2 + trials) at level k is at
  least 1/2 (the trials of a frame are counted before its rows are decided).

Nothing here is tuned: 0.5 IoU is the match criterion of CLEAR MOT, 1/2 the MAP decision, the
prior uniform. Sets: MOT15 train frcnn.txt (11 sequences; the default's other values were chosen
there, so in-sample), MOT15 ACF det.txt (8 sequences; held out: nothing of this rule was chosen or
looked at there before this run), OpenCV's HOG detections of ADL-Rundle-6 scored on MOT17-09 (a
variant of the rule, deletions counted as failed predictions, was dropped after its HOG result, so
HOG is labelled looked at) and the synthetic demo scene (where coasting matters: the demo's
detector misses often and nothing moves the camera).

Usage: PEDTRACK_DATA=/path/to/shared/data python benchmarks/learned_coasting.py
Writes results/learned_coasting.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402
from occlusion_detection_rate import iou  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402

FAMILIES = ("HOTA", "CLEAR", "Identity")


def default_config(learn: bool) -> Any:
    config = pt.TrackerConfig.image_plane()
    config.report.learn_coasting = learn
    return config


def record(det_path: Path, seqinfo: Path, config: Any | None = None,
           area_from_seqinfo: bool = True) -> dict[str, Any]:
    """The run with the rule off: its result rows, and per frame the frame result's rows (ids,
    boxes, misses, velocities, which are written), deaths and time stamp."""
    config = default_config(False) if config is None else config
    runner = pt.SequenceRunner(det_path, seqinfo, config, area_from_seqinfo=area_from_seqinfo)
    frames = []
    while not runner.done:
        f = runner.step()
        frames.append({"t": f.timestamp, "ids": np.asarray(f.ids).copy(),
                       "boxes": np.asarray(f.boxes).copy(), "misses": np.asarray(f.misses).copy(),
                       "velocities": np.asarray(f.velocities).copy(),
                       "written": np.asarray(pt.report_mask(f, runner.config)).copy(),
                       "deaths": [int(d) for d in f.deaths]})  # fmt: skip
    return {"frames": frames, "result": runner.results(),
            "max_misses": int(runner.config.report.max_misses)}  # fmt: skip


def learned_rows(rec: dict[str, Any]) -> tuple[np.ndarray, dict[str, list[float]]]:
    """(R,) bool over the result rows of ``rec``: the rows the rule writes; and the final trial
    counts per level."""
    levels = rec["max_misses"]
    agree, trials = np.zeros(levels + 1), np.zeros(levels + 1)
    last: dict[int, tuple[int, float, np.ndarray, np.ndarray]] = {}
    keep = []
    for f in rec["frames"]:
        for d in f["deaths"]:
            last.pop(d, None)
        for j, i in enumerate(f["ids"].tolist()):
            box = f["boxes"][j]
            if i in last and f["misses"][j] == 0 and last[i][0] >= 1:
                k, t, prev, v = last[i]
                shift = v * (f["t"] - t)
                ok = iou((prev + np.r_[shift, shift])[None], box[None])[0, 0] >= 0.5
                for level in range(1, min(k, levels) + 1):
                    trials[level] += 1
                    agree[level] += ok
            last[i] = (int(f["misses"][j]), f["t"], box, f["velocities"][j])
        for j in np.flatnonzero(f["written"]):
            k = int(f["misses"][j])
            keep.append(k == 0 or k > levels or (1 + agree[k]) / (2 + trials[k]) >= 0.5)
    return np.array(keep, dtype=bool), {"agree": agree.tolist(), "trials": trials.tolist()}


def mot15_set(split: Path, detector: str) -> dict[str, dict[str, Any]]:
    seqs = mc.sequences(split, detector)
    ev = mc.FastEvaluator(split, seqs, FAMILIES)
    per: dict[str, dict[str, Any]] = {"off": {}, "learned": {}}
    trials = {}
    for s in seqs:
        rec = record(mc.detection_path(split, s, detector), mc.seqinfo(split, s))
        r = rec["result"]
        keep, trials[s] = learned_rows(rec)
        per["off"][s] = ev.sequence(s, r["frame"], r["ids"], r["boxes"])
        per["learned"][s] = ev.sequence(s, r["frame"][keep], r["ids"][keep], r["boxes"][keep])
    return {"seqs": seqs, "ev": ev, "per": per, "trials": trials}


def scored(split_dir: Path, seq: str, r: dict[str, Any], keep: np.ndarray) -> dict[str, float]:
    return mc.evaluate_rows(split_dir, seq, r["frame"][keep], r["ids"][keep], r["boxes"][keep],
                            r["scores"][keep])  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    out: dict[str, Any] = {}
    lines = ["# Learned coasting against writing every coasting row", "",
             "    PEDTRACK_DATA=... python benchmarks/learned_coasting.py", "",
             "The rule, its independent implementation here and how each set is labelled: the "
             "docstring of benchmarks/learned_coasting.py. `off`: the image default with "
             "`report.learn_coasting` false (rows up to `report.max_misses` 2 misses); "
             "`learned`: the default. Only rows without a detection differ.", "",
             "| set | evaluation | rows | HOTA | MOTA | IDF1 | FP | FN | IDSW |",
             "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    details = []
    for detector, label in (("frcnn", "in-sample"), ("det", "held out")):
        res = mot15_set(split, detector)
        for name in ("off", "learned"):
            m = mc.summary(res["ev"].combine(res["per"][name]))
            out[f"{detector} {name}"] = m
            lines.append(f"| {detector} | {label} | {name} | {m['HOTA']:.2f} | {m['MOTA']:.2f} | "
                         f"{m['IDF1']:.2f} | {m['FP']} | {m['FN']} | {m['IDSW']} |")
        details += ["", f"<details><summary>{detector}: per sequence, off -> learned, and the "
                    "learned agreement (1 + A_k) / (2 + N_k) at the end</summary>", "",
                    "| sequence | HOTA | MOTA | IDF1 | FP | a_1 (N_1) | a_2 (N_2) |",
                    "| --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
        for s in res["seqs"]:
            a, b = (mc.summary(res["per"][n][s]) for n in ("off", "learned"))
            t = res["trials"][s]
            ak = [f"{(1 + t['agree'][k]) / (2 + t['trials'][k]):.2f} ({int(t['trials'][k])})"
                  for k in (1, 2)]
            details.append(f"| {s} | {a['HOTA']:.1f} -> {b['HOTA']:.1f} | {a['MOTA']:.1f} -> "
                           f"{b['MOTA']:.1f} | {a['IDF1']:.1f} -> {b['IDF1']:.1f} | {a['FP']} -> "
                           f"{b['FP']} | {ak[0]} | {ak[1]} |")
        details += ["", "</details>"]
    gt_split = mc.hog_gt_split(split)
    if gt_split is not None:
        rec = record(mc.HOG_DETECTIONS, mc.seqinfo(split, mc.HOG_FOOTAGE))
        keep, _ = learned_rows(rec)
        for name, k in (("off", np.ones_like(keep)), ("learned", keep)):
            m = scored(gt_split, mc.HOG_GT, rec["result"], k)
            out[f"hog {name}"] = {key: m[key] for key in mc.HEADLINE}
            lines.append(f"| hog (MOT17-09) | looked at | {name} | {m['HOTA']:.2f} | "
                         f"{m['MOTA']:.2f} | {m['IDF1']:.2f} | {int(m['FP'])} | {int(m['FN'])} | "
                         f"{int(m['IDSW'])} |")
    from pedtrack_cpp import demo

    with tempfile.TemporaryDirectory() as tmp:
        seq_dir = demo.write_scene(demo.make_scene(demo.SceneConfig()), Path(tmp) / "data")
        seqinfo = seq_dir / "seqinfo.ini"
        config = pt.config_for_sequence(default_config(False), seqinfo)
        rec = record(seq_dir / "det" / "det.txt", seqinfo, config, area_from_seqinfo=False)
        keep, _ = learned_rows(rec)
        for name, k in (("off", np.ones_like(keep)), ("learned", keep)):
            m = scored(Path(tmp) / "data", demo.SEQUENCE, rec["result"], k)
            out[f"demo {name}"] = {key: m[key] for key in mc.HEADLINE}
            lines.append(f"| demo (synthetic) | in-sample | {name} | {m['HOTA']:.2f} | "
                         f"{m['MOTA']:.2f} | {m['IDF1']:.2f} | {int(m['FP'])} | {int(m['FN'])} | "
                         f"{int(m['IDSW'])} |")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "learned_coasting.md").write_text("\n".join(lines + details) + "\n")
    (args.out / "learned_coasting.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
    print("\n".join(lines + details))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
