"""Frame reading and box crops for the correspondence embedding (NumPy + OpenCV)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Union

import numpy as np

from . import _deps
from .defaults import CROP_SIZE


def read_frame(path: Union[str, os.PathLike]) -> np.ndarray:
    """Read an image file as an H x W x 3 uint8 RGB array; FileNotFoundError names the path."""
    cv2 = _deps.cv2()
    path = Path(path)
    image = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if image is None:
        raise FileNotFoundError(f"{path}: image file missing or unreadable")
    return np.ascontiguousarray(image[:, :, ::-1])


def crop_and_resize(image: np.ndarray, box_xywh: np.ndarray,
                    size: tuple[int, int] = CROP_SIZE) -> np.ndarray:
    """Crop the box (x, y, w, h) [pixels] out of ``image`` and resize it to ``size`` = (H, W).

    Bilinear sampling in one affine warp: output pixel centre (u + 1/2, v + 1/2) samples the
    image at (x + (u + 1/2) w / W - 1/2, y + (v + 1/2) h / H - 1/2). Parts of the box outside the
    image are zero. Works for H x W x C images and H x W masks of any dtype OpenCV warps.
    """
    cv2 = _deps.cv2()
    x, y, w, h = (float(v) for v in box_xywh)
    if not (w > 0 and h > 0):
        raise ValueError(f"box width and height must be positive, got w = {w}, h = {h}")
    out_h, out_w = size
    sx, sy = w / out_w, h / out_h
    warp = np.array([[sx, 0.0, x + 0.5 * sx - 0.5], [0.0, sy, y + 0.5 * sy - 0.5]])
    return cv2.warpAffine(image, warp, (out_w, out_h),
                          flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                          borderMode=cv2.BORDER_CONSTANT, borderValue=0)
