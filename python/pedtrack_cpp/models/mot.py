"""MOTChallenge sequences and ground truth, as the models need them (NumPy only).

Ground-truth files (``gt/gt.txt``), one comma-separated row per box:

* MOT16 / MOT17 (9 columns): ``frame, id, x, y, w, h, considered, class, visibility``.
  ``considered`` is 0 for rows the benchmark ignores; class 1 is "pedestrian" (2 person on
  vehicle, 7 static person, 8 distractor, 12 occluder, ...); visibility in [0, 1].
* MOT15 (10 columns): ``frame, id, x, y, w, h, considered, wx, wy, wz``; no class and no
  visibility (read as class 1 and visibility 1).

Boxes are (x, y, w, h) with (x, y) the top-left corner in pixels; frames count from 1.
"""

from __future__ import annotations

import configparser
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Union

import numpy as np

PEDESTRIAN_CLASS = 1


@dataclass
class GroundTruth:
    """Ground-truth rows of one sequence (N rows), sorted by frame then id.

    Attributes:
        frames: (N,) int64 frame numbers (from 1).
        ids: (N,) int64 identities.
        boxes: (N, 4) float64 (x, y, w, h) in pixels.
        considered: (N,) bool, False on rows the benchmark ignores.
        classes: (N,) int64 MOT16/17 classes (1 = pedestrian).
        visibility: (N,) float64 visible fraction in [0, 1].
        has_visibility: whether the file has the visibility column (MOT16/17).
    """

    frames: np.ndarray
    ids: np.ndarray
    boxes: np.ndarray
    considered: np.ndarray
    classes: np.ndarray
    visibility: np.ndarray
    has_visibility: bool

    def __len__(self) -> int:
        return int(self.frames.shape[0])

    def pedestrians(self, *, min_visibility: float = 0.0) -> np.ndarray:
        """Indices of considered class-1 rows with visibility >= ``min_visibility``."""
        keep = self.considered & (self.classes == PEDESTRIAN_CLASS)
        keep &= self.visibility >= min_visibility
        return np.flatnonzero(keep)

    def subset(self, index: np.ndarray) -> "GroundTruth":
        return GroundTruth(self.frames[index], self.ids[index], self.boxes[index],
                           self.considered[index], self.classes[index], self.visibility[index],
                           self.has_visibility)


def read_gt(path: Union[str, os.PathLike]) -> GroundTruth:
    """Read a MOT15/16/17 ``gt.txt`` (see the module docstring); errors name the path and line."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: ground-truth file not found")
    rows = []
    width = None
    with open(path) as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                values = [float(v) for v in line.split(",")]
            except ValueError as exc:
                raise ValueError(f"{path}:{number}: not comma-separated numbers: {line!r}") from exc
            if len(values) not in (9, 10):
                raise ValueError(f"{path}:{number}: expected 9 (MOT16/17) or 10 (MOT15) "
                                 f"columns, got {len(values)}")
            if width is None:
                width = len(values)
            elif len(values) != width:
                raise ValueError(f"{path}:{number}: expected {width} columns like the first "
                                 f"row, got {len(values)}")
            rows.append(values)
    data = np.asarray(rows, dtype=np.float64).reshape(-1, width or 9)
    order = np.lexsort((data[:, 1], data[:, 0]))
    data = data[order]
    n = data.shape[0]
    mot17 = width != 10
    return GroundTruth(
        frames=data[:, 0].astype(np.int64),
        ids=data[:, 1].astype(np.int64),
        boxes=data[:, 2:6].copy(),
        considered=data[:, 6] != 0,
        classes=data[:, 7].astype(np.int64) if mot17 else np.full(n, PEDESTRIAN_CLASS, np.int64),
        visibility=data[:, 8].copy() if mot17 else np.ones(n),
        has_visibility=mot17,
    )


@dataclass
class Sequence:
    """A MOTChallenge sequence: its ground truth and where its frames are.

    ``image_dir`` holds ``%06d.jpg`` frames (or ``image_ext`` from ``seqinfo.ini``).
    """

    name: str
    gt: GroundTruth
    image_dir: Path
    image_ext: str = ".jpg"
    #: Frame size in pixels from ``seqinfo.ini``; None when unknown (see ``image_size``).
    width: Optional[int] = None
    height: Optional[int] = None

    def frame_path(self, frame: int) -> Path:
        return self.image_dir / f"{frame:06d}{self.image_ext}"

    def image_size(self) -> tuple[int, int]:
        """(height, width) in pixels: from ``seqinfo.ini``, else read from the first frame."""
        if self.width is None or self.height is None:
            from .crops import read_frame

            frames = self.available_frames()
            if frames.size == 0:
                raise FileNotFoundError(f"{self.image_dir}: no {self.image_ext} frames")
            self.height, self.width = read_frame(self.frame_path(int(frames[0]))).shape[:2]
        return int(self.height), int(self.width)

    def available_frames(self) -> np.ndarray:
        """Frame numbers whose image file exists, ascending."""
        frames = []
        for p in self.image_dir.iterdir():
            if p.suffix == self.image_ext and p.stem.isdigit():
                frames.append(int(p.stem))
        return np.asarray(sorted(frames), dtype=np.int64)


PathLike = Union[str, os.PathLike]


def load_sequence(root: PathLike, *, gt_path: Optional[PathLike] = None,
                  image_dir: Optional[PathLike] = None) -> Sequence:
    """A sequence in the MOTChallenge layout ``root/{gt/gt.txt, img1/, seqinfo.ini}``.

    ``gt_path`` and ``image_dir`` override the two locations (e.g. MOT17-09's gt, which has the
    visibility column, with the frames of MOT15's ADL-Rundle-6, the same footage).
    """
    root = Path(root)
    ext = ".jpg"
    width = height = None
    info = root / "seqinfo.ini"
    if info.is_file():
        parser = configparser.ConfigParser()
        parser.read(info)
        ext = parser.get("Sequence", "imExt", fallback=ext)
        width = parser.getint("Sequence", "imWidth", fallback=None)
        height = parser.getint("Sequence", "imHeight", fallback=None)
    images = Path(image_dir) if image_dir is not None else root / "img1"
    if not images.is_dir():
        raise FileNotFoundError(f"{images}: image folder not found")
    gt = read_gt(gt_path if gt_path is not None else root / "gt" / "gt.txt")
    return Sequence(name=root.name, gt=gt, image_dir=images, image_ext=ext, width=width,
                    height=height)
