"""MOTChallenge sequences and ground truth, as the models need them (NumPy only).

The files are read by the C++ readers (``pedtrack_cpp.read_ground_truth``, ``read_seqinfo``;
``pedtrack/io/mot.hpp``), which validate every field and name the path and line of a malformed
one; this module reshapes their tables into what the models use.

Ground-truth files (``gt/gt.txt``), one comma-separated row per box:

* MOT16 / MOT17 (9 columns): ``frame, id, x, y, w, h, considered, class, visibility``.
  ``considered`` is 0 for rows the benchmark ignores; class 1 is "pedestrian" (2 person on
  vehicle, 7 static person, 8 distractor, 12 occluder, ...); visibility in [0, 1].
* MOT15 (10 columns): ``frame, id, x, y, w, h, considered, wx, wy, wz``; no class and no
  visibility (read as class 1 and visibility 1; the C++ table has -1 for both).

Boxes are (x, y, w, h) with (x, y) the top-left corner in pixels; frames count from 1.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path
from typing import Optional, Union

import numpy as np

from .._core import read_ground_truth, read_seqinfo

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
    """Read a MOT15/16/17 ``gt.txt`` (see the module docstring) with the C++ reader, sorted by
    frame then id (rows with the same frame and id keep their file order).

    Raises ``FileNotFoundError`` for a missing file and ``ValueError``
    ``"<path>:<line>: field <k> (<name>) must be ..."`` for a malformed line.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: ground-truth file not found")
    table = read_ground_truth(path)
    order = np.lexsort((table["id"], table["frame"]))
    n = order.shape[0]
    mot15 = table["world"].shape[1] == 3  # MOT16/17 tables have no world columns
    return GroundTruth(
        frames=table["frame"][order],
        ids=table["id"][order],
        boxes=table["boxes"][order],
        considered=table["consider"][order] != 0,
        classes=np.full(n, PEDESTRIAN_CLASS, np.int64) if mot15 else table["class"][order],
        visibility=np.ones(n) if mot15 else table["visibility"][order],
        has_visibility=not mot15,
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

    ``seqinfo.ini`` is optional; when present it is read whole (every key of its [Sequence]
    section is required, a ``ValueError`` names a missing or bad one) and gives the image
    folder (imDir), extension (imExt) and frame size. Without it the frames are
    ``root/img1/%06d.jpg``. ``gt_path`` and ``image_dir`` override the two locations (e.g.
    MOT17-09's gt, which has the visibility column, with the frames of MOT15's ADL-Rundle-6,
    the same footage).
    """
    root = Path(root)
    ext, folder = ".jpg", "img1"
    width = height = None
    info_path = root / "seqinfo.ini"
    if info_path.is_file():
        info = read_seqinfo(info_path)
        ext, folder = info["im_ext"], info["im_dir"]
        width, height = info["im_width"], info["im_height"]
    images = Path(image_dir) if image_dir is not None else root / folder
    if not images.is_dir():
        raise FileNotFoundError(f"{images}: image folder not found")
    gt = read_gt(gt_path if gt_path is not None else root / "gt" / "gt.txt")
    return Sequence(name=root.name, gt=gt, image_dir=images, image_ext=ext, width=width,
                    height=height)
