"""Training data for the detector: CityPersons (boxes + masks) and MOTChallenge (boxes only).

Each dataset item is ``(image, target)`` in torchvision's detection format: ``image`` a
3 x H x W float32 tensor in [0, 1] (RGB), ``target`` a dict with ``"boxes"`` (N, 4) float32
(x1, y1, x2, y2) pixels clipped to the image, ``"labels"`` (N,) int64 all 1 (pedestrian), and
for CityPersons ``"masks"`` (N, H, W) uint8 in {0, 1}. MOT targets have no ``"masks"``: the
fine-tuning loop switches the mask loss off for them.

CityPersons layout (Cityscapes format; ``root`` = the folder holding the three trees)::

    root/leftImg8bit/<split>/<city>/<city>_<seq>_<frame>_leftImg8bit.png
    root/gtBboxCityPersons/<split>/<city>/<city>_<seq>_<frame>_gtBboxCityPersons.json
    root/gtFine/<split>/<city>/<city>_<seq>_<frame>_gtFine_polygons.json

``gtBboxCityPersons`` JSON: ``{"imgHeight": H, "imgWidth": W, "objects": [{"label":
"pedestrian", "bbox": [x, y, w, h], "bboxVis": [x, y, w, h], "instanceId": 24003}, ...]}``;
``bbox`` is the full-body box (BB-full), used as the target box. ``gtFine`` polygons JSON:
``{"imgHeight": H, "imgWidth": W, "objects": [{"label": "person", "polygon": [[x, y], ...]},
...]}``. The instance masks follow Cityscapes' instance-image convention: polygons are drawn in
file order (later ones occlude earlier ones) and the k-th (from 0) non-group polygon of an
instance class gets id ``1000 * class_id + k`` (person 24, rider 25, ...), the ``instanceId`` a
CityPersons box refers to. A box whose instance has no pixels gets its visible box ``bboxVis``
filled as mask.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import json
import os
from collections.abc import Sequence as SequenceABC
from pathlib import Path
from typing import Optional, Union

import numpy as np
import torch
from torch.utils.data import Dataset

from . import _deps
from .crops import read_frame
from .defaults import DETECTOR_MIN_BOX_SIDE
from .mot import Sequence

#: Cityscapes label ids of the classes that have instances.
CITYSCAPES_INSTANCE_CLASSES = {
    "person": 24, "rider": 25, "car": 26, "truck": 27, "bus": 28, "caravan": 29, "trailer": 30,
    "train": 31, "motorcycle": 32, "bicycle": 33,
}

Target = dict[str, torch.Tensor]


def _boxes_target(boxes_xywh: np.ndarray, height: int, width: int
                  ) -> tuple[torch.Tensor, np.ndarray]:
    """(x, y, w, h) -> clipped (x1, y1, x2, y2) float32 and the mask of non-degenerate rows."""
    b = np.asarray(boxes_xywh, dtype=np.float64).reshape(-1, 4)
    xyxy = np.stack([b[:, 0], b[:, 1], b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]], axis=1)
    xyxy[:, 0::2] = xyxy[:, 0::2].clip(0, width)
    xyxy[:, 1::2] = xyxy[:, 1::2].clip(0, height)
    side = DETECTOR_MIN_BOX_SIDE
    keep = (xyxy[:, 2] - xyxy[:, 0] >= side) & (xyxy[:, 3] - xyxy[:, 1] >= side)
    return torch.from_numpy(xyxy[keep].astype(np.float32)), keep


def _image_tensor(rgb: np.ndarray) -> torch.Tensor:
    return torch.from_numpy(rgb).permute(2, 0, 1).float().div_(255)


def cityscapes_instance_image(polygons: dict) -> np.ndarray:
    """Rasterise a gtFine polygons JSON to an H x W int32 instance-id image (0: no instance)."""
    cv2 = _deps.cv2()
    height, width = int(polygons["imgHeight"]), int(polygons["imgWidth"])
    canvas = np.zeros((height, width), dtype=np.int32)
    counters: dict[str, int] = {}
    for obj in polygons.get("objects", []):
        if obj.get("deleted"):
            continue
        label = str(obj.get("label", ""))
        group = label.endswith("group")
        name = label[: -len("group")] if group else label
        value = 0
        if name in CITYSCAPES_INSTANCE_CLASSES and not group:
            k = counters.get(name, 0)
            counters[name] = k + 1
            value = 1000 * CITYSCAPES_INSTANCE_CLASSES[name] + k
        points = np.round(np.asarray(obj["polygon"], dtype=np.float64)).astype(np.int32)
        if points.ndim == 2 and points.shape[0] >= 3:
            cv2.fillPoly(canvas, [points.reshape(-1, 1, 2)], int(value))
    return canvas


class CityPersonsDataset(Dataset):
    """CityPersons images with full-body boxes and Cityscapes instance masks.

    Args:
        root: folder holding ``leftImg8bit/``, ``gtBboxCityPersons/`` and ``gtFine/`` (see the
            module docstring for the layout and formats).
        split: ``"train"``, ``"val"`` or another sub-folder name.
        labels: CityPersons labels used as pedestrians (default only ``"pedestrian"``; others
            such as ``"rider"`` or ``"ignore"`` are left out).
        masks: read the gtFine polygons for instance masks (required for the mask loss).
        skip_empty: leave out images without any pedestrian box.
    """

    def __init__(self, root: Union[str, os.PathLike], *, split: str = "train",
                 labels: SequenceABC[str] = ("pedestrian",), masks: bool = True,
                 skip_empty: bool = True) -> None:
        self.root = Path(root)
        self.split = split
        self.labels = tuple(labels)
        self.masks = masks
        box_dir = self.root / "gtBboxCityPersons" / split
        if not box_dir.is_dir():
            raise FileNotFoundError(f"{box_dir}: CityPersons box annotations not found (expected "
                                    f"root/gtBboxCityPersons/{split}/<city>/*.json)")
        self.items: list[tuple[Path, Path, Optional[Path]]] = []
        for box_file in sorted(box_dir.glob("*/*_gtBboxCityPersons.json")):
            stem = box_file.name[: -len("_gtBboxCityPersons.json")]
            city = box_file.parent.name
            image = self.root / "leftImg8bit" / split / city / f"{stem}_leftImg8bit.png"
            poly = self.root / "gtFine" / split / city / f"{stem}_gtFine_polygons.json"
            if skip_empty and not self._objects(box_file):
                continue
            self.items.append((image, box_file, poly if masks else None))
        if not self.items:
            raise ValueError(f"{box_dir}: no CityPersons annotation with labels {self.labels}")

    def _objects(self, box_file: Path) -> list[dict]:
        with open(box_file) as f:
            data = json.load(f)
        return [o for o in data.get("objects", []) if o.get("label") in self.labels]

    def __len__(self) -> int:
        return len(self.items)

    def __getitem__(self, index: int) -> tuple[torch.Tensor, Target]:
        image_path, box_file, poly_file = self.items[index]
        rgb = read_frame(image_path)
        height, width = rgb.shape[:2]
        objects = self._objects(box_file)
        boxes, keep = _boxes_target(np.array([o["bbox"] for o in objects]).reshape(-1, 4),
                                    height, width)
        target: Target = {"boxes": boxes, "labels": torch.ones(len(boxes), dtype=torch.int64)}
        if poly_file is not None:
            if not poly_file.is_file():
                raise FileNotFoundError(f"{poly_file}: gtFine polygons for the masks not found "
                                        f"(or build the dataset with masks=False)")
            with open(poly_file) as f:
                instances = cityscapes_instance_image(json.load(f))
            if instances.shape != (height, width):
                raise ValueError(f"{poly_file}: polygons are {instances.shape[1]} x "
                                 f"{instances.shape[0]} but the image is {width} x {height}")
            masks = np.zeros((len(boxes), height, width), dtype=np.uint8)
            for row, obj in enumerate(o for o, k in zip(objects, keep) if k):
                m = instances == int(obj.get("instanceId", -1))
                if not m.any():
                    x, y, w, h = (int(round(v)) for v in obj.get("bboxVis", obj["bbox"]))
                    m = np.zeros((height, width), dtype=bool)
                    m[max(y, 0):max(y + h, 0), max(x, 0):max(x + w, 0)] = True
                masks[row] = m
            target["masks"] = torch.from_numpy(masks)
        return _image_tensor(rgb), target


class MotBoxDataset(Dataset):
    """MOTChallenge frames with ground-truth pedestrian boxes only (no masks).

    Boxes are the considered class-1 rows of ``gt.txt`` with visibility >= ``min_visibility``
    (MOT16/17 conventions, see ``pedtrack_cpp.models.mot``). ``frames`` picks frame numbers
    (default: every frame whose image exists).
    """

    def __init__(self, sequence: Sequence, *, frames: Optional[SequenceABC[int]] = None,
                 min_visibility: float = 0.0) -> None:
        self.sequence = sequence
        rows = sequence.gt.pedestrians(min_visibility=min_visibility)
        self.gt = sequence.gt.subset(rows)
        available = sequence.available_frames()
        self.frames = [int(f) for f in (available if frames is None else frames)]
        missing = sorted(set(self.frames) - set(int(f) for f in available))
        if missing:
            raise FileNotFoundError(f"{sequence.frame_path(missing[0])}: frame image not found")

    def __len__(self) -> int:
        return len(self.frames)

    def __getitem__(self, index: int) -> tuple[torch.Tensor, Target]:
        frame = self.frames[index]
        rgb = read_frame(self.sequence.frame_path(frame))
        height, width = rgb.shape[:2]
        boxes, _ = _boxes_target(self.gt.boxes[self.gt.frames == frame], height, width)
        return _image_tensor(rgb), {"boxes": boxes,
                                    "labels": torch.ones(len(boxes), dtype=torch.int64)}
