"""Shared pieces of the MOT15 benchmark and tuning scripts (not part of the package).

* ``sequences(detector)``: the MOT15 train sequences that have ``det/<detector>.txt``.
* ``FastEvaluator``: TrackEval's own HOTA / CLEAR / Identity code run in-process on arrays, with
  the ground truth read once. It does what ``pedtrack_cpp.evaluation.evaluate`` makes TrackEval do
  for MOT15 (keep ground-truth rows with consider != 0, no distractor removal, IoU of
  (left, top, width, height) boxes, ids relabelled to 0..n-1, sequences combined by TrackEval's
  ``combine_sequences``), without the file round trip, so a tuning step costs tens of
  milliseconds instead of half a second per sequence. ``benchmarks/mot15.py --check-fast-eval``
  compares the two on real results; the published tables always come from ``evaluate``.
* ``make_config(method, detector, params)``: a TrackerConfig from the tuned preset and dotted
  overrides such as ``{"kinematic.sigma_q": 0.3}``, set through ``TrackerConfig.set`` (the keys
  of ``pedtrack_cpp.config_keys()``).
* ``leave_one_sequence_out`` and ``idf1_change_lines``: the held-out choice over a grid and the
  per-sequence IDF1 table of the leave-one-sequence-out probes.
"""

from __future__ import annotations

import contextlib
import io
import os
import warnings
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

import pedtrack_cpp as pt

#: All 11 MOT15 train sequences (every one has det/frcnn.txt; 8 have det/det.txt).
ALL_SEQUENCES = (
    "ADL-Rundle-6", "ADL-Rundle-8", "ETH-Bahnhof", "ETH-Pedcross2", "ETH-Sunnyday", "KITTI-13",
    "KITTI-17", "PETS09-S2L1", "TUD-Campus", "TUD-Stadtmitte", "Venice-2",
)  # fmt: skip
#: Detection files: "det" = the official public ACF detections (scores are not probabilities,
#: roughly -1 .. 140), "frcnn" = the Faster R-CNN detections SORT's MOT15 results use (scores are
#: probabilities, all >= 0.5).
DETECTORS = ("frcnn", "det")
#: Report entries printed and stored by the scripts.
HEADLINE = ("HOTA", "MOTA", "IDF1", "IDSW", "FP", "FN")
#: The HOG set: OpenCV's HOG people detector on ADL-Rundle-6's frames
#: (benchmarks/hog_detections.py), scored on MOT17-09's ground truth (the same footage).
HOG_DETECTIONS = Path(__file__).resolve().parent / "data" / "hog" / "ADL-Rundle-6" / "det" / "hog.txt"
HOG_FOOTAGE, HOG_GT = "ADL-Rundle-6", "MOT17-09"


def hog_gt_split(split: Path) -> Path | None:
    """The MOT17 train folder beside MOT15 ``split`` when it has MOT17-09's gt and the HOG
    detections exist, else None."""
    gt_split = split.parent.parent / "MOT17" / "train"
    ok = HOG_DETECTIONS.is_file() and (gt_split / HOG_GT / "gt" / "gt.txt").is_file()
    return gt_split if ok else None


def evaluate_rows(gt_split: Path, seq: str, frame: np.ndarray, ids: np.ndarray,
                  boxes: np.ndarray, scores: np.ndarray) -> dict[str, Any]:
    """TrackEval's combined metrics of one sequence's rows (boxes left, top, width, height)
    against ``gt_split``/``seq``."""
    import tempfile

    from pedtrack_cpp.evaluation import COMBINED, evaluate
    from pedtrack_cpp.mot import write_sequence_results

    with tempfile.TemporaryDirectory() as tmp:
        write_sequence_results(tmp, seq, frame, ids, boxes, scores)
        return evaluate(gt_split, tmp, [seq])[COMBINED]


def data_root() -> Path:
    root = os.environ.get("PEDTRACK_DATA")
    if not root:
        raise SystemExit("PEDTRACK_DATA is not set (point it at the shared data folder)")
    split = Path(root) / "MOT15" / "train"
    if not split.is_dir():
        raise SystemExit(f"'{split}' is not a directory")
    return split


def sequences(split: Path, detector: str) -> list[str]:
    return [s for s in ALL_SEQUENCES if (split / s / "det" / f"{detector}.txt").is_file()]


