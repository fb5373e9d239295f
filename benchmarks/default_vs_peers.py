"""The single default configuration against every peer, on every detection set we have.

One configuration for every detector: ``TrackerConfig.image_plane()`` (what ``pedtrack track``
and ``pedtrack-mot`` use with no flags): every detection kept, the score's rank as evidence, P_D,
clutter and birth rates learned from the stream. It runs unchanged on these sets (``--sets``):

* ``frcnn``: det/frcnn.txt, all 11 MOT15 train sequences (Faster R-CNN, probabilities >= 0.5);
* ``det``: det/det.txt, the 8 sequences that have it (ACF, scores about -1 .. 140);
* ``hog``: OpenCV's HOG people detector on ADL-Rundle-6's 525 frames
  (benchmarks/data/hog/ADL-Rundle-6/det/hog.txt, made by benchmarks/hog_detections.py; the SVM
  weight is the score), scored against MOT17-09's ground truth (the same footage) with MOT17 rules:
  only class-1 (pedestrian) rows with consider = 1 count, a tracker box matched (IoU >= 0.5,
  Hungarian) to a distractor row (person on vehicle, static person, distractor, reflection) is
  removed first, and the visibility column is not used (TrackEval's MotChallenge2DBox, as the
  MOTChallenge server scores MOT17);
* ``degraded-fixed``, ``degraded-parts``, ``degraded-clutter``, ``degraded-drop``: frcnn with one
  seeded degradation each (benchmarks/degrade_detections.py, ``--seed``): persistent false boxes
  at fixed places; part boxes and duplicates of true detections; low-score clutter; frames with
  no detections at all. Generated at run time into a temporary folder, scored on the MOT15 gt.

The hard cases of the held-out failure (a static-camera dense crowd, a moving camera) are
MOT15's Venice-2 (static crowd) and ETH-Pedcross2, ADL-Rundle-8, KITTI-13 (moving camera): each
set's per-sequence table has them, and a short "hard cases" table collects them.

Trackers (``--trackers``): ``pedtrack`` (the default, JIPDA), ``pedtrack-gnn`` (the same default
with the kinematic GNN), ``pedtrack-tuned`` (``--preset mot15-acf`` on det, ``mot15-frcnn``
elsewhere), and the peers, all at their defaults and fed every detection, as a user would:
``sort``, ``bytetrack``, ``ocsort`` (the ``trackers`` package), ``stonesoup`` (Stone Soup JPDA
with EHM2 through pyehm) and ``norfair`` (norfair with its MOTChallenge demo's constants); the
last two are set up in benchmarks/more_peers.py. "Default minus best peer" takes, per metric, the
best of all peers (highest HOTA, MOTA, IDF1; lowest FP, FN, IDSW).

What is held out. The default's kinematic values (noise, anchor, size, existence thresholds) were
tuned on frcnn (benchmarks/tune_mot15.py, leave-one-sequence-out numbers in
results/tune_mot15.md); its two other chosen values (jipda.p_gate, report.max_misses) were
chosen on frcnn and the synthetic demo; the re-linking values (report.link_gap,
report.link_distance) leave-one-sequence-out on frcnn (benchmarks/loso_relink.py), with ACF
numbers looked at while the rule was made; the learned coasting rule (report.learn_coasting)
has no value, and of its two variants the one kept was decided after a HOG run
(benchmarks/learned_coasting.py). So: frcnn is in-sample for the kinematics; nothing was
chosen on ACF (``det`` is the leave-one-detector-out result, not strictly held out for the
re-linking rule) nor on HOG or MOT17-09 (``hog`` is held out in detector and ground truth, not
strictly for the coasting rule); the degraded sets are in-sample footage with a held-out
detector. The tuned presets' rows are in-sample on their own detection set.

A run with ``--trackers`` or ``--sequences`` merges into the results files: rows of trackers not
re-run are kept from the previous run when their set's sequences are the same (the page names
the command behind every row), so ``--trackers pedtrack`` re-runs the default alone in seconds.

Usage: PYTHONPATH=python PEDTRACK_DATA=/path/to/shared/data python benchmarks/default_vs_peers.py
       [--sets frcnn det hog degraded-fixed ...] [--trackers pedtrack ...] [--sequences ...]
       [--jobs 2] [--seed 0]
Writes results/default_vs_peers.md and .json (``--out``); ``--pages-only`` rewrites the page
from the .json.
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import tempfile
import time
import warnings
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import degrade_detections as dd  # noqa: E402
import mot15  # noqa: E402
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402
from pedtrack_cpp.evaluation import COMBINED, evaluate  # noqa: E402

BENCH = Path(__file__).resolve().parent
HOG_DETECTIONS, HOG_FOOTAGE, HOG_GT = mc.HOG_DETECTIONS, mc.HOG_FOOTAGE, mc.HOG_GT
DEGRADED = tuple(dd.set_name(k) for k in dd.KINDS)
SETS = ("frcnn", "det", "hog", *DEGRADED)
HARD_CASES = ("Venice-2", "ETH-Pedcross2", "ADL-Rundle-8", "KITTI-13")
METRICS = ("HOTA", "MOTA", "IDF1", "FP", "FN", "IDSW")
HIGHER_IS_BETTER = {"HOTA": True, "MOTA": True, "IDF1": True, "FP": False, "FN": False,
                    "IDSW": False}
DEFAULT = "pedtrack"
PEDTRACK_NAMES = {"pedtrack": "pedtrack default (JIPDA)",
                  "pedtrack-gnn": "pedtrack default, method gnn",
                  "pedtrack-tuned": "pedtrack tuned preset"}
PEER_NAMES = {"sort": "SORT (defaults)", "bytetrack": "ByteTrack (defaults)",
              "ocsort": "OC-SORT (defaults)", "stonesoup": "Stone Soup JPDA+EHM2",
              "norfair": "norfair (MOT demo constants)"}
TRACKERS = (*PEDTRACK_NAMES, *PEER_NAMES)
#: Rough cost order, slowest first, so the long jobs start first.
COST = {"stonesoup": 0, "norfair": 1, "ocsort": 2, "bytetrack": 3, "sort": 4, "pedtrack": 5,
        "pedtrack-tuned": 6, "pedtrack-gnn": 7}


def tuned_preset(set_name: str) -> str:
    return "mot15-acf" if set_name == "det" else "mot15-frcnn"


def label(set_name: str, tracker: str) -> str:
    """What each pedtrack number is: in-sample or held out (see the module docstring)."""
    if tracker in PEER_NAMES:
        return "peer"
    if tracker == "pedtrack-tuned":
        if set_name in ("frcnn", "det"):
            return f"in-sample (--preset {tuned_preset(set_name)}, tuned on these sequences)"
        if set_name == "hog":
            return "held out (--preset mot15-frcnn: tuned on frcnn, not HOG)"
        return "--preset mot15-frcnn: tuned on these sequences' clean frcnn (in-sample footage)"
    return {"frcnn": "kinematics tuned on frcnn (in-sample)",
            "det": "held out (nothing chosen on ACF; looked at for the re-linking and duplicate-track rules)",
            "hog": "held out (nothing chosen on HOG; looked at for the coasting and duplicate-track rules)"}.get(
        set_name, "held-out detector on in-sample footage (frcnn kinematics)")


# ---- the sets -------------------------------------------------------------------------------


def set_layout(set_name: str, split: Path, degraded_root: Path | None) -> dict[str, Any]:
    """Where a set's detections, seqinfo and ground truth are: {"sequences": [...],
    "det": {seq: path}, "seqinfo": {seq: path}, "gt_split": folder, "gt_name": {seq: name}}."""
    if set_name in ("frcnn", "det"):
        seqs = mc.sequences(split, set_name)
        det = {s: mc.detection_path(split, s, set_name) for s in seqs}
        return {"sequences": seqs, "det": det, "seqinfo": {s: mc.seqinfo(split, s) for s in seqs},
                "gt_split": split, "gt_name": {s: s for s in seqs}, "benchmark": "MOT15"}
    if set_name == "hog":
        if not HOG_DETECTIONS.is_file():
            raise SystemExit(f"{HOG_DETECTIONS}: missing (run benchmarks/hog_detections.py)")
        gt_split = split.parent.parent / "MOT17" / "train"
        if not (gt_split / HOG_GT / "gt" / "gt.txt").is_file():
            raise SystemExit(f"{gt_split / HOG_GT / 'gt' / 'gt.txt'}: missing")
        return {"sequences": [HOG_FOOTAGE], "det": {HOG_FOOTAGE: HOG_DETECTIONS},
                "seqinfo": {HOG_FOOTAGE: mc.seqinfo(split, HOG_FOOTAGE)}, "gt_split": gt_split,
                "gt_name": {HOG_FOOTAGE: HOG_GT}, "benchmark": "MOT17"}
    if set_name in DEGRADED:
        assert degraded_root is not None
        seqs = mc.sequences(split, dd.SOURCE)
        root = degraded_root / set_name
        return {"sequences": seqs, "det": {s: root / s / "det" / f"{set_name}.txt" for s in seqs},
                "seqinfo": {s: mc.seqinfo(split, s) for s in seqs}, "gt_split": split,
                "gt_name": {s: s for s in seqs}, "benchmark": "MOT15"}
    raise SystemExit(f"unknown set '{set_name}'")


def load(seq: str, det_path: Path, seqinfo: Path) -> dict[str, Any]:
    """One sequence as mot15.load_sequence gives it, from any detection file."""
    info = pt.read_seqinfo(seqinfo)
    d = pt.read_detections(det_path)
    length = int(info["seq_length"])
    ltwh, scores = d["boxes"], d["scores"]
    xyxy = np.column_stack([ltwh[:, 0], ltwh[:, 1], ltwh[:, 0] + ltwh[:, 2],
                            ltwh[:, 1] + ltwh[:, 3]])
    frames = [(xyxy[a:b], scores[a:b]) for a, b in pt.frame_ranges(d["frame"], length)]
    return {"seq": seq, "length": length, "frame_rate": float(info["frame_rate"]),
            "frames": frames, "det_path": det_path, "seqinfo": seqinfo}


# ---- the trackers ---------------------------------------------------------------------------


def runner(tracker: str, set_name: str) -> Callable[[dict[str, Any]], Any]:
    if tracker in PEDTRACK_NAMES:
        if tracker == "pedtrack-tuned":
            config = pt.preset_config(tuned_preset(set_name))
        else:
            config = pt.TrackerConfig.image_plane()
            if tracker == "pedtrack-gnn":
                config.method = pt.Method.gnn
        return lambda d: mot15.run_pedtrack_cpp(d, config)
    if tracker in ("stonesoup", "norfair"):
        import more_peers

        return more_peers.run_stonesoup_jpda if tracker == "stonesoup" else more_peers.run_norfair
    import trackers

    cls = {"sort": trackers.SORTTracker, "bytetrack": trackers.ByteTrackTracker,
           "ocsort": trackers.OCSORTTracker}[tracker]
    return mot15.peer_runner(cls, None)


def track_job(job: tuple[str, str, str, str, str, str]) -> tuple[str, str, str, float]:
    """Run one tracker on one sequence, write its MOTChallenge file; (set, tracker, seq, s)."""
    set_name, tracker, seq, det_path, seqinfo, out_file = job
    warnings.filterwarnings("ignore")  # the peers' deprecation notices
    data = load(seq, Path(det_path), Path(seqinfo))
    start = time.perf_counter()
    f, i, b, s = runner(tracker, set_name)(data)
    seconds = time.perf_counter() - start
    Path(out_file).parent.mkdir(parents=True, exist_ok=True)
    pt.write_results(out_file, f, i, b, s)
    return set_name, tracker, seq, seconds


def eval_job(job: tuple[str, str, str, str, list[str]]) -> tuple[str, str, dict[str, Any]]:
    """TrackEval on one (set, tracker) results folder: {seq: metrics} plus COMBINED."""
    set_name, tracker, gt_split, results, gt_names = job
    report = evaluate(gt_split, results, gt_names)
    return set_name, tracker, report


# ---- tables ---------------------------------------------------------------------------------


def fmt(v: Any) -> str:
    return f"{v:.1f}" if isinstance(v, float) else str(v)


def best_peer(rows: dict[str, dict[str, Any]], metric: str) -> tuple[str, Any] | None:
    peers = [(n, r[metric]) for n, r in rows.items() if n in PEER_NAMES]
    if not peers:
        return None
    pick = max if HIGHER_IS_BETTER[metric] else min
    return pick(peers, key=lambda p: p[1])


def margins(rows: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Per metric: the best peer, its value and default minus it."""
    out = {}
    if DEFAULT not in rows:
        return out
    for m in METRICS:
        b = best_peer(rows, m)
        if b is not None:
            out[m] = {"peer": b[0], "value": b[1], "margin": rows[DEFAULT][m] - b[1]}
    return out


