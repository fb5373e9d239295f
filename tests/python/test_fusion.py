"""Many cameras, one ground plane (pedtrack_cpp.fusion, ``pedtrack track --fuse``): on a
PETS09-S2L1 scene with the 7 real calibrations and synthetic detections
(pedtrack_cpp.synthetic_views), the fused world tracks beat the best single view by at least 5
MOTA and 5 IDF1 at 1 m (every view also tracked alone, without error); the per-camera files
carry the same ids as the world file; the cameras are synchronised by time where frame rates
differ (against a brute-force enumeration of the frame times); errors name what is wrong."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest

from pedtrack_cpp import FusedCamera, FusedTracker, preset_config, read_calibration
from pedtrack_cpp.cli import main
from pedtrack_cpp.fusion import _timeline, camera_footprint, find_scenes, read_scene
from pedtrack_cpp.ground_plane import evaluate_ground_plane
from pedtrack_cpp import read_results
from pedtrack_cpp.synthetic_views import make_multiview_scene

FRAMES = 200  # of PETS09-S2L1's 795: a few seconds per run


def _calibration(data: Path) -> Path:
    return data / "calibration" / "PETS09-S2L1" / "calibration.json"


@pytest.fixture(scope="module")
def scene(data: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return make_multiview_scene(tmp_path_factory.mktemp("scenes"), data_dir=data,
                                profile="acf-like", seed=3, frames=FRAMES)


def test_fused_tracks_beat_every_single_view(data: Path, scene: Path, tmp_path: Path,
                                             capsys: pytest.CaptureFixture) -> None:
    cal = _calibration(data)
    out = tmp_path / "fused"
    assert main(["track", str(scene), "--calibration", str(cal), "--fuse", "--out", str(out),
                 "--plot", str(tmp_path / "plots")]) == 0, capsys.readouterr().err
    text = capsys.readouterr().out
    assert "7 cameras" in text and "left out" in text
    assert (tmp_path / "plots" / f"{scene.name}_birds_eye.png").stat().st_size > 10_000
    fused = evaluate_ground_plane(scene.parent, out, [scene.name])[scene.name]
    best = {"MOTA": -np.inf, "IDF1": -np.inf}
    for view in sorted(p.name for p in scene.iterdir() if (p / "seqinfo.ini").is_file()):
        res = tmp_path / "single" / view
        assert main(["track", str(scene / view), "--calibration", str(cal), "--camera", view,
                     "--out", str(res)]) == 0, capsys.readouterr().err
        # scored against the scene's gt of every person, like the fused tracks
        (res / f"{view}.txt").rename(res / f"{scene.name}.txt")
        m = evaluate_ground_plane(scene.parent, res, [scene.name])[scene.name]
        for k in best:
            best[k] = max(best[k], m[k])
    assert fused["MOTA"] >= best["MOTA"] + 5.0, (fused, best)
    assert fused["IDF1"] >= best["IDF1"] + 5.0, (fused, best)
    # the per-camera boxes carry the world file's ids, in frames where the world file has them
    world = read_results(out / f"{scene.name}.txt")
    pairs = set(zip(world["frame"].tolist(), world["id"].tolist()))
    seen = set()
    for view in ("View_001", "View_005"):
        cam = read_results(out / scene.name / f"{view}.txt")
        assert len(cam["frame"]) > 0
        assert set(zip(cam["frame"].tolist(), cam["id"].tolist())) <= pairs
        seen |= set(cam["id"].tolist())
    assert seen <= set(world["id"].tolist())


def test_python_api_steps_per_camera_batches(data: Path) -> None:
    cal = _calibration(data)
    names = ["View_001", "View_005"]
    cams = [FusedCamera(n, read_calibration(cal, n).plane, 768.0, 576.0) for n in names]
    tracker = FusedTracker(preset_config("ground"), cams)
    assert len(tracker.camera_areas) == 2 and min(tracker.camera_areas) > 0
    # one person at (-8, -10) m: boxes from each camera's projection of foot and head
    boxes = {}
    for cam in cams:
        c = cam.plane.camera
        foot = cam.plane.to_image(np.array([[-8.0, -10.0]]))[0]
        head_c = c.R @ np.array([-8.0, -10.0, 1.7]) + c.t
        foot_c = c.R @ np.array([-8.0, -10.0, 0.0]) + c.t
        h = c.K[1, 1] * abs(foot_c[1] / foot_c[2] - head_c[1] / head_c[2])
        boxes[cam.name] = np.array([[foot[0] - 0.2 * h, foot[1] - h, foot[0] + 0.2 * h, foot[1]]])
    for k in range(10):
        res = tracker.step({n: (boxes[n], np.array([50.0])) for n in names}, k / 7.0)
    assert list(res.ids) == [1]
    np.testing.assert_allclose(res.positions[0], [-8.0, -10.0], atol=0.05)
    assert [r.detection[0] for r in res.cameras] == [0, 0]
    with pytest.raises(ValueError, match="no camera named 'View_009'"):
        tracker.step({"View_009": (boxes["View_001"], np.array([1.0]))})
    bad = boxes["View_005"].copy()
    bad[0, 2] = bad[0, 0] - 1.0
    with pytest.raises(ValueError, match=r"camera 'View_005': boxes\[0\]"):
        tracker.step({"View_001": (boxes["View_001"], np.array([1.0])),
                      "View_005": (bad, np.array([1.0]))})


def test_frame_rates_are_synchronised_by_time() -> None:
    infos = {"a": {"frame_rate": 10.0, "seq_length": 20}, "b": {"frame_rate": 5.0,
                                                               "seq_length": 10}}
    dets = {n: {"frame": np.zeros(0, np.int64)} for n in infos}
    steps = _timeline(infos, dets)
    # brute force: every camera frame's time, grouped
    expect: dict[float, set[str]] = {}
    for n, info in infos.items():
        for f in range(1, info["seq_length"] + 1):
            expect.setdefault(round((f - 1) / info["frame_rate"], 9), set()).add(n)
    assert [(t, set(c)) for _, t, c in steps] == sorted(expect.items())
    assert [k for k, _, _ in steps] == list(range(1, len(expect) + 1))
    same = _timeline({"a": infos["a"], "c": infos["a"]}, {"a": dets["a"], "c": dets["a"]})
    assert [(k, c) for k, _, c in same] == [(f, ["a", "c"]) for f in range(1, 21)]


def test_footprint_lies_on_the_ground_the_camera_sees(data: Path) -> None:
    plane = read_calibration(_calibration(data), "View_007").plane
    poly = camera_footprint(plane, 768.0, 576.0)
    assert len(poly) > 10
    # every vertex is ground this camera sees: it maps back into the image (the border rows,
    # or inside it where the range clip pulled the vertex toward the camera)
    pix = plane.to_image(poly)
    assert np.all(np.isfinite(pix))
    assert np.all((pix[:, 0] >= -1.0) & (pix[:, 0] <= 769.0)), pix
    assert np.all((pix[:, 1] >= -1.0) & (pix[:, 1] <= 577.0)), pix
    assert plane.sees_ground(pix).all()


def test_errors_name_what_is_wrong(data: Path, scene: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture) -> None:
    cal = _calibration(data)
    assert main(["track", str(scene), "--fuse", "--out", str(tmp_path / "o")]) == 2
    assert "--fuse needs --calibration" in capsys.readouterr().err
    assert main(["track", str(scene), "--calibration", str(cal), "--camera", "View_001",
                 "--fuse", "--out", str(tmp_path / "o")]) == 2
    assert "--camera does not apply" in capsys.readouterr().err
    odd = tmp_path / "odd"
    shutil.copytree(scene, odd / scene.name)
    shutil.copytree(scene / "View_001", odd / scene.name / "View_099")
    assert main(["track", str(odd / scene.name), "--calibration", str(cal), "--fuse",
                 "--out", str(tmp_path / "o")]) == 2
    assert "no camera 'View_099'" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(ValueError, match="holds no scene"):
        find_scenes(empty, cal)
    assert read_scene(scene, cal)["cameras"][0].name == "View_001"


def test_a_folder_of_scenes_runs_one_scene_per_worker(data: Path, tmp_path: Path,
                                                      capsys: pytest.CaptureFixture) -> None:
    """--workers 2 over two scenes writes the same files as the serial run."""
    root = tmp_path / "scenes"
    names = [make_multiview_scene(root, data_dir=data, profile="frcnn-like", seed=s, frames=40,
                                  views=["View_001", "View_003"]).name for s in (5, 6)]
    cal = str(_calibration(data))
    for out, extra in (("serial", []), ("pool", ["--workers", "2"])):
        assert main(["track", str(root), "--calibration", cal, "--fuse", "--out",
                     str(tmp_path / out), *extra]) == 0, capsys.readouterr().err
    for name in names:
        for rel in (f"{name}.txt", f"{name}/View_001.txt", f"{name}/View_003.txt"):
            serial = (tmp_path / "serial" / rel).read_bytes()
            assert serial and serial == (tmp_path / "pool" / rel).read_bytes(), rel
