"""Camera-motion files (pedtrack/io/camera_motion_file.hpp): ``read_camera_motion`` and
``write_camera_motion``, the file ``camera.track_sequence_with_images(camera_motion_out=...)``
writes, and its replay without the frames, by ``SequenceRunner`` and by
``pedtrack-mot --camera-motion FILE``, to the same bytes as the run that estimated it."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pedtrack_cpp as pt

SEQUENCE = "ADL-Rundle-6"
DETECTIONS = "frcnn.txt"
FRAMES = 60
HEADER = "frame,a11,a12,tx,a21,a22,ty"


def _exe() -> str | None:
    env = os.environ.get("PEDTRACK_MOT_EXE")
    return env if env and Path(env).is_file() else shutil.which("pedtrack-mot")


def _write(path: Path, result: dict[str, Any]) -> Path:
    pt.write_results(path, result["frame"], result["ids"], result["boxes"], result["scores"])
    return path


def _motions(frames: int) -> np.ndarray:
    affines = np.full((frames, 2, 3), np.nan)
    affines[1] = [[0.1, -0.0, 1.0 / 3.0], [2e-310, 0.7, -12345.678901234567]]
    affines[3] = [[np.nextafter(1.0, 2.0), 1e-17, -1e300], [-1e-17, 0.999999999999, 4.0]]
    return affines


# ---- The bound reader and writer ------------------------------------------------------------


def test_write_then_read_gives_back_the_same_doubles(tmp_path: Path) -> None:
    affines = _motions(5)
    path = tmp_path / "s.cmc.txt"
    pt.write_camera_motion(path, affines)
    lines = path.read_text().splitlines()
    assert lines[0] == HEADER
    assert [line.split(",")[0] for line in lines[1:]] == ["2", "4"]
    back = pt.read_camera_motion(path, 5)
    assert back.shape == (5, 2, 3) and back.dtype == np.float64
    assert np.isnan(back[[0, 2, 4]]).all()
    # Bit for bit (so -0 stays -0).
    assert back[[1, 3]].tobytes() == affines[[1, 3]].tobytes()
    pt.write_camera_motion(tmp_path / "again.txt", back)
    assert (tmp_path / "again.txt").read_bytes() == path.read_bytes()


def test_ok_chooses_the_rows_written(tmp_path: Path) -> None:
    affines = np.tile(np.eye(2, 3), (4, 1, 1))
    path = tmp_path / "ok.txt"
    pt.write_camera_motion(path, affines, ok=np.array([False, True, False, True]))
    assert path.read_text() == f"{HEADER}\n2,1,0,0,0,1,0\n4,1,0,0,0,1,0\n"
    with pytest.raises(ValueError, match=r"^ok must have shape \(4,\) like affines, got length 3$"):
        pt.write_camera_motion(path, affines, ok=np.ones(3, bool))
    with pytest.raises(ValueError, match=r"^ok must be a boolean array, got dtype float64$"):
        pt.write_camera_motion(path, affines, ok=np.ones(4))
    with pytest.raises(ValueError, match=r"^affines must have shape \(F, 2, 3\), got \(4, 3, 3\)$"):
        pt.write_camera_motion(path, np.zeros((4, 3, 3)))


def test_writer_rejects_bad_rows_and_leaves_the_file(tmp_path: Path) -> None:
    path = tmp_path / "keep.txt"
    pt.write_camera_motion(path, _motions(5))
    before = path.read_bytes()
    with pytest.raises(ValueError, match=r"^frame 1 cannot have a camera motion \(it has no "
                                         r"previous frame\)$"):
        pt.write_camera_motion(path, np.tile(np.eye(2, 3), (3, 1, 1)))
    partly = _motions(5)
    partly[2, 0, 0] = 1.0
    with pytest.raises(ValueError, match=r"^camera motion of frame 3: affine must be finite"):
        pt.write_camera_motion(path, partly)
    singular = _motions(5)
    singular[4] = 0.0
    with pytest.raises(ValueError, match=r"^camera motion of frame 5: affine must be invertible"):
        pt.write_camera_motion(path, singular)
    assert path.read_bytes() == before
    with pytest.raises(OSError):
        pt.write_camera_motion(tmp_path / "no" / "dir.txt", _motions(5))


def test_reader_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.txt"
    path.write_text(f"# estimated\n{HEADER}\n2,1,0,0,0,1,0\n2,1,0,0,0,1,0\n")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}:4: frame 2 appears twice "
                                         r"\(first on line 3\)$"):
        pt.read_camera_motion(path, 3)
    path.write_text("5,1,0,0,0,1,0\n")
    with pytest.raises(ValueError, match=rf"^{re.escape(str(path))}:1: field 1 \(frame\) must be "
                                         r"an integer in \[2, 4\], got '5'$"):
        pt.read_camera_motion(path, 4)
    with pytest.raises(OSError, match="cannot open"):
        pt.read_camera_motion(tmp_path / "missing.txt", 4)


# ---- The file of an estimated run, replayed without the frames ------------------------------


@pytest.fixture(scope="module")
def flow_run(data: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The first FRAMES frames of SEQUENCE tracked with flow CMC; its camera-motion file and its
    result file."""
    pytest.importorskip("cv2")
    from pedtrack_cpp import camera

    out = tmp_path_factory.mktemp("cmc")
    seq = data / "MOT15" / "train" / SEQUENCE
    motion_file = out / f"{SEQUENCE}.cmc.txt"
    result = camera.track_sequence_with_images(
        seq, seq / "det" / DETECTIONS, pt.TrackerConfig.image_plane(), cmc=True, method="flow",
        max_frames=FRAMES, camera_motion_out=motion_file,
    )
    return {"seq": seq, "result": result, "motion_file": motion_file,
            "results_file": _write(out / "python.txt", result)}