def detection_path(split: Path, seq: str, detector: str) -> Path:
    return split / seq / "det" / f"{detector}.txt"


def seqinfo(split: Path, seq: str) -> Path:
    return split / seq / "seqinfo.ini"


# ---- configuration --------------------------------------------------------------------------


def preset(method: str, detector: str) -> Any:
    """The tuned image-plane preset for a method ("jipda" or "gnn") and a detector."""
    c = pt.preset_config("mot15-acf" if detector == "det" else "mot15-frcnn")
    c.set("method", method)
    return c


def set_param(config: Any, key: str, value: Any) -> None:
    """Set the field of dotted key "a.b" in place (TrackerConfig.set: numbers exactly, enum
    fields by their member name); ranges are checked by validate()."""
    config.set(key, value)


def make_config(method: str, detector: str, params: Mapping[str, Any]) -> Any:
    c = preset(method, detector)
    for key, value in params.items():
        set_param(c, key, value)
    c.validate()
    return c


# ---- fast in-process TrackEval --------------------------------------------------------------


@contextlib.contextmanager
def _quiet() -> Any:
    sink = io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            yield


class FastEvaluator:
    """TrackEval metrics on result arrays; the ground truth of each sequence is read once."""

    def __init__(self, split: Path, seqs: Iterable[str], families: Iterable[str]) -> None:
        with _quiet():
            import trackeval
            self._metrics = {f: getattr(trackeval.metrics, f)({"PRINT_CONFIG": False})
                             for f in families}
        self._gt: dict[str, tuple[int, list[np.ndarray], list[np.ndarray]]] = {}
        for seq in seqs:
            length = int(pt.read_seqinfo(seqinfo(split, seq))["seq_length"])
            g = pt.read_ground_truth(split / seq / "gt" / "gt.txt")
            keep = (g["consider"] != 0) & (g["frame"] >= 1) & (g["frame"] <= length)
            frames, ids, boxes = g["frame"][keep], g["id"][keep], g["boxes"][keep]
            gt_ids = [ids[frames == t + 1] for t in range(length)]
            gt_boxes = [boxes[frames == t + 1] for t in range(length)]
            self._gt[seq] = (length, gt_ids, gt_boxes)

    def sequence(self, seq: str, frame: np.ndarray, ids: np.ndarray, boxes: np.ndarray) -> dict:
        """TrackEval's per-sequence result {family: fields} for one sequence's tracks."""
        length, gt_ids, gt_boxes = self._gt[seq]
        order = np.argsort(frame, kind="stable")
        frame, ids, boxes = frame[order], ids[order], boxes[order]
        starts = np.searchsorted(frame, np.arange(1, length + 2))
        u_gt = np.unique(np.concatenate(gt_ids)) if length else np.zeros(0, int)
        u_tr = np.unique(ids)
        data: dict[str, Any] = {
            "gt_ids": [np.searchsorted(u_gt, g) for g in gt_ids],
            "tracker_ids": [np.searchsorted(u_tr, ids[starts[t] : starts[t + 1]])
                            for t in range(length)],
            "similarity_scores": self._ious(gt_boxes, boxes, starts, length),
        }
        data.update(
            num_timesteps=length,
            num_gt_ids=len(u_gt),
            num_tracker_ids=len(u_tr),
            num_gt_dets=int(sum(len(g) for g in gt_ids)),
            num_tracker_dets=len(ids),
            seq=seq,
        )
        with _quiet():
            return {f: m.eval_sequence(data) for f, m in self._metrics.items()}

    @staticmethod
    def _ious(gt_boxes: list[np.ndarray], boxes: np.ndarray, starts: np.ndarray,
              length: int) -> list[np.ndarray]:
        """Per frame, the IoU matrix (gt x tracker) of (left, top, width, height) boxes, all
        frames in one vectorised pass with TrackEval's arithmetic (_calculate_box_ious)."""
        n_gt = np.array([len(g) for g in gt_boxes])
        n_tr = np.diff(starts[: length + 1])
        pairs = n_gt * n_tr
        total = int(pairs.sum())
        frame_of_pair = np.repeat(np.arange(length), pairs)
        offset = np.concatenate(([0], np.cumsum(pairs)[:-1]))
        local = np.arange(total) - offset[frame_of_pair]
        gt_all = np.concatenate(gt_boxes) if length else np.zeros((0, 4))
        gt_start = np.concatenate(([0], np.cumsum(n_gt)[:-1]))
        gi = gt_start[frame_of_pair] + local // np.maximum(n_tr[frame_of_pair], 1)
        ti = starts[frame_of_pair] + local % np.maximum(n_tr[frame_of_pair], 1)
        b1 = gt_all[gi].copy()
        b2 = boxes[ti].copy()
        for b in (b1, b2):
            b[:, 2] = b[:, 0] + b[:, 2]
            b[:, 3] = b[:, 1] + b[:, 3]
        inter = np.maximum(np.minimum(b1[:, 2], b2[:, 2]) - np.maximum(b1[:, 0], b2[:, 0]), 0) * \
            np.maximum(np.minimum(b1[:, 3], b2[:, 3]) - np.maximum(b1[:, 1], b2[:, 1]), 0)
        a1 = (b1[:, 2] - b1[:, 0]) * (b1[:, 3] - b1[:, 1])
        a2 = (b2[:, 2] - b2[:, 0]) * (b2[:, 3] - b2[:, 1])
        union = a1 + a2 - inter
        eps = np.finfo("float").eps
        inter[(a1 <= 0 + eps) | (a2 <= 0 + eps) | (union <= 0 + eps)] = 0
        union[union <= 0 + eps] = 1
        iou = inter / union
        cuts = np.cumsum(pairs)[:-1]
        return [m.reshape(n_gt[t], n_tr[t]) for t, m in enumerate(np.split(iou, cuts))]

    def combine(self, per_seq: Mapping[str, dict]) -> dict:
        with _quiet():
            return {
                f: m.combine_sequences({s: r[f] for s, r in per_seq.items()})
                for f, m in self._metrics.items()
            }


