"""Frame sources of ``pedtrack track SOURCE``: what yields the frames to track.

``open_source(spec)`` decides by what ``spec`` names:

========================  ==========================================================================
``spec``                  source
========================  ==========================================================================
a MOTChallenge sequence   ``<seq>/seqinfo.ini`` and ``<seq>/<imDir>/<frame:06d><imExt>``: size, frame
folder                    rate and length from seqinfo.ini (``kind="sequence"``)
a video file              anything OpenCV's FFmpeg back end reads (``kind="video"``): size, frame rate
                          and frame count from the container
a folder of images        the files with an image extension (``IMAGE_EXTENSIONS``), in name order
                          (``kind="images"``); the frame rate is ``fps`` (default ``DEFAULT_FPS``)
a camera index or URL     ``"0"``, ``"1"``, ... (a camera) or ``scheme://...`` (rtsp, http, a file URL):
                          a *live* source (``kind="live"``), no length; frames are tracked as they
                          arrive and the run ends when the stream ends
========================  ==========================================================================

``iterable_source(frames, ...)`` wraps any Python iterable of BGR frames (a generator fed by a
camera SDK, the tests' simulated camera) as a live source.

Every source yields H x W x 3 uint8 BGR frames (OpenCV's order) of one size, numbered 1, 2, ...
A frame that cannot be read or decoded, a frame of another size, and a video that ends before
the frame count its container declares (truncated or corrupt) raise ``SourceError`` naming the
source and the frame: the caller has written the frames before it and keeps them.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._optional import MODELS_HINT, optional_import

__all__ = ["DEFAULT_FPS", "IMAGE_EXTENSIONS", "Source", "SourceError", "is_mot_folder",
           "iterable_source", "open_source"]

#: File name endings read as frames of an image folder (OpenCV's common still-image formats).
IMAGE_EXTENSIONS = (".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp")
#: Frame rate of sources that do not carry one (image folders, cameras reporting 0): the usual
#: video rate (convention); pass ``fps`` (CLI ``--fps``) for the real one, it sets the tracker's
#: time step.
DEFAULT_FPS = 30.0


class SourceError(ValueError):
    """A source that cannot be opened, or a frame that cannot be read (names source and frame)."""


def _cv2() -> Any:
    return optional_import("cv2", MODELS_HINT, "pedtrack track on videos, images and cameras")


@dataclass
class Source:
    """A stream of frames and what is known about it before reading it."""

    #: the results file's stem (``<out>/<name>.txt``): the sequence, video or folder name
    name: str
    #: "sequence", "video", "images" or "live"
    kind: str
    width: int
    height: int
    fps: float
    #: frames to expect (None for live sources)
    length: int | None
    #: called once, yields the frames in order (BGR uint8)
    read: Callable[[], Iterator[np.ndarray]] = field(repr=False)
    #: what identifies the input for the cache (None: not cacheable, e.g. a live stream)
    identity: dict[str, Any] | None = None
    #: the sequence folder (kind "sequence")
    seq_dir: Path | None = None
    #: human-readable description of where frames come from (error messages)
    where: str = ""

    def frames(self) -> Iterator[np.ndarray]:
        """The frames, checked: uint8 (H, W, 3) of the source's size."""
        count = 0
        for count, frame in enumerate(self.read(), start=1):
            frame = np.asarray(frame)
            if frame.dtype != np.uint8 or frame.ndim != 3 or frame.shape[2] != 3:
                raise SourceError(f"{self.where}: frame {count} is not an H x W x 3 uint8 image "
                                  f"(shape {frame.shape}, dtype {frame.dtype})")
            if frame.shape[:2] != (self.height, self.width):
                raise SourceError(f"{self.where}: frame {count} is {frame.shape[1]} x "
                                  f"{frame.shape[0]}, the source is {self.width} x {self.height}")
            yield frame
        if self.length is not None and count < self.length:
            raise SourceError(f"{self.where}: only {count} of its {self.length} frames could be "
                              "read; the file is truncated or corrupt")


