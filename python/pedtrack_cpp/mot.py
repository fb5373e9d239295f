"""MOTChallenge files and folders.

The readers and the writer are the C++ ones (``pedtrack/io/mot.hpp``), which validate every
line; this module adds what exists only in Python: folder layout, paths and frame iteration.

A *split folder* (``MOT15/train``) holds one folder per sequence::

    <split>/<seq>/seqinfo.ini
    <split>/<seq>/det/det.txt          (or another detector's file, e.g. det/frcnn.txt)
    <split>/<seq>/gt/gt.txt
    <split>/<seq>/img1/000001.jpg ...

and a *results folder* holds one MOTChallenge result file per sequence, ``<results>/<seq>.txt``.
Boxes everywhere are float64 (left, top, width, height) in pixels; frames are numbered from 1.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ._core import (
    frame_ranges,
    read_detections,
    read_ground_truth,
    read_results,
    read_seqinfo,
    write_results,
)

__all__ = [
    "detections_path",
    "find_sequences",
    "frame_ranges",
    "ground_truth_path",
    "iter_frames",
    "read_detections",
    "read_ground_truth",
    "read_results",
    "read_seqinfo",
    "results_path",
    "seqinfo_path",
    "write_results",
    "write_sequence_results",
]

def find_sequences(split_dir: str | os.PathLike[str]) -> list[str]:
    """Names of the sequences in a split folder, sorted.

    A sequence is a subfolder holding a ``seqinfo.ini`` or a ``det/`` folder. Raises
    ``NotADirectoryError`` (an ``OSError``) when ``split_dir`` is not a folder.
    """
    root = Path(split_dir)
    if not root.is_dir():
        raise NotADirectoryError(f"split folder '{root}' is not a directory")
    return sorted(
        p.name
        for p in root.iterdir()
        if p.is_dir() and ((p / "seqinfo.ini").is_file() or (p / "det").is_dir())
    )


def seqinfo_path(split_dir: str | os.PathLike[str], sequence: str) -> Path:
    """``<split_dir>/<sequence>/seqinfo.ini``."""
    return Path(split_dir) / sequence / "seqinfo.ini"


def detections_path(
    split_dir: str | os.PathLike[str], sequence: str, detector: str = "det"
) -> Path:
    """``<split_dir>/<sequence>/det/<detector>.txt`` (``det.txt``: the public detections)."""
    return Path(split_dir) / sequence / "det" / f"{detector}.txt"


def ground_truth_path(split_dir: str | os.PathLike[str], sequence: str) -> Path:
    """``<split_dir>/<sequence>/gt/gt.txt``."""
    return Path(split_dir) / sequence / "gt" / "gt.txt"


def results_path(results_dir: str | os.PathLike[str], sequence: str) -> Path:
    """``<results_dir>/<sequence>.txt``, the file TrackEval and the devkit look for."""
    return Path(results_dir) / f"{sequence}.txt"


def write_sequence_results(
    results_dir: str | os.PathLike[str],
    sequence: str,
    frame: Any,
    ids: Any,
    boxes: Any,
    scores: Any,
    world: Any = None,
) -> Path:
    """Write ``<results_dir>/<sequence>.txt`` (creating ``results_dir``) and return its path.

    ``frame``, ``ids``: integer (N,); ``boxes``: float64 (N, 4) left, top, width, height [px];
    ``scores``: (N,); ``world``: (N, 2) ground x, y [m] for columns 8-9, or None. The file is
    replaced atomically; see ``write_results``.
    """
    path = results_path(results_dir, sequence)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_results(path, frame, ids, boxes, scores, world)
    return path


def iter_frames(
    table: Mapping[str, np.ndarray], num_frames: int | None = None
) -> Iterator[tuple[int, dict[str, np.ndarray]]]:
    """Step through a table read by ``read_detections`` (or ``read_results``,
    ``read_ground_truth``) one frame at a time.

    Yields ``(frame, rows)`` for every frame 1..``num_frames`` (default: the table's last frame),
    including frames without rows, where ``rows`` maps each per-row column of the table to its
    slice for that frame (views, not copies; ``boxes`` (n, 4), ``scores`` (n,), ...).
    Pass the sequence length (``read_seqinfo(...)["seq_length"]``) so trailing empty frames are
    stepped too.
    """
    frames = np.asarray(table["frame"])
    n = frames.shape[0]
    columns = {k: v for k, v in table.items() if isinstance(v, np.ndarray) and v.shape[:1] == (n,)}
    ranges = frame_ranges(frames, num_frames)
    for index, (begin, end) in enumerate(ranges):
        yield index + 1, {k: v[begin:end] for k, v in columns.items()}