def margin_line(mg: dict[str, dict[str, Any]]) -> str:
    if not mg:
        return "Default minus the best peer: (default or peers not run)"

    def one(m: str) -> str:
        v = mg[m]["margin"]
        return (f"{m} {v:+.1f}" if isinstance(v, float) else f"{m} {v:+d}") + f" ({mg[m]['peer']})"

    return "Default minus the best peer (per metric, over all peers): " + \
        ", ".join(one(m) for m in METRICS if m in mg)


def md_rows(header: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(header) + " |", "|" + " --- |" * len(header)]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def display(tracker: str, set_name: str) -> str:
    if tracker == "pedtrack-tuned":
        return f"pedtrack --preset {tuned_preset(set_name)}"
    return {**PEDTRACK_NAMES, **PEER_NAMES}[tracker]


def hard_cases(result: dict[str, Any]) -> list[list[str]]:
    rows = []
    for set_name, s in result["sets"].items():
        t = s["trackers"]
        if DEFAULT not in t:
            continue
        for seq in HARD_CASES:
            if seq not in t[DEFAULT]["per_sequence"]:
                continue
            per = {n: r["per_sequence"][seq] for n, r in t.items() if seq in r["per_sequence"]}
            ours = per[DEFAULT]
            b = best_peer(per, "HOTA")
            peer = [PEER_NAMES[b[0]], *(fmt(per[b[0]][m]) for m in METRICS)] if b else ["-"] * 7
            rows.append([set_name, seq, *(fmt(ours[m]) for m in METRICS), *peer])
    return rows


