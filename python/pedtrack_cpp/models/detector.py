"""Pedestrian detector: torchvision's Mask R-CNN ResNet-50 FPN with two classes.

Paper (Bicanic et al., Sec. II-A "Pedestrian detection"): the multi-class COCO Mask R-CNN is
adapted to two outputs, background and pedestrian, by slicing the last layers of the box
classifier, the box regressor and the mask predictor down to the rows of the COCO classes
background (index 0) and person (index 1), and is then fine-tuned on CityPersons
(``detector_train.finetune_detector``). Class-dependent weights of torchvision's heads:

====================================================  ===============  =====================
parameter                                             COCO shape       rows kept
====================================================  ===============  =====================
``roi_heads.box_predictor.cls_score.{weight,bias}``    (91, 1024), 91   0, 1
``roi_heads.box_predictor.bbox_pred.{weight,bias}``    (364, 1024), 364 0..3 and 4..7 (4 per class)
``roi_heads.mask_predictor.mask_fcn_logits.*``         (91, 256, 1, 1)  0, 1
====================================================  ===============  =====================

Nothing is downloaded unless asked: see ``weights`` for where weights are looked up.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Optional, Union

import numpy as np
import torch
from torch import nn
from torchvision.models import ResNet50_Weights
from torchvision.models.detection import MaskRCNN, MaskRCNN_ResNet50_FPN_Weights
from torchvision.models.detection.backbone_utils import resnet_fpn_backbone
from torchvision.ops import misc as misc_ops

from .defaults import (COCO_PERSON_INDEX, DETECT_BATCH_SIZE, DETECTOR_TRAINABLE_LAYERS_PRETRAINED,
                       DETECTOR_TRAINABLE_LAYERS_SCRATCH)
from .weights import WeightSource, load_state_dict

NUM_CLASSES = 2
"""Background and pedestrian."""

_DETECTOR_KEYWORDS = {"coco": MaskRCNN_ResNet50_FPN_Weights.COCO_V1}
_BACKBONE_KEYWORDS = {"imagenet": ResNet50_Weights.IMAGENET1K_V1}

#: Class-dependent parameters and the number of rows each class owns in them.
CLASS_DEPENDENT_PARAMETERS: dict[str, int] = {
    "roi_heads.box_predictor.cls_score.weight": 1,
    "roi_heads.box_predictor.cls_score.bias": 1,
    "roi_heads.box_predictor.bbox_pred.weight": 4,
    "roi_heads.box_predictor.bbox_pred.bias": 4,
    "roi_heads.mask_predictor.mask_fcn_logits.weight": 1,
    "roi_heads.mask_predictor.mask_fcn_logits.bias": 1,
}


def coco_to_pedestrian(
    state_dict: Mapping[str, torch.Tensor],
    *,
    classes: Sequence[int] = (0, COCO_PERSON_INDEX),
) -> dict[str, torch.Tensor]:
    """Slice a multi-class Mask R-CNN state dict down to ``classes`` (default background, person).

    Every class-dependent parameter (``CLASS_DEPENDENT_PARAMETERS``) keeps, in this order, the
    rows of the given classes exactly (the box regressor has 4 rows per class: dx, dy, dw, dh);
    every other entry is passed through unchanged. Returns a new dict; the input is not modified.
    Raises ValueError when a class-dependent key is missing or the class counts disagree.
    """
    out = dict(state_dict)
    num_classes = None
    for key, rows_per_class in CLASS_DEPENDENT_PARAMETERS.items():
        if key not in state_dict:
            raise ValueError(f"state dict lacks the class-dependent parameter '{key}'")
        rows = state_dict[key].shape[0]
        if rows % rows_per_class != 0:
            raise ValueError(f"'{key}' must have a multiple of {rows_per_class} rows, got {rows}")
        n = rows // rows_per_class
        if num_classes is None:
            num_classes = n
        elif n != num_classes:
            raise ValueError(f"'{key}' holds {n} classes but earlier parameters hold {num_classes}")
    assert num_classes is not None
    for c in classes:
        if not 0 <= c < num_classes:
            raise ValueError(f"class index must be in [0, {num_classes}), got {c}")
    for key, rows_per_class in CLASS_DEPENDENT_PARAMETERS.items():
        index = torch.tensor(
            [c * rows_per_class + k for c in classes for k in range(rows_per_class)])
        out[key] = state_dict[key].index_select(0, index).clone()
    return out


def _num_classes_in(state_dict: Mapping[str, torch.Tensor]) -> int | None:
    w = state_dict.get("roi_heads.box_predictor.cls_score.weight")
    return None if w is None else int(w.shape[0])


def build_detector(
    *,
    weights: WeightSource = None,
    weights_backbone: WeightSource = None,
    allow_download: bool = False,
    progress: bool = True,
    trainable_backbone_layers: Optional[int] = None,
    **kwargs: Any,
) -> MaskRCNN:
    """Build a two-class (background, pedestrian) Mask R-CNN ResNet-50 FPN.

    Args:
        weights: None (random initialisation, the default); ``"coco"`` for torchvision's
            ``MaskRCNN_ResNet50_FPN_Weights.COCO_V1`` sliced to background and person with
            ``coco_to_pedestrian``; or a path to a state dict / pedtrack checkpoint, either
            two-class (e.g. from ``finetune_detector``) or 91-class COCO (sliced likewise).
        weights_backbone: None or ``"imagenet"`` (``ResNet50_Weights.IMAGENET1K_V1``) or a path
            to a ResNet-50 state dict; used only when ``weights`` is None.
        allow_download: download torchvision weights missing from the torch hub cache.
            Without it a missing file raises FileNotFoundError naming the path.
        progress: show the download progress bar.
        trainable_backbone_layers: ResNet stages left trainable (0-5), counted from the last;
            default 3 with pretrained weights, 5 without (as torchvision).
        **kwargs: passed to ``torchvision.models.detection.MaskRCNN`` (``min_size``,
            ``max_size``, ``box_detections_per_img``, ...).

    As in torchvision, the backbone uses frozen batch norm when any weights are loaded and
    ordinary batch norm when training from scratch.
    """
    if "num_classes" in kwargs:
        raise TypeError("build_detector always builds two classes; do not pass num_classes")
    if weights is not None and weights_backbone is not None:
        raise ValueError("pass either weights or weights_backbone, not both")
    state = load_state_dict(weights, keywords=_DETECTOR_KEYWORDS, allow_download=allow_download,
                            progress=progress)
    backbone_state = load_state_dict(weights_backbone, keywords=_BACKBONE_KEYWORDS,
                                     allow_download=allow_download, progress=progress)
    pretrained = state is not None or backbone_state is not None
    if trainable_backbone_layers is None:
        trainable_backbone_layers = (DETECTOR_TRAINABLE_LAYERS_PRETRAINED if pretrained
                                     else DETECTOR_TRAINABLE_LAYERS_SCRATCH)
    if not 0 <= trainable_backbone_layers <= 5:
        raise ValueError(f"trainable_backbone_layers must be in [0, 5], got "
                         f"{trainable_backbone_layers}")
    norm_layer = misc_ops.FrozenBatchNorm2d if pretrained else nn.BatchNorm2d
    backbone = resnet_fpn_backbone(backbone_name="resnet50", weights=None, norm_layer=norm_layer,
                                   trainable_layers=trainable_backbone_layers)
    if backbone_state is not None:
        backbone_state = {k: v for k, v in backbone_state.items() if not k.startswith("fc.")}
        backbone.body.load_state_dict(backbone_state, strict=True)
    model = MaskRCNN(backbone, num_classes=NUM_CLASSES, **kwargs)
    if state is not None:
        if _num_classes_in(state) != NUM_CLASSES:
            state = coco_to_pedestrian(state)
        model.load_state_dict(state, strict=True)
    return model


@dataclass
class Detections:
    """Pedestrian detections in one frame (N detections, frame of H x W pixels).

    Attributes:
        boxes: (N, 4) float32, (x1, y1, x2, y2) in pixels of the input frame.
        scores: (N,) float32 confidences in [0, 1], descending.
        masks: (N, 28, 28) float32 foreground probabilities over each box (RoI coordinates:
            row 0 is the box's top edge, column 0 its left edge), as the mask head predicts them.
        frame_masks: (N, H, W) float32 probabilities pasted into the frame, or None unless
            requested with ``full_masks=True``.
    """

    boxes: np.ndarray
    scores: np.ndarray
    masks: np.ndarray
    frame_masks: Optional[np.ndarray] = None


def resolve_device(device: Union[None, str, torch.device]) -> torch.device:
    """``None`` -> CUDA when available else CPU; a CUDA request without CUDA -> ValueError."""
    if device is None:
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError) as exc:
        raise ValueError(f"device must be 'cpu', 'cuda' or 'cuda:<index>', got {device!r}") from exc
    if dev.type == "cuda" and not torch.cuda.is_available():
        raise ValueError(f"device {device!r} requested but CUDA is not available")
    return dev


def frames_to_tensors(frames: Union[np.ndarray, Sequence[np.ndarray]], *, bgr: bool = False
                      ) -> list[torch.Tensor]:
    """H x W x 3 uint8 frames (RGB; BGR with ``bgr=True``) -> 3 x H x W float32 in [0, 1]."""
    if isinstance(frames, np.ndarray) and frames.ndim == 3:
        raise ValueError(f"frames must be a batch (B x H x W x 3 array or a sequence of "
                         f"H x W x 3 arrays), got one array of shape {frames.shape}")
    out = []
    for i, frame in enumerate(frames):
        frame = np.asarray(frame)
        if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
            raise ValueError(f"frame {i} must be an H x W x 3 uint8 array, got shape "
                             f"{frame.shape} and dtype {frame.dtype}")
        if bgr:
            frame = frame[:, :, ::-1]
        out.append(torch.from_numpy(np.ascontiguousarray(frame)).permute(2, 0, 1).float() / 255)
    return out


def default_score_threshold() -> float:
    """The C++ configuration's detection threshold, ``DetectionConfig().score_threshold``."""
    from .. import DetectionConfig

    return float(DetectionConfig().score_threshold)


def detect(
    model: MaskRCNN,
    frames: Union[np.ndarray, Sequence[np.ndarray]],
    *,
    score_threshold: Optional[float] = None,
    bgr: bool = False,
    full_masks: bool = False,
    device: Union[None, str, torch.device] = None,
    batch_size: int = DETECT_BATCH_SIZE,
) -> list[Detections]:
    """Detect pedestrians in a batch of frames.

    Args:
        model: a two-class Mask R-CNN from ``build_detector``; it is put in eval mode and moved
            to ``device`` (in place).
        frames: B frames, each H x W x 3 uint8 (sizes may differ): a B x H x W x 3 array or a
            sequence of arrays. Colour order RGB; pass ``bgr=True`` for OpenCV (``cv2.imread``)
            frames.
        score_threshold: keep detections scoring at least this; default
            ``pedtrack_cpp.DetectionConfig().score_threshold``.
        full_masks: also paste the masks into the frames (``Detections.frame_masks``).
        device: "cpu", "cuda", "cuda:1", a torch.device, or None for CUDA when available.
        batch_size: frames per forward pass.

    Returns:
        One ``Detections`` per frame, in order. Runs under ``torch.inference_mode``.
    """
    if score_threshold is None:
        score_threshold = default_score_threshold()
    if not 0.0 <= score_threshold <= 1.0:
        raise ValueError(f"score_threshold must be in [0, 1], got {score_threshold}")
    if batch_size < 1:
        raise ValueError(f"batch_size must be positive, got {batch_size}")
    dev = resolve_device(device)
    tensors = frames_to_tensors(frames, bgr=bgr)
    model.eval().to(dev)
    heads = model.roi_heads
    saved_thresh = heads.score_thresh
    # The heads drop float32 scores <= score_thresh before running the mask head; to keep
    # scores equal to t as well, pass the float32 number just below t.
    heads.score_thresh = float(np.nextafter(np.float32(score_threshold), np.float32(-np.inf)))
    results: list[Detections] = []
    try:
        with torch.inference_mode():
            for start in range(0, len(tensors), batch_size):
                batch = [t.to(dev) for t in tensors[start:start + batch_size]]
                results.extend(_detect_batch(model, batch, score_threshold, full_masks))
    finally:
        heads.score_thresh = saved_thresh
    return results


def _detect_batch(model: MaskRCNN, batch: list[torch.Tensor], score_threshold: float,
                  full_masks: bool) -> list[Detections]:
    original_sizes = [(int(t.shape[-2]), int(t.shape[-1])) for t in batch]
    images, _ = model.transform(batch)
    features = model.backbone(images.tensors)
    proposals, _ = model.rpn(images, features)
    detections, _ = model.roi_heads(features, proposals, images.image_sizes)
    roi_masks = [d["masks"][:, 0] for d in detections]  # (N, 28, 28) before pasting
    if not full_masks:
        detections = [{"boxes": d["boxes"], "scores": d["scores"]} for d in detections]
    detections = model.transform.postprocess(detections, images.image_sizes, original_sizes)
    out = []
    for d, roi in zip(detections, roi_masks):
        keep = d["scores"] >= score_threshold
        out.append(Detections(
            boxes=d["boxes"][keep].float().cpu().numpy(),
            scores=d["scores"][keep].float().cpu().numpy(),
            masks=roi[keep].float().cpu().numpy(),
            frame_masks=d["masks"][keep][:, 0].float().cpu().numpy() if full_masks else None,
        ))
    return out
