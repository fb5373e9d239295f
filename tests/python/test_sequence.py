"""pedtrack_cpp.SequenceRunner (pedtrack/sequence.hpp) through Python: frame by frame it writes
the rows of the whole-sequence run, it takes per-frame camera motion and embeddings, and a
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