DEGRADATION_NOTES = {
    "fixed": f"{dd.FIXED_PLACES} persistent false boxes per sequence at fixed places, each on "
             f"{dd.FIXED_PRESENCE:.0%} of the frames",
    "parts": f"a part box for {dd.PART_FRACTION:.0%} and a duplicate for "
             f"{dd.DUPLICATE_FRACTION:.0%} of the detections",
    "clutter": f"{dd.CLUTTER_PER_FRAME:g} clutter boxes per frame on average at random places",
    "drop": f"{dd.DROP_FRACTION:.0%} of the frames with detections lose all of them",
}


def set_note(set_name: str) -> str:
    """One line on what a set is, for the page."""
    if set_name == "hog":
        return ("OpenCV's HOG people detector on ADL-Rundle-6's frames (SVM weight as the score, "
                "hitThreshold 0: benchmarks/hog_detections.py), scored on MOT17-09's ground "
                "truth (the same footage) with MOT17 rules.")
    if set_name not in DEGRADED:
        return ""
    kind = dd.KINDS[DEGRADED.index(set_name)]
    note = f"frcnn with {DEGRADATION_NOTES[kind]} (benchmarks/degrade_detections.py)."
    if kind != "drop":
        cut = pt.preset_config("mot15-frcnn").get("detection.score_threshold")
        note += (f" The added boxes score {dd.LOW_SCORE_MIN}-{dd.LOW_SCORE_MAX}, the bottom of "
                 f"frcnn's range; --preset mot15-frcnn drops every detection below {cut:g}, so "
                 "its row is its frcnn row.")
    return note


