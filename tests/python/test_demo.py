"""``pedtrack demo`` and pedtrack_cpp.demo: the synthetic scene, tracked, evaluated, drawn."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import cli
from pedtrack_cpp.demo import SEQUENCE, TRACKERS, run_demo, write_scene
from pedtrack_cpp.synthetic import SceneConfig, make_scene

pytest.importorskip("trackeval", reason="the demo evaluates with TrackEval (the eval extra)")
pytest.importorskip("matplotlib", reason="the demo draws with matplotlib (the eval extra)")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_the_demo_runs_end_to_end_on_a_small_scene(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "demo"
    assert cli.main(["demo", "--out", str(out), "--frames", "45", "--seed", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    lines = captured.out.splitlines()
    assert lines[0].split()[:4] == ["Tracker", "HOTA", "MOTA", "IDF1"]
    assert lines[1].startswith("JIPDA ") and lines[2].startswith("GNN (kinematic) ")
    assert lines[3].startswith(f"wrote {out / 'demo.png'}")
    assert (out / "demo.png").read_bytes()[:8] == PNG_MAGIC
    report = json.loads((out / "metrics.json").read_text())
    assert report["scene"]["frames"] == 45 and report["scene"]["seed"] == 1
    assert set(report["trackers"]) == set(TRACKERS)
    for name in TRACKERS:
        assert (out / "results" / name / f"{SEQUENCE}.txt").is_file()
        assert {"HOTA", "MOTA", "IDF1", "IDSW"} <= set(report["trackers"][name])
    for part in ("seqinfo.ini", "gt/gt.txt", "det/det.txt"):
        assert (out / "data" / SEQUENCE / part).is_file()


def test_the_scene_files_read_back_to_the_scene(tmp_path: Path) -> None:
    scene = make_scene(SceneConfig(frames=20, walkers=3, seed=5))
    seq = write_scene(scene, tmp_path)
    info = pt.read_seqinfo(seq / "seqinfo.ini")
    assert (info["seq_length"], info["im_width"], info["im_height"]) == (20, 1920, 1080)
    assert info["frame_rate"] == scene.config.frame_rate
    det = pt.read_detections(seq / "det" / "det.txt")
    order = np.argsort(scene.detections[:, 0], kind="stable")
    np.testing.assert_array_equal(det["boxes"], scene.detections[order, 2:6])
    np.testing.assert_array_equal(det["scores"], scene.detections[order, 6])
    gt = pt.read_ground_truth(seq / "gt" / "gt.txt")
    np.testing.assert_array_equal(gt["boxes"], scene.gt[:, 2:6])
    np.testing.assert_array_equal(gt["id"], scene.gt[:, 1])


def test_jipda_tracks_the_default_scene(tmp_path: Path) -> None:
    """A sanity bound on the default scene (12 walkers, 300 frames), not a tuning target."""
    metrics = run_demo(tmp_path, draw=False)
    assert metrics["jipda"]["MOTA"] > 50.0
    assert metrics["gnn"]["MOTA"] > 0.0


def test_jipda_matches_or_beats_gnn_on_the_demo(tmp_path: Path) -> None:
    """The method the product is named for, at the default configuration, on its showcase:
    HOTA and IDF1 at least the kinematic GNN's on the same detections (measured: JIPDA 88.66 /
    99.35, GNN 88.61 / 99.24; before the learned detector model JIPDA had 77.5 / 79.1)."""
    metrics = run_demo(tmp_path, draw=False)
    assert metrics["jipda"]["HOTA"] >= metrics["gnn"]["HOTA"], metrics
    assert metrics["jipda"]["IDF1"] >= metrics["gnn"]["IDF1"], metrics


def test_a_missing_extra_is_reported_before_anything_is_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "trackeval" else real(name, *a))  # fmt: skip
    assert cli.main(["demo", "--out", str(tmp_path / "demo")]) == 2
    err = capsys.readouterr().err.strip()
    assert err == "pedtrack demo: error: the demo needs trackeval: pip install 'pedtrack-cpp[eval]'"
    assert not (tmp_path / "demo").exists()
