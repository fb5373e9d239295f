"""pedtrack_cpp.integrations: SupervisionTracker (sv.ByteTrack's contract, with the real
supervision package) and ArrayTracker (BoxMOT's array convention) give the tracks of
``pedtrack track``: row for row where the report keeps only tracks a detection updated
(report.max_misses = 0), and within 1 HOTA at the defaults on three MOT15 frcnn sequences."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import cli
from pedtrack_cpp.evaluation import evaluate
from pedtrack_cpp.integrations import ArrayTracker, SupervisionTracker, tracking_config

sv = pytest.importorskip("supervision", reason="pip install 'pedtrack-cpp[supervision]'")

SEQUENCES = ("TUD-Campus", "TUD-Stadtmitte", "KITTI-17")


def _seq(data: Path, name: str = "TUD-Campus") -> Path:
    return data / "MOT15" / "train" / name


def _frames(seq: Path):
    """(frame, xyxy (n, 4), scores (n,)) of det/frcnn.txt, every frame of the sequence."""
    info = pt.read_seqinfo(seq / "seqinfo.ini")
    for frame, rows in pt.iter_frames(pt.read_detections(seq / "det" / "frcnn.txt"),
                                      info["seq_length"]):
        yield frame, pt.ltwh_to_xyxy(rows["boxes"]), rows["scores"]


def _size(seq: Path) -> tuple[float, tuple[int, int]]:
    info = pt.read_seqinfo(seq / "seqinfo.ini")
    return info["frame_rate"], (info["im_width"], info["im_height"])


def _run_array(seq: Path, tracker: ArrayTracker, classes=None):
    """Every frame through the ArrayTracker: rows (frame, *the (M, 8) output) and the inputs."""
    out, inputs = [], {}
    for frame, xyxy, scores in _frames(seq):
        cls = np.zeros(len(scores)) if classes is None else classes(xyxy)
        dets = np.column_stack([xyxy, scores, cls])
        inputs[frame] = dets
        tracks = tracker.update(dets)
        out.append(np.column_stack([np.full(len(tracks), frame), tracks]))
    return np.vstack(out), inputs


def _run_supervision(seq: Path, tracker: SupervisionTracker):
    rows, inputs = [], {}
    for frame, xyxy, scores in _frames(seq):
        detections = sv.Detections(
            xyxy=xyxy, confidence=scores, class_id=np.arange(len(scores)) % 3,
            data={"row": np.arange(len(scores)), "name": np.array([f"r{i}" for i in
                                                                   range(len(scores))])})
        inputs[frame] = detections
        rows.append((frame, tracker.update_with_detections(detections)))
    return rows, inputs


def _ltwh(xyxy: np.ndarray) -> np.ndarray:
    return np.column_stack([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]])


def _reference(seq: Path, config: pt.TrackerConfig) -> dict:
    """pedtrack track's rows: the sequence runner with seqinfo.ini's area and frame interval."""
    return pt.track_sequence(seq / "det" / "frcnn.txt", seq / "seqinfo.ini", config)


def _detection_updated_config() -> pt.TrackerConfig:
    config = pt.preset_config("image")
    config.report.max_misses = 0  # every reported row is a track a detection updated
    return config


# ---- configuration ---------------------------------------------------------------------------


@pytest.mark.data
def test_frame_rate_and_image_size_set_what_seqinfo_sets(data: Path) -> None:
    seq = _seq(data, "KITTI-17")
    frame_rate, size = _size(seq)
    ours = tracking_config(frame_rate, size)
    theirs = pt.config_for_sequence(pt.preset_config("image"), seq / "seqinfo.ini")
    for key in pt.config_keys():
        assert ours.get(key) == theirs.get(key), key
    assert SupervisionTracker(frame_rate, size).config.get("default_dt") == 1 / frame_rate


def test_the_given_config_is_copied_and_kept() -> None:
    config = pt.preset_config("mot15-frcnn")
    config.jipda.p_detect = 0.8
    tracker = ArrayTracker(25.0, (640, 480), config)
    config.jipda.p_detect = 0.5  # changing it afterwards changes nothing
    assert tracker.config.jipda.p_detect == 0.8
    assert tracker.config.surveillance_area == 640 * 480
    assert tracker.config.detection.score_threshold == 0.9  # the preset's own value


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"frame_rate": 0}, r"^frame_rate must be a positive finite number, got 0$"),
        ({"frame_rate": float("nan")}, r"^frame_rate must be a positive finite number"),
        ({"image_size": (640,)}, r"^image_size must be \(width, height\) in pixels"),
        ({"image_size": (640, 0)}, r"^image_size must be \(width, height\) in pixels"),
        ({"image_size": (640.5, 480)}, r"^image_size must be \(width, height\) in pixels"),
    ],
)
def test_bad_construction_arguments_are_named(kwargs: dict, message: str) -> None:
    for cls in (ArrayTracker, SupervisionTracker):
        with pytest.raises(ValueError, match=message):
            cls(**kwargs)
    with pytest.raises(ValueError, match=r"^boxes must be 'detection' or 'track', got 'xyxy'$"):
        SupervisionTracker(boxes="xyxy")
    with pytest.raises(TypeError, match=r"^config must be a pedtrack_cpp\.TrackerConfig"):
        ArrayTracker(config={"jipda.p_detect": 0.8})


def test_array_tracker_takes_the_image_size_from_the_first_image() -> None:
    tracker = ArrayTracker(frame_rate=10)
    assert tracker.config.surveillance_area == 1920 * 1080  # the preset's until an image comes
    tracker.update(np.empty((0, 6)), img=np.zeros((480, 640, 3), np.uint8))
    assert tracker.config.surveillance_area == 640 * 480
    assert tracker.config.default_dt == 0.1


# ---- row for row against pedtrack track ------------------------------------------------------


@pytest.mark.data
@pytest.mark.parametrize("method", ["jipda", "gnn"])
def test_array_tracker_writes_the_rows_of_pedtrack_track(data: Path, method: str) -> None:
    seq = _seq(data)
    config = _detection_updated_config()
    config.method = method
    frame_rate, size = _size(seq)
    rows, inputs = _run_array(seq, ArrayTracker(frame_rate, size, config))
    whole = _reference(seq, pt.config_for_sequence(config, seq / "seqinfo.ini"))
    assert len(rows) == len(whole["frame"]) > 100
    np.testing.assert_array_equal(rows[:, 0], whole["frame"])
    np.testing.assert_array_equal(rows[:, 5], whole["ids"])
    np.testing.assert_allclose(_ltwh(rows[:, 1:5]), whole["boxes"], rtol=0, atol=1e-9)
    # conf and cls are those of the input row det_ind
    for frame, _, _, _, _, _, conf, cls, det in rows:
        dets = inputs[int(frame)]
        assert det == int(det) and 0 <= det < len(dets)
        assert conf == dets[int(det), 4] and cls == dets[int(det), 5]


@pytest.mark.data
def test_supervision_tracker_returns_the_tracked_input_rows(data: Path) -> None:
    seq = _seq(data)
    config = _detection_updated_config()
    frame_rate, size = _size(seq)
    by_detection, inputs = _run_supervision(seq, SupervisionTracker(frame_rate, size, config,
                                                                    boxes="detection"))
    by_track, _ = _run_supervision(seq, SupervisionTracker(frame_rate, size, config))
    whole = _reference(seq, pt.config_for_sequence(config, seq / "seqinfo.ini"))
    # boxes="track": a row per reported track, as pedtrack track writes them
    frames = np.concatenate([np.full(len(d), f) for f, d in by_track])
    np.testing.assert_array_equal(frames, whole["frame"])
    np.testing.assert_array_equal(np.concatenate([d.tracker_id for _, d in by_track]),
                                  whole["ids"])
    np.testing.assert_allclose(_ltwh(np.vstack([d.xyxy for _, d in by_track])),
                               whole["boxes"], rtol=0, atol=1e-9)
    np.testing.assert_array_equal(np.concatenate([d.data["existence"] for _, d in by_track]),
                                  whole["scores"])
    # boxes="detection": a row per detection; JIPDA may name one detection for two tracks,
    # which then goes to the track with the higher existence (the file's score)
    detection = np.concatenate([d.data["row"] for _, d in by_track])
    keep = np.ones(len(detection), bool)
    for frame in np.unique(whole["frame"]):
        rows = np.flatnonzero(whole["frame"] == frame)
        for det in np.unique(detection[rows]):
            shared = rows[detection[rows] == det]
            keep[shared] = False
            keep[shared[np.argmax(whole["scores"][shared])]] = True
    assert 0 < np.count_nonzero(~keep) < 10  # it happens, rarely
    np.testing.assert_array_equal(np.concatenate([d.tracker_id for _, d in by_detection]),
                                  whole["ids"][keep])
    for (frame, tracked), (_, boxed) in zip(by_detection, by_track):
        source = inputs[frame]
        row = tracked.data["row"]
        assert len(set(row.tolist())) == len(row)  # each detection once
        assert tracked.tracker_id.dtype.kind == "i"
        assert set(row.tolist()) == set(boxed.data["row"].tolist())
        # the input's rows, carried whole: boxes, confidence, class, data
        np.testing.assert_array_equal(tracked.xyxy, source.xyxy[row])
        np.testing.assert_array_equal(tracked.confidence, source.confidence[row])
        np.testing.assert_array_equal(tracked.class_id, source.class_id[row])
        np.testing.assert_array_equal(tracked.data["name"], source.data["name"][row])
        np.testing.assert_array_equal(boxed.confidence, source.confidence[boxed.data["row"]])
        assert np.all((tracked.data["existence"] >= 0.5) & (tracked.data["existence"] <= 1))


def test_supervision_tracker_carries_masks_and_takes_no_confidence() -> None:
    tracker = SupervisionTracker(frame_rate=10, image_size=(200, 100))
    masks = np.zeros((2, 100, 200), bool)
    masks[0, 10:40, 10:30] = masks[1, 50:90, 120:150] = True
    boxes = np.array([[10.0, 10, 30, 40], [120, 50, 150, 90]])
    seen = []
    for k in range(8):
        moved = boxes + [2.0 * k, 0, 2.0 * k, 0]
        tracked = tracker.update_with_detections(sv.Detections(xyxy=moved, mask=masks))
        seen.append(tracked)
        if len(tracked):
            np.testing.assert_array_equal(tracked.mask, masks[:len(tracked)])
    assert len(seen[-1]) == 2 and sorted(seen[-1].tracker_id.tolist()) == [1, 2]
    empty = tracker.update_with_detections(sv.Detections.empty())
    assert len(empty) == 0 and empty.tracker_id.shape == (0,)


# ---- classes ---------------------------------------------------------------------------------


@pytest.mark.data
def test_per_class_is_one_independent_tracker_per_class(data: Path) -> None:
    seq = _seq(data)
    frame_rate, size = _size(seq)

    def halves(xyxy: np.ndarray) -> np.ndarray:  # class 0 left of x = 320, 1 right of it
        return (xyxy[:, 0] + xyxy[:, 2] > 640).astype(float)

    rows, inputs = _run_array(seq, ArrayTracker(frame_rate, size, per_class=True), halves)
    assert set(rows[:, 7].tolist()) == {0.0, 1.0}
    for cls in (0, 1):  # the oracle: a plain ArrayTracker fed only that class's rows, from
        alone = ArrayTracker(frame_rate, size)  # the first frame with that class on
        ids = {}
        mine = rows[rows[:, 7] == cls]
        first = min(f for f, dets in inputs.items() if (dets[:, 5] == cls).any())
        for frame, dets in inputs.items():
            if frame < first:
                continue
            index = np.flatnonzero(dets[:, 5] == cls)
            tracks = alone.update(dets[index], timestamp=(frame - 1) / frame_rate)
            got = mine[mine[:, 0] == frame]
            np.testing.assert_array_equal(got[:, 1:5], tracks[:, :4])
            np.testing.assert_array_equal(got[:, 8], index[tracks[:, 7].astype(int)])
            for global_id, local_id in zip(got[:, 5], tracks[:, 4]):
                assert ids.setdefault(local_id, global_id) == global_id  # one id per track
        assert len(set(ids.values())) == len(ids)
    ids_by_class = [set(rows[rows[:, 7] == c, 5].tolist()) for c in (0, 1)]
    assert not ids_by_class[0] & ids_by_class[1]  # unique across classes


def test_class_agnostic_tracking_carries_each_detections_class() -> None:
    tracker = ArrayTracker(frame_rate=10, image_size=(400, 300))
    for k in range(8):
        cls = 7 if k % 2 else 3  # the same object, its class flickering
        tracks = tracker.update(np.array([[50.0 + 3 * k, 60, 90 + 3 * k, 160, 0.9, cls]]))
    assert tracks.shape == (1, 8) and tracks[0, 4] == 1 and tracks[0, 6] == 7
    assert tracks[0, 7] == 0 and tracks[0, 5] == 0.9


def test_bad_arrays_are_named() -> None:
    tracker = ArrayTracker(frame_rate=10, image_size=(400, 300))
    with pytest.raises(ValueError, match=r"^dets must have shape \(N, 6\) x1, y1, x2, y2, conf, "
                                         r"cls, got \(2, 5\)$"):
        tracker.update(np.zeros((2, 5)))
    with pytest.raises(ValueError, match=r"^dets\[:, 5\] \(cls\) must be integers, got 0\.5 in "
                                         r"row 1$"):
        tracker.update(np.array([[1.0, 1, 20, 40, 0.9, 0], [1, 1, 20, 40, 0.9, 0.5]]))
    with pytest.raises(ValueError, match="boxes"):  # the engine's own check names the row
        tracker.update(np.array([[1.0, 1, 20, np.nan, 0.9, 0]]))
    with pytest.raises(TypeError, match=r"expects a supervision\.Detections, got ndarray"):
        SupervisionTracker().update_with_detections(np.zeros((1, 4)))
    tracker.update(np.empty((0, 6)), timestamp=2.0)
    with pytest.raises(ValueError, match=r"^timestamp must be finite and non-decreasing, got "
                                         r"1\.0 after 2\.0$"):
        tracker.update(np.empty((0, 6)), timestamp=1.0)


def test_reset_starts_again_with_id_1() -> None:
    tracker = ArrayTracker(frame_rate=10, image_size=(400, 300))
    dets = [np.array([[50.0 + 3 * k, 60, 90 + 3 * k, 160, 0.9, 0]]) for k in range(6)]
    first = [tracker.update(d) for d in dets]
    tracker.reset()
    again = [tracker.update(d) for d in dets]
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    assert first[-1][0, 4] == 1


# ---- the tracks of pedtrack track at its defaults, by HOTA -----------------------------------


@pytest.mark.data
def test_drop_ins_are_close_to_pedtrack_track_by_hota(data: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    train = data / "MOT15" / "train"
    folders = {name: tmp_path / name for name in ("track", "array", "supervision")}
    for folder in folders.values():
        folder.mkdir()
    for name in SEQUENCES:
        seq = train / name
        assert cli.main(["track", str(seq), "--det", "frcnn.txt",
                         "--out", str(folders["track"])]) == 0
        frame_rate, size = _size(seq)
        rows, _ = _run_array(seq, ArrayTracker(frame_rate, size))
        pt.write_results(folders["array"] / f"{name}.txt", rows[:, 0].astype(int),
                         rows[:, 5].astype(int),
                         _ltwh(rows[:, 1:5]), rows[:, 6])
        tracked, _ = _run_supervision(seq, SupervisionTracker(frame_rate, size))
        pt.write_results(folders["supervision"] / f"{name}.txt",
                         np.concatenate([np.full(len(d), f) for f, d in tracked]),
                         np.concatenate([d.tracker_id for _, d in tracked]),
                         _ltwh(np.vstack([d.xyxy for _, d in tracked])),
                         np.concatenate([d.confidence for _, d in tracked]))
    capsys.readouterr()
    reports = {k: evaluate(train, v, sequences=list(SEQUENCES)) for k, v in folders.items()}
    print({k: {s: round(r[s]["HOTA"], 2) for s in r} for k, r in reports.items()})
    # The drop-ins leave out coasting rows (no detection stands for them); combined that costs
    # under 1 HOTA, on one sequence up to 1.5 (TUD-Campus 53.66 against 54.97: a re-linked
    # track's coasting rows are in pedtrack track's file only).
    for name in (*SEQUENCES, "COMBINED"):
        reference = reports["track"][name]["HOTA"]
        assert reference > 20, (name, reference)
        bound = 1.0 if name == "COMBINED" else 1.5
        for dropin in ("array", "supervision"):
            assert abs(reports[dropin][name]["HOTA"] - reference) <= bound, (dropin, name, reports)
