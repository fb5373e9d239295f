"""MOTChallenge I/O through the binding (pedtrack_cpp._core) and pedtrack_cpp.mot."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp
from pedtrack_cpp import mot


def write(path: Path, text: str) -> Path:
    path.write_bytes(text.encode())
    return path


# ---- reading detections -----------------------------------------------------------------------


def test_read_detections_returns_sorted_numpy_columns(tmp_path: Path) -> None:
    path = write(
        tmp_path / "det.txt",
        "2,-1,10,20,30,40,0.5,1,2,3\n"
        "1,-1,1.5,2.5,3.5,4.5,0.9,-1,-1,-1\n"
        "2,-1,11,21,31,41,-2,4,5,6\n",
    )
    d = pedtrack_cpp.read_detections(path)
    assert sorted(d) == ["boxes", "frame", "line", "scores", "world"]
    assert d["frame"].dtype == np.int64 and d["line"].dtype == np.int64
    assert d["boxes"].dtype == np.float64 and d["boxes"].shape == (3, 4)
    np.testing.assert_array_equal(d["frame"], [1, 2, 2])
    np.testing.assert_array_equal(d["line"], [2, 1, 3])
    np.testing.assert_array_equal(
        d["boxes"], [[1.5, 2.5, 3.5, 4.5], [10, 20, 30, 40], [11, 21, 31, 41]]
    )
    np.testing.assert_array_equal(d["scores"], [0.9, 0.5, -2.0])
    np.testing.assert_array_equal(d["world"], [[-1, -1, -1], [1, 2, 3], [4, 5, 6]])


def test_seven_field_detections_have_no_world_columns(tmp_path: Path) -> None:
    path = write(tmp_path / "det.txt", "frame,id,l,t,w,h,s\r\n1, -1, 0, 0, 5, 6, 1\r\n\r\n")
    d = pedtrack_cpp.read_detections(str(path))
    assert d["world"].shape == (1, 0)
    np.testing.assert_array_equal(d["line"], [2])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("1,-1,0,0,1,1,1\n" * 11 + "2,-1,0,0,abc,1,1\n",
         "12: field 5 (width) must be a finite number >= 0, got 'abc'"),
        ("1,-1,0,0,1,1\n", "1: expected 7 or 10 fields, got 6"),
        ("1,-1,0,0,1,1,1\n1,-1,0,0,1,1,1,1,1,1\n", "2: expected 7 fields as on line 1, got 10"),
        ("1,-1,0,0,1,-1,1\n", "1: field 6 (height) must be a finite number >= 0, got '-1'"),
        ("1,-1,0,0,1,1,nan\n", "1: field 7 (score) must be a finite number, got 'nan'"),
        ("1,-1,-inf,0,1,1,1\n", "1: field 3 (left) must be a finite number, got '-inf'"),
        ("0,-1,0,0,1,1,1\n", "1: field 1 (frame) must be an integer >= 1, got '0'"),
        ("2.5,-1,0,0,1,1,1\n", "1: field 1 (frame) must be an integer >= 1, got '2.5'"),
        ("1,x,0,0,1,1,1\n", "1: field 2 (id) must be an integer, got 'x'"),
    ],
)
def test_malformed_detections_raise_value_error_naming_line_field_and_value(
    tmp_path: Path, text: str, message: str
) -> None:
    path = write(tmp_path / "det.txt", text)
    with pytest.raises(ValueError) as info:
        pedtrack_cpp.read_detections(path)
    assert str(info.value) == f"{path}:{message}"


def test_unopenable_file_raises_os_error_naming_the_path(tmp_path: Path) -> None:
    missing = tmp_path / "missing.txt"
    with pytest.raises(OSError, match=r"^cannot open '.*missing\.txt' for reading$"):
        pedtrack_cpp.read_detections(missing)
    with pytest.raises(OSError, match="is a directory"):
        pedtrack_cpp.read_ground_truth(tmp_path)


@pytest.mark.data
def test_read_detections_agrees_with_numpy_loadtxt(data: Path) -> None:
    for seq in ("TUD-Campus", "PETS09-S2L1", "Venice-2"):
        path = data / "MOT15/train" / seq / "det/det.txt"
        oracle = np.loadtxt(path, delimiter=",", ndmin=2)
        order = np.argsort(oracle[:, 0], kind="stable")
        d = pedtrack_cpp.read_detections(path)
        np.testing.assert_array_equal(d["frame"], oracle[order, 0])
        np.testing.assert_array_equal(d["boxes"], oracle[order, 2:6])
        np.testing.assert_array_equal(d["scores"], oracle[order, 6])
        np.testing.assert_array_equal(d["world"], oracle[order, 7:10])
        np.testing.assert_array_equal(d["line"], order + 1)


# ---- ground truth and seqinfo -----------------------------------------------------------------


def test_read_ground_truth_both_layouts(tmp_path: Path) -> None:
    mot15 = pedtrack_cpp.read_ground_truth(write(tmp_path / "a.txt", "1,3,1,2,3,4,0,5,6,-1\n"))
    np.testing.assert_array_equal(mot15["class"], [-1])
    np.testing.assert_array_equal(mot15["visibility"], [-1.0])
    np.testing.assert_array_equal(mot15["world"], [[5, 6, -1]])
    np.testing.assert_array_equal(mot15["consider"], [0])
    mot17 = pedtrack_cpp.read_ground_truth(write(tmp_path / "b.txt", "1,3,1,2,3,4,1,7,0.5\n"))
    np.testing.assert_array_equal(mot17["class"], [7])
    np.testing.assert_array_equal(mot17["visibility"], [0.5])
    assert mot17["world"].shape == (1, 0)
    bad = write(tmp_path / "c.txt", "1,3,1,2,3,4,1,7,2\n")
    with pytest.raises(ValueError) as info:
        pedtrack_cpp.read_ground_truth(bad)
    assert str(info.value) == f"{bad}:1: field 9 (visibility) must be a number in [0, 1], got '2'"


@pytest.mark.data
def test_mot17_ground_truth_agrees_with_numpy_loadtxt(data: Path) -> None:
    path = data / "MOT17/train/MOT17-09/gt/gt.txt"
    oracle = np.loadtxt(path, delimiter=",", ndmin=2)
    order = np.argsort(oracle[:, 0], kind="stable")
    g = pedtrack_cpp.read_ground_truth(path)
    np.testing.assert_array_equal(g["id"], oracle[order, 1])
    np.testing.assert_array_equal(g["consider"], oracle[order, 6])
    np.testing.assert_array_equal(g["class"], oracle[order, 7])
    np.testing.assert_array_equal(g["visibility"], oracle[order, 8])


SEQINFO = (
    "[Sequence]\nname=Seq\nimDir=img1\nframeRate=14\nseqLength=5\nimWidth=640\nimHeight=480\n"
    "imExt=.jpg\n"
)


def test_read_seqinfo(tmp_path: Path) -> None:
    info = pedtrack_cpp.read_seqinfo(write(tmp_path / "seqinfo.ini", SEQINFO))
    assert info == {
        "name": "Seq", "im_dir": "img1", "frame_rate": 14.0, "seq_length": 5,
        "im_width": 640, "im_height": 480, "im_ext": ".jpg",
    }  # fmt: skip


def test_malformed_seqinfo_names_the_key(tmp_path: Path) -> None:
    path = write(tmp_path / "seqinfo.ini", SEQINFO.replace("imHeight=480\n", ""))
    with pytest.raises(ValueError) as info:
        pedtrack_cpp.read_seqinfo(path)
    assert str(info.value) == f"{path}:1: [Sequence] has no key 'imHeight'"
    path = write(tmp_path / "seqinfo.ini", SEQINFO.replace("frameRate=14", "frameRate=fast"))
    with pytest.raises(ValueError) as info:
        pedtrack_cpp.read_seqinfo(path)
    assert str(info.value) == f"{path}:4: key 'frameRate' must be a finite number > 0, got 'fast'"


# ---- writing results ----------------------------------------------------------------------------


def test_results_round_trip_exactly(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    n = 200
    frame = np.sort(rng.integers(1, 40, n))
    ids = np.arange(1, n + 1)
    boxes = np.column_stack([rng.normal(0, 500, (n, 2)), rng.uniform(0, 300, (n, 2))])
    scores = rng.uniform(-1, 1, n)
    path = tmp_path / "seq.txt"
    pedtrack_cpp.write_results(path, frame, ids, boxes, scores)
    back = pedtrack_cpp.read_results(path, 40)
    np.testing.assert_array_equal(back["frame"], frame)
    np.testing.assert_array_equal(back["id"], ids)
    np.testing.assert_array_equal(back["boxes"], boxes)
    np.testing.assert_array_equal(back["scores"], scores)
    # TrackEval-style reading (numpy) sees the same numbers and the three trailing -1 fields.
    oracle = np.loadtxt(path, delimiter=",", ndmin=2)
    assert oracle.shape == (n, 10)
    np.testing.assert_array_equal(oracle[:, 2:6], boxes)
    np.testing.assert_array_equal(oracle[:, 7:], -1.0)


def test_write_results_checks_inputs_before_touching_the_file(tmp_path: Path) -> None:
    path = write(tmp_path / "seq.txt", "earlier\n")
    boxes = np.ones((2, 4))
    cases = [
        (([1.0, 2.0], [1, 2], boxes, [1, 1]), "frame must be an integer array, got dtype float64"),
        (([1, 2], [1, 2], np.ones((2, 3)), [1, 1]), "boxes must have shape (N, 4), got (2, 3)"),
        (([1, 1], [4, 4], boxes, [1, 1]), "id 4 appears twice in frame 1 (rows 0 and 1)"),
        (([1, 2], [1, 0], boxes, [1, 1]), "ids[1] must be >= 1, got 0"),
        (([1, 2], [1, 2], boxes, [1, np.nan]), "scores[1] must be finite, got nan"),
        (([1, 2], [1, 2], -boxes, [1, 1]), "boxes[0, 2] (width) must be finite and >= 0, got -1"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError) as info:
            pedtrack_cpp.write_results(path, *args)
        assert str(info.value) == message
    assert path.read_text() == "earlier\n"


def test_write_results_into_a_missing_folder_is_an_os_error(tmp_path: Path) -> None:
    with pytest.raises(OSError, match="cannot write"):
        pedtrack_cpp.write_results(tmp_path / "no" / "seq.txt", [1], [1], np.ones((1, 4)), [1.0])


def test_malformed_results(tmp_path: Path) -> None:
    path = write(tmp_path / "seq.txt", "1,1,0,0,1,1,1,-1,-1,-1\n1,1,0,0,1,1,1,-1,-1,-1\n")
    with pytest.raises(ValueError) as info:
        pedtrack_cpp.read_results(path)
    assert str(info.value) == f"{path}:2: id 1 appears twice in frame 1 (first on line 1)"


# ---- frames and folders -------------------------------------------------------------------------


def test_frame_ranges_and_iter_frames_step_empty_frames() -> None:
    frame = np.array([2, 2, 4])
    np.testing.assert_array_equal(
        pedtrack_cpp.frame_ranges(frame, 5), [[0, 0], [0, 2], [2, 2], [2, 3], [3, 3]]
    )
    table = {
        "frame": frame, "boxes": np.arange(12.0).reshape(3, 4), "scores": np.array([1.0, 2.0, 3.0])
    }
    steps = list(mot.iter_frames(table, 5))
    assert [f for f, _ in steps] == [1, 2, 3, 4, 5]
    for f, rows in steps:  # oracle: a boolean mask per frame
        mask = frame == f
        np.testing.assert_array_equal(rows["boxes"], table["boxes"][mask])
        np.testing.assert_array_equal(rows["scores"], table["scores"][mask])
        np.testing.assert_array_equal(rows["frame"], frame[mask])
    assert [f for f, _ in mot.iter_frames(table)] == [1, 2, 3, 4]
    with pytest.raises(ValueError, match=r"^num_frames must be >= the last frame 4, got 3$"):
        list(mot.iter_frames(table, 3))
    with pytest.raises(ValueError, match="sorted ascending"):
        pedtrack_cpp.frame_ranges([3, 1])


def test_find_sequences_and_paths(tmp_path: Path) -> None:
    (tmp_path / "A" / "det").mkdir(parents=True)
    (tmp_path / "B").mkdir()
    write(tmp_path / "B" / "seqinfo.ini", SEQINFO)
    (tmp_path / "not-a-sequence").mkdir()
    write(tmp_path / "file.txt", "")
    assert mot.find_sequences(tmp_path) == ["A", "B"]
    assert mot.detections_path(tmp_path, "A", "frcnn") == tmp_path / "A" / "det" / "frcnn.txt"
    assert mot.ground_truth_path(tmp_path, "A") == tmp_path / "A" / "gt" / "gt.txt"
    assert mot.seqinfo_path(tmp_path, "B") == tmp_path / "B" / "seqinfo.ini"
    with pytest.raises(NotADirectoryError):
        mot.find_sequences(tmp_path / "file.txt")
    run = tmp_path / "res" / "run1"
    out = mot.write_sequence_results(run, "A", [1], [1], [[1, 2, 3, 4]], [0.5])
    assert out == mot.results_path(run, "A")
    assert out.read_text() == "1,1,1,2,3,4,0.5,-1,-1,-1\n"


@pytest.mark.data
def test_find_sequences_in_the_mot15_train_split(data: Path) -> None:
    names = mot.find_sequences(data / "MOT15/train")
    assert len(names) == 11 and "TUD-Campus" in names


@pytest.mark.parametrize(
    ("text", "quoted"),
    [('{"frame": 1, "id": -1}\n', '{"frame": 1, "id": -1}'), ("hello\n", "hello"),
     ("\x7fELF\x02\x01\n", "\\x7fELF\\x02\\x01")],
)
def test_a_file_that_is_neither_header_nor_rows_is_an_error(
    tmp_path: Path, text: str, quoted: str
) -> None:
    path = tmp_path / "det.txt"
    path.write_text(text)
    message = f"{path}:1: line 1 is not a header and not a detection row: '{quoted}'"
    with pytest.raises(ValueError) as err:
        pedtrack_cpp.read_detections(path)
    assert str(err.value) == message
    assert len(pedtrack_cpp.read_detections(_write(tmp_path, "frame,id,l,t,w,h,s\n"))["frame"]) == 0


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "header.txt"
    path.write_text(text)
    return path


def test_a_1_mb_field_is_quoted_in_64_characters(tmp_path: Path) -> None:
    path = tmp_path / "det.txt"
    path.write_text("1,-1,5,6,7,8," + "x" * 1_000_000 + "\n")
    with pytest.raises(ValueError) as err:
        pedtrack_cpp.read_detections(path)
    assert str(err.value) == (
        f"{path}:1: field 7 (score) must be a finite number, got '{'x' * 64}... (999936 more)'"
    )