def write_pages(result: dict[str, Any], out: Path) -> None:
    commands = sorted({r["command"] for s in result["sets"].values()
                       for r in s["trackers"].values()})
    many = len(commands) > 1
    md = ["# One default on every detection set: against every peer\n",
          ("Commands (the `run` column names the one behind each row):\n" if many
           else "Command:\n"),
          *(f"    [{k + 1}] {c}\n" if many else f"    {c}\n" for k, c in enumerate(commands)),
          "TrackEval via `pedtrack_cpp.evaluation.evaluate` (MOT15 rules; MOT17 rules for the "
          "`hog` set, scored on MOT17-09's ground truth). The default is "
          "`TrackerConfig.image_plane()` with no flag; every peer at its defaults on every "
          "detection. The `evaluation` column says what each pedtrack number is: in-sample or "
          "held out (benchmarks/default_vs_peers.py's docstring). Seconds: tracking time summed "
          "over the set's sequences (no evaluation), on the machine and load of that run.\n"]
    hc = hard_cases(result)
    if hc:
        md += ["## Hard cases: static crowd (Venice-2) and moving camera (ETH-Pedcross2, "
               "ADL-Rundle-8, KITTI-13)\n",
               "pedtrack default against the peer with the best HOTA on that sequence.\n",
               md_rows(["set", "sequence", *(f"default {m}" for m in METRICS), "best peer",
                        *METRICS], hc) + "\n"]
    for set_name, s in result["sets"].items():
        t = s["trackers"]
        order = [n for n in TRACKERS if n in t]
        extra = f", degradation seed {s['seed']}" if "seed" in s else ""
        md += [f"## {set_name}: {len(s['sequences'])} sequence"
               f"{'s' if len(s['sequences']) > 1 else ''} ({s['benchmark']} ground truth{extra})\n",
               *([set_note(set_name) + "\n"] if set_note(set_name) else []),
               md_rows(["tracker", *METRICS, "seconds", "evaluation", *(["run"] if many else [])],
                       [[display(n, set_name), *(fmt(t[n]["combined"][m]) for m in METRICS),
                         f"{t[n]['seconds']:.1f}", t[n]["evaluation"],
                         *([str(commands.index(t[n]["command"]) + 1)] if many else [])]
                        for n in order]) + "\n",
               margin_line(s["margin"]) + "\n"]
        rows = [[seq, display(n, set_name), *(fmt(t[n]["per_sequence"][seq][m]) for m in METRICS)]
                for seq in s["sequences"] for n in order]
        md += ["<details><summary>per sequence</summary>\n",
               md_rows(["sequence", "tracker", *METRICS], rows) + "\n", "</details>\n"]
    out.mkdir(parents=True, exist_ok=True)
    (out / "default_vs_peers.json").write_text(json.dumps(result, indent=2) + "\n")
    (out / "default_vs_peers.md").write_text("\n".join(md))


