"""On-disk cache of per-frame detections and embeddings, keyed by the input and the model.

A run of ``pedtrack track`` on a video spends nearly all its time in the detector and the
embedding net; the tracker itself runs at thousands of frames per second. The cache keeps what
the networks computed, so re-tracking the same input with other tracker settings costs seconds.

Key: the SHA-256 of a canonical JSON text of everything the arrays depend on: the input's
identity (``Source.identity``: resolved paths, sizes and modification times of the video or of
every frame file) and the model's (``file_digest`` of the weight files, the torchvision weight
name, the detector's input size and score threshold). A changed input or model gives another
key, never a stale hit. Inputs without identity (live streams) and random-weight models are not
cached.

Entries: ``<root>/<kind>-<key>.npz`` holding per-frame variable-length arrays as one table
(``counts`` (F,) rows per frame, then the rows of frame 1, frame 2, ...), written atomically
(a temporary file renamed over the entry), read back bit for bit: a cache hit feeds the tracker
the same numbers as the run that filled it, hence identical tracks.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["FrameCache", "cache_key", "default_cache_dir", "file_digest", "join_frames",
           "split_frames"]


def default_cache_dir() -> Path:
    """``$PEDTRACK_CACHE`` when set, else ``$XDG_CACHE_HOME/pedtrack`` (``~/.cache/pedtrack``)."""
    if os.environ.get("PEDTRACK_CACHE"):
        return Path(os.environ["PEDTRACK_CACHE"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "pedtrack"


def file_digest(path: str | os.PathLike[str], chunk: int = 1 << 20) -> str:
    """SHA-256 hex digest of a file's bytes (weights are keyed by content, not by name)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def cache_key(*parts: Any) -> str:
    """SHA-256 hex of the canonical JSON of ``parts`` (dicts sorted by key)."""
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def join_frames(per_frame: list[np.ndarray], row_shape: tuple[int, ...], dtype: Any
                ) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame arrays (n_k, *row_shape) -> (counts (F,), rows (sum n_k, *row_shape))."""
    counts = np.array([len(a) for a in per_frame], np.int64)
    rows = (np.concatenate([np.asarray(a, dtype).reshape(-1, *row_shape) for a in per_frame])
            if per_frame else np.zeros((0, *row_shape), dtype))
    return counts, rows


def split_frames(counts: np.ndarray, rows: np.ndarray) -> list[np.ndarray]:
    """The inverse of ``join_frames``."""
    edges = np.concatenate([[0], np.cumsum(counts)])
    return [rows[a:b] for a, b in zip(edges[:-1], edges[1:])]


class FrameCache:
    """Entries ``<root>/<kind>-<key>.npz`` of named arrays; ``root`` None disables the cache."""

    def __init__(self, root: str | os.PathLike[str] | None) -> None:
        self.root = None if root is None else Path(root)

    def path(self, kind: str, key: str) -> Path | None:
        return None if self.root is None else self.root / f"{kind}-{key}.npz"

    def load(self, kind: str, key: str | None) -> dict[str, np.ndarray] | None:
        """The arrays of an entry, or None when absent (or the cache is off, or no key)."""
        path = None if key is None else self.path(kind, key)
        if path is None or not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                return {k: data[k] for k in data.files}
        except (OSError, ValueError) as err:  # a damaged entry is a miss, and is replaced
            import warnings

            warnings.warn(f"ignoring unreadable cache entry '{path}': {err}", stacklevel=2)
            return None

    def save(self, kind: str, key: str | None, arrays: dict[str, np.ndarray]) -> Path | None:
        """Write an entry atomically; returns its path (None when the cache is off)."""
        path = None if key is None else self.path(kind, key)
        if path is None:
            return None
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **arrays)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        return path
