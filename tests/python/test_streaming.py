"""Streaming runs (issue 12, items 9, 11 and 12): detections read and results written frame by
frame by ``pedtrack-mot`` and ``pedtrack track`` with the bytes of the whole-table path, a huge
seqLength that runs in constant memory or is refused with file, line, key and value, exactly
repeated detection rows refused with both line numbers, and the rule text for frame 2^31.

The reference for the bytes is the whole-table path, ``track_sequence`` + ``write_results``,
which holds the sequence in memory (tests/python/test_golden.py pins it on MOT15)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import pedtrack_cpp as pt
from pedtrack_cpp.demo import write_scene
from pedtrack_cpp.synthetic import SceneConfig, make_scene


def _exe() -> str | None:
    env = os.environ.get("PEDTRACK_MOT_EXE")
    return env if env and Path(env).is_file() else shutil.which("pedtrack-mot")


EXE = _exe()
needs_exe = pytest.mark.skipif(EXE is None, reason="pedtrack-mot is not built (needs CLI11)")


def run_exe(*args: Any) -> subprocess.CompletedProcess[str]:
    return subprocess.run([EXE, *map(str, args)], capture_output=True, text=True, check=False)


def run_cli(*args: Any) -> subprocess.CompletedProcess[str]:
    """``pedtrack`` in a child process, so a traceback (an uncaught MemoryError) would show."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(pt.__file__).parent.parent),
                                         env.get("PYTHONPATH", "")])  # fmt: skip
    return subprocess.run([sys.executable, "-m", "pedtrack_cpp.cli", *map(str, args)],
                          capture_output=True, text=True, check=False, env=env)  # fmt: skip


@pytest.fixture
def sequence(tmp_path: Path) -> Path:
    split = tmp_path / "split"
    write_scene(make_scene(SceneConfig(frames=60, walkers=5, seed=5)), split, "walk")
    return split / "walk"


def set_seq_length(seq: Path, value: str) -> int:
    """Rewrites seqLength in seq/seqinfo.ini; returns the line number it is on."""
    ini = seq / "seqinfo.ini"
    lines = ini.read_text().splitlines()
    number = next(i for i, line in enumerate(lines) if line.lower().startswith("seqlength"))
    lines[number] = f"seqLength={value}"
    ini.write_text("\n".join(lines) + "\n")
    return number + 1


def whole_table_bytes(seq: Path, tmp_path: Path, seq_length: int | None = None) -> bytes:
    """The reference: track_sequence (the table in memory) + write_results."""
    seqinfo = seq / "seqinfo.ini"
    config = pt.config_for_sequence(pt.TrackerConfig.image_plane(), seqinfo)
    result = pt.track_sequence(seq / "det" / "det.txt", seqinfo, config)
    out = tmp_path / "reference.txt"
    pt.write_results(out, result["frame"], result["ids"], result["boxes"], result["scores"])
    return out.read_bytes()


def test_track_sequence_to_file_writes_the_whole_table_bytes(sequence: Path,
                                                             tmp_path: Path) -> None:
    seqinfo = sequence / "seqinfo.ini"
    config = pt.config_for_sequence(pt.TrackerConfig.image_plane(), seqinfo)
    out = tmp_path / "streamed.txt"
    result = pt.track_sequence_to_file(sequence / "det" / "det.txt", seqinfo, config, out)
    expected = whole_table_bytes(sequence, tmp_path)
    assert out.read_bytes() == expected
    assert result["rows"] == expected.count(b"\n") > 0
    assert result["stats"]["frames"] == 60


@needs_exe
def test_both_clis_stream_the_same_bytes(sequence: Path, tmp_path: Path) -> None:
    expected = whole_table_bytes(sequence, tmp_path)
    done = run_exe(sequence, "-o", tmp_path / "mot.txt")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "mot.txt").read_bytes() == expected
    done = run_cli("track", sequence, "--out", tmp_path / "cli")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "cli" / "walk.txt").read_bytes() == expected