def print_summary(result: dict[str, Any]) -> None:
    for set_name, s in result["sets"].items():
        print(f"\n{set_name} (combined, {len(s['sequences'])} sequences)")
        t = s["trackers"]
        print(f"  {'tracker':32s} " + " ".join(f"{m:>7s}" for m in METRICS))
        for n in [n for n in TRACKERS if n in t]:
            print(f"  {display(n, set_name):32s} " +
                  " ".join(f"{fmt(t[n]['combined'][m]):>7s}" for m in METRICS))
        print("  " + margin_line(s["margin"]))
    hc = hard_cases(result)
    if hc:
        print("\nhard cases (default vs best-HOTA peer): set, sequence, default "
              + "/".join(METRICS) + " | peer " + "/".join(METRICS))
        for r in hc:
            print("  " + " ".join(r[:2]) + "  " + " ".join(r[2:8]) + " | " + r[8] + " "
                  + " ".join(r[9:]))


# ---- main -----------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", nargs="+", default=list(SETS), choices=SETS)
    ap.add_argument("--trackers", nargs="+", default=list(TRACKERS), choices=TRACKERS)
    ap.add_argument("--sequences", nargs="+", help="a subset of each set's sequences")
    ap.add_argument("--seed", type=int, default=0, help="seed of the degraded sets")
    ap.add_argument("--jobs", type=int, default=2,
                    help="worker processes (the development machine has 2 cores)")
    ap.add_argument("--out", type=Path, default=BENCH / "results")
    ap.add_argument("--pages-only", action="store_true",
                    help="rewrite the .md page from the existing .json without running anything")
    args = ap.parse_args(argv)
    if args.pages_only:
        write_pages(json.loads((args.out / "default_vs_peers.json").read_text()), args.out)
        print(f"wrote {args.out / 'default_vs_peers.md'} from its .json")
        return 0
    command = "PYTHONPATH=python PEDTRACK_DATA=... python benchmarks/default_vs_peers.py " + \
        shlex.join(argv if argv is not None else sys.argv[1:])
    print(command.rstrip(), flush=True)
    command = command.rstrip()
    split = mc.data_root()
    wall = time.perf_counter()

    previous: dict[str, Any] = {}
    old = args.out / "default_vs_peers.json"
    if old.is_file():
        try:
            previous = json.loads(old.read_text()).get("sets", {})
        except (json.JSONDecodeError, AttributeError):
            previous = {}

    with tempfile.TemporaryDirectory(prefix="pedtrack-vs-peers-") as tmp_name:
        tmp = Path(tmp_name)
        layouts = {}
        for set_name in args.sets:
            if set_name in DEGRADED:
                kind = DEGRADED.index(set_name)
                dd.write_degraded(split, dd.KINDS[kind], args.seed, tmp / "det" / set_name)
            lay = set_layout(set_name, split, tmp / "det")
            if args.sequences:
                unknown = [s for s in args.sequences if s not in mc.ALL_SEQUENCES]
                if unknown:
                    raise SystemExit(f"--sequences: unknown sequence(s) {', '.join(unknown)}")
                lay["sequences"] = [s for s in lay["sequences"] if s in args.sequences]
            if lay["sequences"]:
                layouts[set_name] = lay
            else:
                print(f"{set_name}: none of the chosen sequences; skipped", flush=True)

        jobs = []
        for set_name, lay in layouts.items():
            for tracker in args.trackers:
                for seq in lay["sequences"]:
                    out_file = tmp / "res" / set_name / tracker / f"{lay['gt_name'][seq]}.txt"
                    jobs.append((set_name, tracker, seq, str(lay["det"][seq]),
                                 str(lay["seqinfo"][seq]), str(out_file)))
        size = {j: Path(j[3]).stat().st_size for j in jobs}
        jobs.sort(key=lambda j: (COST[j[1]], -size[j]))
        seconds: dict[tuple[str, str], float] = {}
        with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            done = 0
            for set_name, tracker, seq, s in pool.map(track_job, jobs):
                done += 1
                seconds[(set_name, tracker)] = seconds.get((set_name, tracker), 0.0) + s
                print(f"[{done}/{len(jobs)}] {set_name} {tracker} {seq}: {s:.1f} s "
                      f"({time.perf_counter() - wall:.0f} s)", flush=True)
            evals = [(set_name, tracker, str(lay["gt_split"]),
                      str(tmp / "res" / set_name / tracker),
                      [lay["gt_name"][s] for s in lay["sequences"]])
                     for set_name, lay in layouts.items() for tracker in args.trackers]
            reports = list(pool.map(eval_job, evals))

    result: dict[str, Any] = {"sets": {}}
    for set_name in SETS:
        if set_name not in layouts:
            if set_name in previous:
                result["sets"][set_name] = previous[set_name]
            continue
        lay = layouts[set_name]
        entry: dict[str, Any] = {"sequences": lay["sequences"], "benchmark": lay["benchmark"],
                                 "trackers": {}}
        if set_name in DEGRADED:
            entry["seed"] = args.seed
        if set_name == "hog":
            entry["ground_truth"] = f"MOT17/train/{HOG_GT}"
        kept = previous.get(set_name, {})
        if kept.get("sequences") == lay["sequences"] and \
                (set_name not in DEGRADED or kept.get("seed") == args.seed):
            entry["trackers"].update({n: r for n, r in kept.get("trackers", {}).items()
                                      if n not in args.trackers})
        for s_name, tracker, report in reports:
            if s_name != set_name:
                continue
            per = {seq: {m: report[lay["gt_name"][seq]][m] for m in METRICS}
                   for seq in lay["sequences"]}
            entry["trackers"][tracker] = {
                "evaluation": label(set_name, tracker), "command": command,
                "seconds": seconds.get((set_name, tracker), 0.0),
                "combined": {m: report[COMBINED][m] for m in METRICS}, "per_sequence": per}
        entry["trackers"] = {n: entry["trackers"][n] for n in TRACKERS if n in entry["trackers"]}
        entry["margin"] = margins({n: r["combined"] for n, r in entry["trackers"].items()})
        result["sets"][set_name] = entry
    print_summary(result)
    write_pages(result, args.out)
    print(f"\nwrote {args.out / 'default_vs_peers.md'} and {args.out / 'default_vs_peers.json'} "
          f"(wall {time.perf_counter() - wall:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
