"""Shared helpers of the test_models_* files: where the model tests' sequences are.

Each takes the ``data`` fixture's folder (conftest.py), which skips the test, with the reason,
only when ``$PEDTRACK_DATA`` is unset.
"""

from __future__ import annotations

from pathlib import Path


def mini(data: Path, seq: str) -> Path:
    """A MOT17-mini sequence folder, e.g. ``mini(data, "MOT17-05")``."""
    return data / "MOT17-mini" / "train" / f"{seq}-FRCNN"


def mot17_09_gt(data: Path) -> Path:
    """MOT17-09's ground truth (with the visibility column): the same footage as MOT15's
    ADL-Rundle-6."""
    return data / "MOT17" / "train" / "MOT17-09" / "gt" / "gt.txt"


def adl_rundle_6(data: Path):
    """MOT15 ADL-Rundle-6's 525 frames with MOT17-09's ground truth (visibility column)."""
    from pedtrack_cpp.models.mot import load_sequence

    return load_sequence(data / "MOT15" / "train" / "ADL-Rundle-6", gt_path=mot17_09_gt(data))
