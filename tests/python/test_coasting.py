"""Learned coasting (ReportConfig.learn_coasting, cpp/include/pedtrack/runtime/coasting.hpp): the
rows the engine writes against benchmarks/learned_coasting.py's independent implementation of the
rule on MOT15 runs, that implementation on a hand-built record where each trial is worked out by
hand, and a frame loop's IdLinker.keep against pedtrack track's rows."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks"))
import learned_coasting as lc  # noqa: E402

FPS = 10.0


def _frame(k: int, rows: list[tuple[int, float, float, int]], deaths=()) -> dict:
    """Frame k's record: rows (id, left edge x, vx, misses) of 40 x 100 px boxes, all written."""
    return {"t": (k - 1) / FPS, "ids": np.array([r[0] for r in rows], dtype=np.int64),
            "boxes": np.array([[r[1], 200.0, r[1] + 40.0, 300.0] for r in rows]).reshape(-1, 4),
            "misses": np.array([r[3] for r in rows], dtype=np.int32),
            "velocities": np.array([[r[2], 0.0] for r in rows]).reshape(-1, 2),
            "written": np.ones(len(rows), dtype=bool), "deaths": list(deaths)}  # fmt: skip


def test_the_independent_implementation_on_a_hand_built_record() -> None:
    # Track 1 (100 px/s) is detected, coasts once, and is detected on its prediction: level 1
    # agrees (a_1 = 2/3). Then it coasts and jumps 60 px off its prediction twice: a_1 = (1 + 1)
    # / (2 + 3) = 0.4, so its next coasting row is not written. Track 2 coasts once and is then
    # deleted: no trial.
    frames = [_frame(1, [(1, 100, 100, 0), (2, 500, 0, 0)]),
              _frame(2, [(1, 110, 100, 1), (2, 500, 0, 1)]),  # both written: a_1 = 1/2
              _frame(3, [(1, 120, 100, 0)], deaths=[2]),  # prediction 120: agrees
              _frame(4, [(1, 130, 100, 1)]),  # written: a_1 = 2/3
              _frame(5, [(1, 200, 100, 0)]),  # prediction 140: disagrees (a_1 = 2/4)
              _frame(6, [(1, 210, 100, 1)]),  # written: a_1 = 1/2
              _frame(7, [(1, 280, 100, 0)]),  # prediction 220: disagrees (a_1 = 2/5)
              _frame(8, [(1, 290, 100, 1)])]  # not written
    keep, counts = lc.learned_rows({"frames": frames, "max_misses": 2})
    assert keep.tolist() == [True] * 9 + [False]
    assert counts["trials"][1] == 3 and counts["agree"][1] == 1
    assert counts["trials"][2] == 0


@pytest.mark.parametrize("seq,det", [("KITTI-13", "frcnn.txt"), ("PETS09-S2L1", "frcnn.txt"),
                                     ("ETH-Pedcross2", "frcnn.txt"), ("KITTI-17", "det.txt")])
def test_the_engine_writes_the_rows_of_the_independent_implementation(data, seq, det) -> None:
    """The default's rows (rule on) are the rule-off run's rows that the Python implementation
    keeps, with the same ids and boxes; on these sequences the rule drops rows (the learned
    agreement falls below 1/2 at some level)."""
    seq_dir = data / "MOT15" / "train" / seq
    rec = lc.record(seq_dir / "det" / det, seq_dir / "seqinfo.ini")
    keep, _ = lc.learned_rows(rec)
    assert 0 < (~keep).sum() < len(keep)
    on = pt.track_sequence(seq_dir / "det" / det, seq_dir / "seqinfo.ini",
                           pt.TrackerConfig.image_plane())
    off = rec["result"]
    assert np.array_equal(on["frame"], off["frame"][keep])
    assert np.array_equal(on["ids"], off["ids"][keep])
    assert np.array_equal(on["boxes"], off["boxes"][keep])


def test_a_frame_loop_keeps_the_rows_of_pedtrack_track(data) -> None:
    """Tracker.step with IdLinker.keep and IdLinker.ids writes what track_sequence writes; the
    stateless report_mask writes more rows where the rule learned to drop coasting."""
    seq_dir = data / "MOT15" / "train" / "KITTI-13"
    info = pt.read_seqinfo(seq_dir / "seqinfo.ini")
    config = pt.config_for_sequence(pt.TrackerConfig.image_plane(), seq_dir / "seqinfo.ini")
    tracker, linker = pt.Tracker(config), pt.IdLinker(config)
    dets = pt.read_detections(seq_dir / "det" / "frcnn.txt")
    frames, ids, boxes, stateless = [], [], [], 0
    for frame, d in pt.iter_frames(dets, info["seq_length"]):
        result = tracker.step(pt.ltwh_to_xyxy(d["boxes"]), d["scores"],
                              timestamp=(frame - 1) / info["frame_rate"])
        written = linker.ids(result)
        keep = linker.keep
        assert keep.dtype == bool and len(keep) == len(result)
        assert not np.any(keep & ~pt.report_mask(result, config))
        stateless += int(pt.report_mask(result, config).sum())
        frames += [frame] * int(keep.sum())
        ids += written[keep].tolist()
        boxes.append(result.boxes[keep])
    ref = pt.track_sequence(seq_dir / "det" / "frcnn.txt", seq_dir / "seqinfo.ini",
                            pt.TrackerConfig.image_plane())
    assert np.array_equal(np.array(frames), ref["frame"])
    assert np.array_equal(np.array(ids), ref["ids"])
    xyxy = np.vstack(boxes)
    ltwh = np.column_stack([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]])
    assert np.allclose(ltwh, ref["boxes"])
    assert stateless > len(ref["frame"])