def summary(result: Mapping[str, Mapping[str, Any]]) -> dict[str, float]:
    """The headline numbers of one TrackEval result (a sequence or a combination)."""
    out: dict[str, float] = {}
    if "HOTA" in result:
        out["HOTA"] = 100.0 * float(np.mean(result["HOTA"]["HOTA"]))
    if "CLEAR" in result:
        c = result["CLEAR"]
        out.update(MOTA=100.0 * c["MOTA"], IDSW=int(c["IDSW"]), FP=int(c["CLR_FP"]),
                   FN=int(c["CLR_FN"]))
    if "Identity" in result:
        out["IDF1"] = 100.0 * result["Identity"]["IDF1"]
    return out


def leave_one_sequence_out(ev: FastEvaluator, seqs: list[str], grid: Iterable[Any],
                           per: Mapping[Any, Mapping[str, Any]],
                           criterion: str) -> tuple[dict[str, float], dict[str, Any]]:
    """Each sequence scored with the grid value whose combined ``criterion`` (a ``summary`` key)
    is best on the other sequences; returns (the held-out sequences combined, as ``summary``
    gives it, {sequence: the value chosen for it}). ``per[value][sequence]``: ``ev.sequence``."""
    grid = list(grid)
    held, chosen = {}, {}
    for s in seqs:
        others = [x for x in seqs if x != s]
        best = max(grid, key=lambda v: summary(ev.combine({x: per[v][x] for x in others}))[criterion])
        chosen[s], held[s] = best, per[best][s]
    return summary(ev.combine(held)), chosen


def idf1_change_lines(seqs: list[str], per: Mapping[Any, Mapping[str, Any]],
                      columns: list[tuple[Any, str]], summary_text: str) -> list[str]:
    """A folded Markdown table: per sequence, IDF1 at the first column's value and the change at
    each other one. ``columns``: (grid value, its label) in order; ``per`` as for
    leave_one_sequence_out."""
    (base_value, base_label), rest = columns[0], columns[1:]
    head = " | ".join(label for _, label in rest)
    out = [f"<details><summary>{summary_text}</summary>", "",
           f"| sequence | IDF1 at {base_label} | {head} |",
           "| --- | --- |" + " --- |" * len(rest)]
    for s in seqs:
        base = summary(per[base_value][s])["IDF1"]
        cells = " | ".join(f"{summary(per[v][s])['IDF1'] - base:+.1f}" for v, _ in rest)
        out.append(f"| {s} | {base:.1f} | {cells} |")
    return out + ["", "</details>"]
