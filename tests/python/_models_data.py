"""Shared helpers of the test_models_* files: where the MOTChallenge data is."""

from __future__ import annotations

import os
from pathlib import Path

import pytest


def data_root() -> Path:
    """``$PEDTRACK_DATA``; skips the calling test (with the reason) when it is unset."""
    root = os.environ.get("PEDTRACK_DATA")
    if not root:
        pytest.skip("PEDTRACK_DATA is not set (it should point at the shared MOTChallenge data)")
    return Path(root)


def mini(seq: str) -> Path:
    """A MOT17-mini sequence folder, e.g. ``mini("MOT17-05")``."""
    return data_root() / "MOT17-mini" / "train" / f"{seq}-FRCNN"


def adl_rundle_6():
    """MOT15 ADL-Rundle-6's 525 frames with MOT17-09's ground truth (visibility column)."""
    from pedtrack_cpp.models.mot import load_sequence

    root = data_root()
    return load_sequence(root / "MOT15" / "train" / "ADL-Rundle-6",
                         gt_path=root / "MOT17" / "train" / "MOT17-09" / "gt" / "gt.txt")
