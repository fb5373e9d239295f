"""MOT15 train benchmark: pedtrack JIPDA and kinematic GNN against SORT, ByteTrack and OC-SORT.

Every tracker gets the same detection files and is evaluated the same way: its MOTChallenge
result files are written to a temporary folder and scored by ``pedtrack_cpp.evaluation.evaluate``
(TrackEval, MOT15 rules). Two detection sets:

* ``frcnn``: det/frcnn.txt, all 11 train sequences (Faster R-CNN, scores are probabilities >= 0.5);
* ``det``: det/det.txt, the 8 sequences that have it (the official ACF detections; scores are not
  probabilities, about -1 .. 140).

Trackers:

* ``pedtrack-jipda``: ``TrackerConfig.image_plane()`` for frcnn, ``mot15_acf()`` for det
  (the presets tuned by ``benchmarks/tune_mot15.py``), run by ``pedtrack_cpp.track_sequence``;
* ``pedtrack-gnn``: the same presets with ``method = Method.gnn`` (kinematic cost, no appearance);
* ``sort``, ``bytetrack``, ``ocsort``: ``trackers.SORTTracker``, ``ByteTrackTracker``,
  ``OCSORTTracker`` (the Apache-2.0 ``trackers`` package) with their default parameters, given the
  sequence frame rate, fed one ``supervision.Detections`` per frame; a row is written for every
  returned detection with a tracker id (ids + 1, MOTChallenge ids start at 1). Each peer runs
  twice: ``(raw)`` on every detection with its own default score thresholds (which assume
  probabilities: on ACF scores they keep almost everything), and ``(filtered)`` on the detections
  that pass our preset's score threshold, i.e. on exactly the detections our trackers use.
  Filtering removes the low-score detections ByteTrack's second association stage is built for,
  so for ByteTrack the raw run is the fair one; both are shown.

In-sample caveat: the presets were tuned on these same sequences; the leave-one-sequence-out
held-out numbers of the tuning run (``benchmarks/results/tune_mot15.json``) are copied into the
markdown report when that file exists.

Runtime: wall time of tracking only (detections already in memory, no evaluation), per frame,
best of ``--repeat`` runs, as a ratio against SORT measured in the same process. pedtrack is timed
twice: ``track_sequence`` (C++ loop over the whole sequence, including reading the file) and a
Python loop calling ``Tracker.step`` per frame (the peers' situation).

Usage: PYTHONPATH=python PEDTRACK_DATA=/work/shared/data python benchmarks/mot15.py
Writes benchmarks/results/mot15.md and mot15.json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402
from pedtrack_cpp.evaluation import COMBINED, evaluate  # noqa: E402

SequenceData = dict[str, Any]


def load_sequence(split: Path, seq: str, detector: str) -> SequenceData:
    info = pt.read_seqinfo(mc.seqinfo(split, seq))
    d = pt.read_detections(mc.detection_path(split, seq, detector))
    length = int(info["seq_length"])
    ranges = pt.frame_ranges(d["frame"], length)
    ltwh, scores = d["boxes"], d["scores"]
    xyxy = np.column_stack([ltwh[:, 0], ltwh[:, 1], ltwh[:, 0] + ltwh[:, 2],
                            ltwh[:, 1] + ltwh[:, 3]])
    frames = [(xyxy[a:b], scores[a:b]) for a, b in ranges]
    return {"seq": seq, "length": length, "frame_rate": float(info["frame_rate"]),
            "frames": frames, "det_path": mc.detection_path(split, seq, detector),
            "seqinfo": mc.seqinfo(split, seq)}


Rows = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # frame, id, ltwh, score


def _rows(frames: list[int], ids: list[np.ndarray], boxes: list[np.ndarray],
          scores: list[np.ndarray]) -> Rows:
    if not frames:
        return (np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 4)), np.zeros(0))
    f = np.concatenate([np.full(len(i), k, np.int64) for k, i in zip(frames, ids)])
    b = np.concatenate(boxes).reshape(-1, 4)
    ltwh = np.column_stack([b[:, 0], b[:, 1], b[:, 2] - b[:, 0], b[:, 3] - b[:, 1]])
    return f, np.concatenate(ids).astype(np.int64), ltwh, np.concatenate(scores)


def run_pedtrack_cpp(data: SequenceData, config: Any) -> Rows:
    r = pt.track_sequence(data["det_path"], data["seqinfo"], config)
    return r["frame"], r["ids"], r["boxes"], r["scores"]


def run_pedtrack_python(data: SequenceData, config: Any) -> None:
    """The per-frame Python loop (timed only; its rows equal track_sequence's)."""
    c = pt.config_for_sequence(config, data["seqinfo"])
    tracker = pt.Tracker(c)
    for k, (boxes, scores) in enumerate(data["frames"]):
        tracker.step(boxes, scores, timestamp=k / data["frame_rate"])


def peer_runner(cls: type, threshold: float | None) -> Callable[[SequenceData], Rows]:
    def run(data: SequenceData) -> Rows:
        import supervision as sv

        tracker = cls(frame_rate=data["frame_rate"])
        frames, ids, boxes, scores = [], [], [], []
        for k, (xyxy, conf) in enumerate(data["frames"]):
            if threshold is not None:
                keep = conf >= threshold
                xyxy, conf = xyxy[keep], conf[keep]
            dets = sv.Detections(xyxy=xyxy.reshape(-1, 4).astype(np.float64),
                                 confidence=conf.astype(np.float64),
                                 class_id=np.zeros(len(conf), dtype=int))
            out = tracker.update(dets)
            tid = np.asarray(out.tracker_id if out.tracker_id is not None else [], dtype=int)
            good = tid >= 0
            if good.any():
                frames.append(k + 1)
                ids.append(tid[good] + 1)
                boxes.append(np.asarray(out.xyxy)[good])
                scores.append(np.ones(int(good.sum())))
        return _rows(frames, ids, boxes, scores)

    return run


def best_time(fn: Callable[[], Any], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def fmt(v: Any) -> str:
    return f"{v:.1f}" if isinstance(v, float) else str(v)


def text_table(title: str, rows: dict[str, dict[str, Any]], keys: tuple[str, ...]) -> str:
    cells = [["", *keys]] + [[n, *(fmt(m[k]) for k in keys)] for n, m in rows.items()]
    w = [max(len(r[i]) for r in cells) for i in range(len(cells[0]))]
    lines = [title] + ["  ".join([r[0].ljust(w[0])] + [c.rjust(x) for c, x in zip(r[1:], w[1:])])
                       for r in cells]
    return "\n".join(lines)


def md_table(rows: dict[str, dict[str, Any]], keys: tuple[str, ...], first: str) -> str:
    out = [f"| {first} | " + " | ".join(keys) + " |", "|" + " --- |" * (len(keys) + 1)]
    out += [f"| {n} | " + " | ".join(fmt(m[k]) for k in keys) + " |" for n, m in rows.items()]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--detectors", nargs="+", default=list(mc.DETECTORS), choices=mc.DETECTORS)
    ap.add_argument("--repeat", type=int, default=3, help="timing runs per tracker (best kept)")
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    command = "PYTHONPATH=python PEDTRACK_DATA=... python benchmarks/mot15.py " + \
        shlex.join(argv if argv is not None else sys.argv[1:])
    print(command, flush=True)
    warnings.filterwarnings("ignore")  # the peers' deprecation notices
    import trackers

    split = mc.data_root()
    result: dict[str, Any] = {"command": command, "trackers_version": trackers.__version__
                              if hasattr(trackers, "__version__") else None, "detectors": {}}
    md = ["# MOT15 train benchmark\n", f"Command: `{command}`\n",
          "Evaluated with `pedtrack_cpp.evaluation.evaluate` (TrackEval, MOT15). The pedtrack "
          "presets were tuned on these sequences (in-sample); see the held-out section.\n"]
    for detector in args.detectors:
        seqs = mc.sequences(split, detector)
        datas = [load_sequence(split, s, detector) for s in seqs]
        frames_total = sum(d["length"] for d in datas)
        jipda, gnn = mc.preset("jipda", detector), mc.preset("gnn", detector)
        thr = jipda.detection.score_threshold
        runners: dict[str, Callable[[SequenceData], Rows]] = {
            "pedtrack-jipda": lambda d, c=jipda: run_pedtrack_cpp(d, c),
            "pedtrack-gnn": lambda d, c=gnn: run_pedtrack_cpp(d, c),
        }
        for name, cls in (("sort", trackers.SORTTracker),
                          ("bytetrack", trackers.ByteTrackTracker),
                          ("ocsort", trackers.OCSORTTracker)):
            runners[f"{name} (raw)"] = peer_runner(cls, None)
            runners[f"{name} (filtered)"] = peer_runner(cls, thr)
        metrics: dict[str, dict[str, dict[str, Any]]] = {}
        seconds: dict[str, float] = {}
        for name, run in runners.items():
            with tempfile.TemporaryDirectory(prefix="pedtrack-mot15-") as tmp:
                outputs = {d["seq"]: run(d) for d in datas}
                for seq, (f, i, b, s) in outputs.items():
                    pt.write_results(Path(tmp) / f"{seq}.txt", f, i, b, s)
                report = evaluate(split, tmp, seqs)
            metrics[name] = {k: {m: v[m] for m in mc.HEADLINE} for k, v in report.items()}
            seconds[name] = best_time(lambda: [run(d) for d in datas], args.repeat)
            c = metrics[name][COMBINED]
            print(f"{detector:5s} {name:22s} HOTA {c['HOTA']:5.1f} MOTA {c['MOTA']:5.1f} "
                  f"IDF1 {c['IDF1']:5.1f}  {1e3 * seconds[name] / frames_total:.3f} ms/frame",
                  flush=True)
        for name, cfg in (("pedtrack-jipda (Python step loop)", jipda),
                          ("pedtrack-gnn (Python step loop)", gnn)):
            seconds[name] = best_time(lambda c=cfg: [run_pedtrack_python(d, c) for d in datas],
                                      args.repeat)
        base = seconds["sort (raw)"]
        timing = {n: {"ms_per_frame": 1e3 * s / frames_total, "ratio_vs_sort": s / base}
                  for n, s in seconds.items()}
        combined = {n: m[COMBINED] for n, m in metrics.items()}
        title = f"{detector}: {len(seqs)} sequences, {frames_total} frames, " \
                f"pedtrack score threshold {thr:g}"
        print("\n" + text_table(f"COMBINED, {title}", combined, mc.HEADLINE))
        per_seq_md = []
        for seq in seqs:
            rows = {n: m[seq] for n, m in metrics.items()}
            print("\n" + text_table(f"{seq} ({detector})", rows, mc.HEADLINE))
            per_seq_md.append(f"### {seq}\n\n" + md_table(rows, mc.HEADLINE, "tracker") + "\n")
        shown = {n: {"ms_per_frame": f"{t['ms_per_frame']:.4f}",
                     "ratio_vs_sort": f"{t['ratio_vs_sort']:.4f}"} for n, t in timing.items()}
        print("\n" + text_table("Runtime (tracking only; ratio against SORT (raw), same process)",
                                shown, ("ms_per_frame", "ratio_vs_sort")))
        md += [f"## {title}\n", "### COMBINED\n", md_table(combined, mc.HEADLINE, "tracker") + "\n",
               "### Runtime per frame (ratio against SORT (raw) in the same process)\n",
               md_table({n: {k: (f"{v:.3f}" if k == "ms_per_frame" else f"{v:.2f}")
                             for k, v in t.items()} for n, t in timing.items()},
                        ("ms_per_frame", "ratio_vs_sort"), "tracker") + "\n",
               *per_seq_md]
        result["detectors"][detector] = {
            "sequences": seqs, "frames": frames_total, "score_threshold": thr,
            "metrics": metrics, "timing": timing,
            "presets": {"jipda": str(jipda), "gnn": str(gnn)}}
    tune = Path(__file__).resolve().parent / "results" / "tune_mot15.json"
    if tune.is_file():
        t = json.loads(tune.read_text())
        md.append("## Held-out numbers (leave one sequence out, from tune_mot15.json)\n")
        md.append(f"Tuning command: `{t['command']}`\n")
        for stage, entry in t["stages"].items():
            if "held_out" in entry:
                md.append(f"### {stage}\n\n" + md_table(entry["held_out"], mc.HEADLINE, "sequence")
                          + "\n")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "mot15.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "mot15.md").write_text("\n".join(md))
    print(f"\nwrote {args.out / 'mot15.md'} and {args.out / 'mot15.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