def is_mot_folder(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a MOTChallenge sequence folder or a split folder of them."""
    from .mot import find_sequences

    p = Path(path)
    return p.is_dir() and ((p / "seqinfo.ini").is_file() or bool(find_sequences(p)))


def _stat_identity(path: Path) -> dict[str, Any]:
    st = path.stat()
    return {"path": str(path.resolve()), "size": st.st_size, "mtime_ns": st.st_mtime_ns}


def _read_image(path: Path, index: int, cv2: Any) -> np.ndarray:
    image = cv2.imread(os.fspath(path), cv2.IMREAD_COLOR)
    if image is None:
        raise SourceError(f"frame {index}: cannot read or decode the image '{path}'")
    return image


def _image_files_source(name: str, kind: str, files: list[Path], fps: float, where: str,
                        seq_dir: Path | None = None, size: tuple[int, int] | None = None
                        ) -> Source:
    cv2 = _cv2()
    if size is None:
        first = _read_image(files[0], 1, cv2)
        size = (first.shape[1], first.shape[0])

    def read() -> Iterator[np.ndarray]:
        for k, path in enumerate(files, start=1):
            yield _read_image(path, k, cv2)

    identity = {"kind": kind, "files": [_stat_identity(f) for f in files]}
    return Source(name, kind, size[0], size[1], fps, len(files), read, identity, seq_dir, where)


def _sequence_source(seq_dir: Path) -> Source:
    from ._core import read_seqinfo

    info = read_seqinfo(seq_dir / "seqinfo.ini")
    files = [seq_dir / info["im_dir"] / f"{k:06d}{info['im_ext']}"
             for k in range(1, info["seq_length"] + 1)]
    missing = next((f for f in files if not f.is_file()), None)
    if missing is not None:
        raise SourceError(f"sequence '{seq_dir.name}': frame image '{missing}' does not exist")
    return _image_files_source(info["name"] or seq_dir.name, "sequence", files,
                               float(info["frame_rate"]), f"sequence '{seq_dir}'", seq_dir,
                               (int(info["im_width"]), int(info["im_height"])))


def _capture_source(spec: str | int, name: str, kind: str, fps: float | None,
                    identity: dict[str, Any] | None) -> Source:
    cv2 = _cv2()
    capture = cv2.VideoCapture(spec)
    where = f"video '{spec}'" if kind == "video" else f"live source '{spec}'"
    if not capture.isOpened():
        raise SourceError(f"{where}: OpenCV cannot open it (missing, not a video, or a truncated "
                          "or corrupt file)")
    width = int(capture.get(cv2.CAP_PROP_FRAME_WIDTH))
    height = int(capture.get(cv2.CAP_PROP_FRAME_HEIGHT))
    ok, first = capture.read()
    if not ok or first is None:
        capture.release()
        raise SourceError(f"{where}: no frame can be decoded (truncated or corrupt)")
    height, width = first.shape[:2]
    declared = float(capture.get(cv2.CAP_PROP_FPS) or 0.0)
    rate = float(fps) if fps is not None else (declared if declared > 0 else DEFAULT_FPS)
    length = None
    if kind == "video":
        count = int(capture.get(cv2.CAP_PROP_FRAME_COUNT))
        length = count if count > 0 else None

    def read() -> Iterator[np.ndarray]:
        try:
            yield first
            while True:
                ok, frame = capture.read()
                if not ok or frame is None:
                    return
                yield frame
        finally:
            capture.release()

    return Source(name, kind, width, height, rate, length, read, identity, None, where)


def open_source(spec: str | os.PathLike[str], *, fps: float | None = None) -> Source:
    """The source ``spec`` names (see the module docstring); ``fps`` overrides the frame rate
    (required to be positive). Raises ``SourceError`` when it cannot be opened."""
    if fps is not None and not (np.isfinite(fps) and fps > 0):
        raise SourceError(f"fps must be positive, got {fps}")
    text = os.fspath(spec)
    if re.fullmatch(r"\d+", text) and not Path(text).exists():
        return _capture_source(int(text), f"camera{text}", "live", fps, None)
    if "://" in text:
        stem = re.sub(r"[^A-Za-z0-9_.-]+", "_", text.split("://", 1)[1]).strip("_") or "stream"
        return _capture_source(text, stem[:64], "live", fps, None)
    path = Path(text)
    if path.is_dir():
        if (path / "seqinfo.ini").is_file():
            source = _sequence_source(path)
            if fps is not None:
                source.fps = float(fps)
            return source
        files = sorted(p for p in path.iterdir()
                       if p.is_file() and p.suffix.lower() in IMAGE_EXTENSIONS)
        if not files:
            raise SourceError(f"'{path}' is neither a sequence folder (no seqinfo.ini) nor a "
                              "split folder with sequences nor a folder of images "
                              f"({', '.join(IMAGE_EXTENSIONS)})")
        return _image_files_source(path.resolve().name, "images", files,
                                   float(fps) if fps is not None else DEFAULT_FPS,
                                   f"image folder '{path}'")
    if not path.exists():
        raise SourceError(f"'{path}' is not a directory nor a file: it does not exist "
                          "(expected a sequence or split folder, a video file, a folder of "
                          "images, a camera index or a stream URL)")
    return _capture_source(os.fspath(path), path.stem, "video", fps,
                           {"kind": "video", **_stat_identity(path)})


def iterable_source(frames: Iterable[np.ndarray], *, width: int, height: int,
                    fps: float = DEFAULT_FPS, name: str = "live") -> Source:
    """A live source over any iterable of BGR uint8 (H, W, 3) frames, consumed as it yields."""
    if not (np.isfinite(fps) and fps > 0):
        raise SourceError(f"fps must be positive, got {fps}")
    return Source(name, "live", int(width), int(height), float(fps), None,
                  lambda: iter(frames), None, None, f"live source '{name}'")
