"""Behaviour is unchanged by restructuring: every result file listed in tests/golden/ is
byte-identical to the one the engine wrote when the list was made (tests/golden/make_golden*.py
say how and when to regenerate it). Covers all MOT15 train sequences, both methods, the image
presets, fixed noise, and the frame-driven paths (camera motion, embeddings in JIPDA and GNN)."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import pedtrack_cpp as pt

GOLDEN = Path(__file__).resolve().parents[1] / "golden"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, GOLDEN / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


make_golden = _load("make_golden")


def _config(options: list[str]) -> pt.TrackerConfig:
    """The TrackerConfig of pedtrack-mot options (--preset NAME, --section.field VALUE)."""
    args = iter(options)
    config = None
    pending = []
    for flag in args:
        value = next(args)
        if flag == "--preset":
            config = pt.preset_config(value)
        else:
            pending.append((flag[2:].replace("-", "_"), value))
    for key, value in pending:
        config.set(key, value)
    return config


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.data
def test_mot15_result_files_unchanged_python(data: Path, tmp_path: Path) -> None:
    expected = json.loads((GOLDEN / "mot15_results.json").read_text())
    split = data / "MOT15" / "train"
    got = {}
    for seq, det, name, method in make_golden.cases(split):
        config = _config(make_golden.CONFIGS[name])
        config.method = method
        seq_dir = split / seq
        res = pt.track_sequence(seq_dir / "det" / f"{det}.txt", seq_dir / "seqinfo.ini", config)
        out = tmp_path / "r.txt"
        pt.write_results(out, res["frame"], res["ids"], res["boxes"], res["scores"])
        got[make_golden.key(seq, det, name, method)] = _sha(out)
    assert sorted(got) == sorted(expected)
    changed = [k for k in expected if got[k] != expected[k]]
    assert not changed, f"{len(changed)} of {len(expected)} result files changed: {changed}"


def _exe() -> str | None:
    env = os.environ.get("PEDTRACK_MOT_EXE")
    return env if env and Path(env).is_file() else shutil.which("pedtrack-mot")


@pytest.mark.data
@pytest.mark.skipif(_exe() is None, reason="pedtrack-mot is not built (needs CLI11)")
def test_mot15_result_files_unchanged_executable(data: Path, tmp_path: Path) -> None:
    expected = json.loads((GOLDEN / "mot15_results.json").read_text())
    split = data / "MOT15" / "train"
    changed = []
    for seq, det, name, method in make_golden.cases(split):
        out = tmp_path / "r.txt"
        subprocess.run([_exe(), str(split / seq), "--det", f"{det}.txt",
                        *make_golden.CONFIGS[name], "--tracker", method, "-o", str(out)],
                       check=True, stdout=subprocess.DEVNULL)
        k = make_golden.key(seq, det, name, method)
        if _sha(out) != expected[k]:
            changed.append(k)
    assert not changed, f"{len(changed)} of {len(expected)} result files changed: {changed}"


@pytest.mark.data
@pytest.mark.slow
def test_frame_driven_result_files_unchanged(data: Path) -> None:
    pytest.importorskip("cv2", reason="OpenCV is in the models extra")
    frames = _load("make_golden_frames")
    expected = json.loads((GOLDEN / "frames_results.json").read_text())
    got = {name: hashlib.sha256(frames.run(data, c, cmc, e)).hexdigest()
           for name, c, cmc, e in frames.cases()}
    assert sorted(got) == sorted(expected)
    changed = [k for k in expected if got[k] != expected[k]]
    assert not changed, f"{len(changed)} of {len(expected)} result files changed: {changed}"
