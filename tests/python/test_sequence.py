"""pedtrack_cpp.SequenceRunner (pedtrack/runtime/sequence.hpp) through Python: frame by frame it
writes the rows of the whole-sequence run, it takes per-frame camera motion and embeddings, and a
rejected frame changes nothing."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt


def _seq(data: Path, name: str = "TUD-Campus") -> Path:
    return data / "MOT15" / "train" / name


@pytest.mark.data
@pytest.mark.parametrize("method", ["jipda", "gnn"])
def test_frame_by_frame_equals_track_sequence(data: Path, method: str) -> None:
    seq = _seq(data)
    config = pt.TrackerConfig.image_plane()
    config.method = method
    det, info = seq / "det" / "frcnn.txt", seq / "seqinfo.ini"
    whole = pt.track_sequence(det, info, config)
    runner = pt.SequenceRunner(det, info, config)
    assert runner.num_frames == pt.read_seqinfo(info)["seq_length"]
    table = pt.read_detections(det)
    while not runner.done:
        boxes, scores = runner.next_detections()
        rows = table["frame"] == runner.frames_done + 1
        ltwh = table["boxes"][rows]
        np.testing.assert_array_equal(boxes, np.hstack([ltwh[:, :2], ltwh[:, :2] + ltwh[:, 2:]]))
        np.testing.assert_array_equal(scores, table["scores"][rows])
        runner.step(camera_motion=np.eye(3))
    got = runner.results()
    for key in ("frame", "ids", "boxes", "scores"):
        np.testing.assert_array_equal(got[key], whole[key])
    assert got["stats"] == whole["stats"]
    with pytest.raises(ValueError, match=r"every frame of the sequence \(71\) has been stepped"):
        runner.step()


@pytest.mark.data
def test_rejected_frame_changes_nothing(data: Path) -> None:
    seq = _seq(data)
    runner = pt.SequenceRunner(seq / "det" / "frcnn.txt", seq / "seqinfo.ini",
                               pt.TrackerConfig.image_plane())
    runner.step()
    boxes, _ = runner.next_detections()
    before = runner.results()
    with pytest.raises(ValueError, match=rf"embeddings must have shape \(N, D\) with N = "
                                         rf"{len(boxes)} boxes, got \({len(boxes) + 1}, 8\)"):
        runner.step(embeddings=np.ones((len(boxes) + 1, 8)))
    with pytest.raises(ValueError, match=r"affine must have shape \(2, 3\) or \(3, 3\)"):
        runner.step(camera_motion=np.eye(2))
    assert runner.frames_done == 1
    after = runner.results()
    np.testing.assert_array_equal(after["ids"], before["ids"])
    runner.step(embeddings=np.ones((len(boxes), 8)))
    assert runner.frames_done == 2


@pytest.mark.data
def test_bad_detection_file_names_file_and_line(data: Path, tmp_path: Path) -> None:
    seq = _seq(data)
    det = tmp_path / "det.txt"
    det.write_text("1,-1,10,10,0,20,0.9,-1,-1,-1\n")
    with pytest.raises(ValueError, match=rf"{det}:1: box width and height must be > 0"):
        pt.SequenceRunner(det, seq / "seqinfo.ini", pt.TrackerConfig.image_plane())


# ---- ltwh_to_xyxy and report_mask: the two pieces a Python frame loop needs -------------------


def test_ltwh_to_xyxy_adds_width_and_height() -> None:
    rng = np.random.default_rng(4)
    ltwh = np.column_stack([rng.uniform(-50, 1900, (9, 2)), rng.uniform(1, 300, (9, 2))])
    xyxy = pt.ltwh_to_xyxy(ltwh)
    # the oracle: x2 = left + width, y2 = top + height, element by element
    expected = np.array([[l, t, l + w, t + h] for l, t, w, h in ltwh.tolist()])
    np.testing.assert_array_equal(xyxy, expected)
    assert xyxy.dtype == np.float64 and xyxy.shape == (9, 4)
    np.testing.assert_array_equal(pt.ltwh_to_xyxy(ltwh.tolist()), expected)  # lists too
    assert pt.ltwh_to_xyxy(np.empty((0, 4))).shape == (0, 4)
    assert pt.ltwh_to_xyxy(np.empty(0)).shape == (0, 4)


@pytest.mark.parametrize("shape", [(3, 5), (4,), (2, 4, 1)])
def test_ltwh_to_xyxy_names_a_wrong_shape(shape: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match=r"^ltwh must have shape \(N, 4\) left, top, width, "
                                         r"height, got \("):
        pt.ltwh_to_xyxy(np.zeros(shape))


@pytest.mark.data
@pytest.mark.parametrize("method", ["jipda", "gnn"])
def test_a_python_loop_with_report_mask_writes_the_rows_of_track_sequence(
    data: Path, method: str
) -> None:
    seq = _seq(data)
    det, info = seq / "det" / "frcnn.txt", seq / "seqinfo.ini"
    config = pt.config_for_sequence(pt.preset_config("image"), info)
    config.method = method
    whole = pt.track_sequence(det, info, config)
    seqinfo = pt.read_seqinfo(info)
    tracker = pt.Tracker(config)
    linker = pt.IdLinker(config)
    frames, ids, boxes = [], [], []
    masks = []
    for frame, rows in pt.iter_frames(pt.read_detections(det), seqinfo["seq_length"]):
        result = tracker.step(pt.ltwh_to_xyxy(rows["boxes"]), rows["scores"],
                              timestamp=(frame - 1) / seqinfo["frame_rate"])
        keep = pt.report_mask(result, config)
        # the rule of ReportConfig, restated here as the oracle
        rule = result.confirmed & (result.misses <= config.report.max_misses)
        if method == "jipda":
            rule &= result.existence >= config.report.min_existence
        np.testing.assert_array_equal(keep, rule)
        masks.append(keep)
        frames += [frame] * int(keep.sum())
        ids += linker.ids(result)[keep].tolist()
        boxes.append(result.boxes[keep])
    assert any(m.any() for m in masks) and any((~m).any() for m in masks)  # both outcomes seen
    xyxy = np.vstack(boxes)
    np.testing.assert_array_equal(frames, whole["frame"])
    np.testing.assert_array_equal(ids, whole["ids"])
    np.testing.assert_allclose(np.column_stack([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]]),
                               whole["boxes"], rtol=0, atol=1e-9)