@needs_exe
def test_an_unsorted_file_gives_the_sorted_files_results(sequence: Path, tmp_path: Path) -> None:
    """Unsorted files are read whole (as before streaming); rows of a frame keep file order."""
    expected = whole_table_bytes(sequence, tmp_path)
    det = sequence / "det" / "det.txt"
    lines = det.read_text().splitlines(keepends=True)
    by_frame: dict[int, list[str]] = {}
    for line in lines:
        by_frame.setdefault(int(line.split(",")[0]), []).append(line)
    det.write_text("".join(line for f in sorted(by_frame, reverse=True) for line in by_frame[f]))
    done = run_exe(sequence, "-o", tmp_path / "mot.txt")
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "mot.txt").read_bytes() == expected


@needs_exe
def test_seq_length_int_max_runs_in_constant_memory(sequence: Path, tmp_path: Path) -> None:
    """seqLength = 2^31 - 1 (it gave bad_alloc / MemoryError): the run ends once no detection
    is left and no track alive, with the rows of a seqLength just long enough for the tracks
    to die (here: 60 frames of detections + 500)."""
    set_seq_length(sequence, "560")
    expected = whole_table_bytes(sequence, tmp_path)
    set_seq_length(sequence, "2147483647")
    done = run_exe(sequence, "-o", tmp_path / "mot.txt")
    assert done.returncode == 0, done.stderr
    assert "2147483647 frames" in done.stdout
    assert (tmp_path / "mot.txt").read_bytes() == expected
    done = run_cli("track", sequence, "--out", tmp_path / "cli")
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "cli" / "walk.txt").read_bytes() == expected


@needs_exe
def test_seq_length_beyond_int_is_refused_with_its_rule(sequence: Path, tmp_path: Path) -> None:
    line = set_seq_length(sequence, "2147483648")
    message = (f"{sequence / 'seqinfo.ini'}:{line}: key 'seqLength' must be an integer in "
               "[1, 2147483647], got '2147483648'")  # fmt: skip
    done = run_exe(sequence, "-o", tmp_path / "mot.txt")
    assert done.returncode == 2
    assert message in done.stderr
    done = run_cli("track", sequence, "--out", tmp_path / "cli")
    assert done.returncode == 2
    assert message in done.stderr and "Traceback" not in done.stderr


@needs_exe
def test_a_file_concatenated_onto_itself_is_refused(sequence: Path, tmp_path: Path) -> None:
    det = sequence / "det" / "det.txt"
    text = det.read_text()
    n = text.count("\n")
    det.write_text(text + text)
    out = tmp_path / "mot.txt"
    out.write_text("earlier\n")
    done = run_exe(sequence, "-o", out)
    assert done.returncode == 2
    assert f"{det}:{n + 1}: detection row repeats line 1 exactly" in done.stderr
    assert "concatenated" in done.stderr
    assert out.read_text() == "earlier\n"  # the earlier output is intact
    done = run_cli("track", sequence, "--out", tmp_path / "cli")
    assert done.returncode == 2
    assert f"{det}:{n + 1}: detection row repeats line 1 exactly" in done.stderr


def test_repeated_rows_are_told_apart_from_near_repeats(tmp_path: Path) -> None:
    det = tmp_path / "det.txt"
    # same box, other score; other frame, same box and score: both fine
    det.write_text("1,-1,10,20,30,60,0.9\n1,-1,10,20,30,60,0.8\n2,-1,10,20,30,60,0.9\n")
    assert len(pt.read_detections(det)["frame"]) == 3
    # "10" and "1e1", "-0" and "0": the same numbers, so the same row
    det.write_text("1,-1,10,0,30,60,0.9\n1,-1,12,0,30,60,0.9\n1,-1,1e1,-0,30,60,0.9\n")
    with pytest.raises(ValueError, match=r"det.txt:3: detection row repeats line 1 exactly "
                                         r"\(frame 1, same box and score\)"):
        pt.read_detections(det)


def test_frame_two_to_the_31_is_told_the_int_range(tmp_path: Path) -> None:
    det = tmp_path / "det.txt"
    det.write_text("2147483648,-1,10,20,30,60,0.9\n")
    with pytest.raises(ValueError, match=r"det.txt:1: field 1 \(frame\) must be an integer in "
                                         r"\[1, 2147483647\], got '2147483648'"):
        pt.read_detections(det)
    det.write_text("0,-1,10,20,30,60,0.9\n")  # the rule it breaks is still >= 1
    with pytest.raises(ValueError, match=r"field 1 \(frame\) must be an integer >= 1, got '0'"):
        pt.read_detections(det)
