"""Shared fixtures of the Python suite.

``data``: the MOTChallenge data folder ``$PEDTRACK_DATA`` (``.ci/run`` and ``make test`` set it
to ``../shared/data``). A test that takes it is skipped, with the reason shown by ``-ra``, only
when the variable is unset; a set variable that names no folder is an error, not a skip.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest


def data_root() -> Path | None:
    """``$PEDTRACK_DATA`` as a Path, or None when it is unset."""
    root = os.environ.get("PEDTRACK_DATA")
    return Path(root) if root else None


@pytest.fixture(scope="session")
def data() -> Path:
    root = data_root()
    if root is None:
        pytest.skip("PEDTRACK_DATA is not set (it should point at the shared MOTChallenge data)")
    if not root.is_dir():
        raise FileNotFoundError(f"PEDTRACK_DATA={root} is not a folder")
    return root