@pytest.mark.data
def test_the_file_holds_every_applied_motion(flow_run: dict[str, Any]) -> None:
    lines = flow_run["motion_file"].read_text().splitlines()
    assert lines[0] == HEADER
    assert [int(line.split(",")[0]) for line in lines[1:]] == list(range(2, FRAMES + 1))
    back = pt.read_camera_motion(flow_run["motion_file"], FRAMES)
    applied = flow_run["result"]["camera_motion"]["affines"]
    assert np.isnan(back[0]).all()
    assert back[1:].tobytes() == applied[1:].tobytes()


@pytest.mark.data
def test_sequence_runner_replays_the_file_to_the_same_bytes(
    flow_run: dict[str, Any], tmp_path: Path
) -> None:
    seq = flow_run["seq"]
    runner = pt.SequenceRunner(seq / "det" / DETECTIONS, seq / "seqinfo.ini",
                               pt.TrackerConfig.image_plane())
    motion = pt.read_camera_motion(flow_run["motion_file"], runner.num_frames)
    for k in range(FRAMES):
        runner.step(camera_motion=None if np.isnan(motion[k]).all() else motion[k])
    replayed = _write(tmp_path / "replayed.txt", runner.results())
    assert replayed.read_bytes() == flow_run["results_file"].read_bytes()


@pytest.mark.data
@pytest.mark.skipif(_exe() is None, reason="pedtrack-mot is not built (needs CLI11)")
def test_executable_replays_the_file_to_the_same_bytes(
    flow_run: dict[str, Any], tmp_path: Path
) -> None:
    # A copy of the sequence cut to FRAMES frames (seqinfo and detections; no images).
    seq = flow_run["seq"]
    short = tmp_path / SEQUENCE
    (short / "det").mkdir(parents=True)
    info = (seq / "seqinfo.ini").read_text()
    (short / "seqinfo.ini").write_text(re.sub(r"seqLength=\d+", f"seqLength={FRAMES}", info))
    rows = (seq / "det" / DETECTIONS).read_text().splitlines(keepends=True)
    (short / "det" / DETECTIONS).write_text(
        "".join(r for r in rows if int(float(r.split(",")[0])) <= FRAMES))
    out = tmp_path / "exe.txt"
    done = subprocess.run(
        [_exe(), short, "--det", DETECTIONS, "--camera-motion", flow_run["motion_file"], "-o", out],
        capture_output=True, text=True, check=False,
    )
    assert done.returncode == 0, done.stderr
    assert f", {FRAMES} frames," in done.stdout
    assert out.read_bytes() == flow_run["results_file"].read_bytes()


@pytest.mark.skipif(_exe() is None, reason="pedtrack-mot is not built (needs CLI11)")
def test_executable_reports_a_bad_file_in_one_line(tmp_path: Path) -> None:
    seq = tmp_path / "S"
    (seq / "det").mkdir(parents=True)
    (seq / "seqinfo.ini").write_text("[Sequence]\nname=S\nimDir=img1\nframeRate=10\nseqLength=2\n"
                                     "imWidth=100\nimHeight=100\nimExt=.jpg\n")
    (seq / "det" / "det.txt").write_text("1,-1,10,10,20,40,1\n2,-1,12,10,20,40,1\n")
    bad = tmp_path / "bad.cmc.txt"
    bad.write_text(f"{HEADER}\n# frame 3 is beyond the sequence\n3,1,0,0,0,1,0\n")
    out = tmp_path / "out.txt"
    done = subprocess.run([_exe(), seq, "--camera-motion", bad, "-o", out],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 2
    assert done.stderr.splitlines() == [
        f"pedtrack-mot: error: {bad}:3: field 1 (frame) must be an integer in [2, 2], got '3'"
    ]
    assert not out.exists()
    missing = subprocess.run([_exe(), seq, "--camera-motion", tmp_path / "none.txt", "-o", out],
                             capture_output=True, text=True, check=False)
    assert missing.returncode == 2
    assert missing.stderr.splitlines() == [
        f"pedtrack-mot: error: cannot open '{tmp_path / 'none.txt'}' for reading"
    ]
