"""Correspondence embedding (paper Sec. II-B, Table III).

Architecture, for an RGB crop x of 224 x 96 pixels (H x W) and a segmentation mask M_S:

    F = RB_k(...RB_1(maxpool(relu(bn1(conv1(normalise(x))))))     ResNet-18 trunk, k blocks
    G = W * F + b                                                1 x 1 convolution to D = 64
    e = GAP(G . resize(M_S)) = 1/(h w) sum_{u,v} G[:, u, v] M[u, v]
    embedding = e / ||e||_2

``normalise`` subtracts the ImageNet mean and divides by its standard deviation (constant
buffers, not parameters). The mask is resized to the h x w feature map by area averaging and
multiplied with the features after the 1 x 1 convolution (``mask_mode="features"``, the paper's
best variant), or resized to the input and multiplied with the normalised crop (``"input"``:
masked-out pixels become the ImageNet mean colour), or ignored (``None``).

Masked average: e divides by the feature map's area h w, as the paper's "multiply, then global
average pooling". Dividing by the mask's sum instead (a mask-weighted mean) changes e only by the
positive factor h w / sum(M), which the L2 normalisation removes, so both give the same embedding
(an all-zero mask gives the zero vector either way, kept finite by the normalisation's epsilon).

Parameter counts with D = 64 (1 x 1 convolution with bias), matching the paper's Table III:
1 block 161,664; 2 blocks 691,328; 3 blocks 2,799,232; 4 blocks 11,209,344.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import os
from collections import OrderedDict
from typing import Optional, Union

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn
from torchvision.models import ResNet18_Weights, resnet18

from .defaults import CROP_SIZE, EMBED_BATCH_SIZE, EMBEDDING_BLOCKS, EMBEDDING_DIM
from .weights import WeightSource, load_state_dict

_KEYWORDS = {"imagenet": ResNet18_Weights.IMAGENET1K_V1}
_BLOCK_CHANNELS = {1: 64, 2: 128, 3: 256, 4: 512}
MASK_MODES = ("features", "input", None)
IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


class EmbeddingNet(nn.Module):
    """ResNet-18 trunk (conv1 ... RB_k), 1 x 1 convolution, masking, GAP, L2 normalisation.

    Args:
        blocks: residual blocks kept (1-4; the paper's model uses 2).
        mask_mode: ``"features"`` (default), ``"input"`` or None (see the module docstring).
        embedding_dim: output dimension D (paper: 64).

    Attributes:
        trunk: the ResNet-18 layers (``conv1, bn1, relu, maxpool, layer1 ... layer<blocks>``,
            named as in torchvision so its state dicts load).
        head: the 1 x 1 convolution to D channels.

    Forward: ``crops`` (B, 3, H, W) float RGB in [0, 1] (any H x W; the paper uses 224 x 96),
    ``masks`` (B, h, w) or (B, 1, h, w) float in [0, 1] of any size (e.g. Mask R-CNN's 28 x 28
    RoI masks) or None for no masking -> (B, D) float unit vectors.
    """

    def __init__(self, *, blocks: int = EMBEDDING_BLOCKS, mask_mode: Optional[str] = "features",
                 embedding_dim: int = EMBEDDING_DIM) -> None:
        super().__init__()
        if blocks not in _BLOCK_CHANNELS:
            raise ValueError(f"blocks must be 1, 2, 3 or 4, got {blocks}")
        if mask_mode not in MASK_MODES:
            raise ValueError(f"mask_mode must be 'features', 'input' or None, got {mask_mode!r}")
        if embedding_dim < 1:
            raise ValueError(f"embedding_dim must be positive, got {embedding_dim}")
        self.blocks = blocks
        self.mask_mode = mask_mode
        self.embedding_dim = embedding_dim
        base = resnet18(weights=None)
        names = ["conv1", "bn1", "relu", "maxpool"] + [f"layer{i}" for i in range(1, blocks + 1)]
        self.trunk = nn.Sequential(OrderedDict((n, getattr(base, n)) for n in names))
        self.head = nn.Conv2d(_BLOCK_CHANNELS[blocks], embedding_dim, kernel_size=1, bias=True)
        self.register_buffer("mean", torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1),
                             persistent=False)
        self.register_buffer("std", torch.tensor(IMAGENET_STD).view(1, 3, 1, 1), persistent=False)

    def feature_map(self, crops: torch.Tensor, masks: Optional[torch.Tensor] = None
                    ) -> torch.Tensor:
        """G . resize(M): the masked (B, D, h, w) map whose spatial mean is the unnormalised e."""
        if crops.ndim != 4 or crops.shape[1] != 3:
            raise ValueError(f"crops must be B x 3 x H x W, got {tuple(crops.shape)}")
        x = (crops - self.mean) / self.std
        m = None if masks is None or self.mask_mode is None else _as_mask(masks, crops.shape[0])
        if m is not None and self.mask_mode == "input":
            x = x * F.interpolate(m.to(x.dtype), size=x.shape[-2:], mode="bilinear",
                                  align_corners=False)
        g = self.head(self.trunk(x))
        if m is not None and self.mask_mode == "features":
            g = g * F.interpolate(m.to(g.dtype), size=g.shape[-2:], mode="area")
        return g

    def forward(self, crops: torch.Tensor, masks: Optional[torch.Tensor] = None) -> torch.Tensor:
        e = self.feature_map(crops, masks).mean(dim=(2, 3))
        return F.normalize(e, p=2.0, dim=1, eps=1e-12)


def _as_mask(masks: torch.Tensor, batch: int) -> torch.Tensor:
    if masks.ndim == 3:
        masks = masks[:, None]
    if masks.ndim != 4 or masks.shape[1] != 1 or masks.shape[0] != batch:
        raise ValueError(f"masks must be B x h x w or B x 1 x h x w with B = {batch}, got "
                         f"{tuple(masks.shape)}")
    return masks


def build_embedding_net(
    *,
    weights: WeightSource = None,
    weights_trunk: WeightSource = None,
    allow_download: bool = False,
    progress: bool = True,
    blocks: int = EMBEDDING_BLOCKS,
    mask_mode: Optional[str] = "features",
    embedding_dim: int = EMBEDDING_DIM,
) -> EmbeddingNet:
    """Build an ``EmbeddingNet`` and load weights; nothing is downloaded unless asked.

    Args:
        weights: None or a path to a whole-model state dict / checkpoint (``train_embedding``'s
            ``best.pt`` / ``last.pt``); its tensors must match the architecture exactly.
        weights_trunk: None, ``"imagenet"`` (torchvision's ``ResNet18_Weights.IMAGENET1K_V1``
            from the torch hub cache), or a path to a ResNet-18 state dict; only the layers of
            the trunk are taken (``fc`` and the dropped blocks are ignored). Not with ``weights``.
        allow_download: download the ImageNet weights when they are not cached.
        blocks, mask_mode, embedding_dim: see ``EmbeddingNet``.
    """
    if weights is not None and weights_trunk is not None:
        raise ValueError("pass either weights or weights_trunk, not both")
    net = EmbeddingNet(blocks=blocks, mask_mode=mask_mode, embedding_dim=embedding_dim)
    state = load_state_dict(weights, keywords={}, allow_download=allow_download,
                            progress=progress)
    if state is not None:
        net.load_state_dict(state, strict=True)
    trunk_state = load_state_dict(weights_trunk, keywords=_KEYWORDS,
                                  allow_download=allow_download, progress=progress)
    if trunk_state is not None:
        load_trunk(net, trunk_state)
    return net


def embedding_from_checkpoint(path: Union[str, os.PathLike]) -> EmbeddingNet:
    """Rebuild the model saved by ``train_embedding`` (``best.pt`` / ``last.pt``), using the
    architecture recorded in the checkpoint's ``config``."""
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: embedding checkpoint not found; train one with "
                                f"`pedtrack train-embedding --out DIR` (writes DIR/best.pt)")
    obj = torch.load(path, map_location="cpu", weights_only=True)
    config = obj.get("config", {}) if isinstance(obj, dict) else {}
    mode = config.get("mask_mode", "features")
    return build_embedding_net(weights=path, blocks=int(config.get("blocks", EMBEDDING_BLOCKS)),
                               mask_mode=None if mode == "none" else mode,
                               embedding_dim=int(config.get("embedding_dim", EMBEDDING_DIM)))


def load_trunk(net: EmbeddingNet, resnet18_state: dict[str, torch.Tensor]) -> None:
    """Copy the trunk's layers from a torchvision ResNet-18 state dict (extra keys ignored)."""
    wanted = net.trunk.state_dict().keys()
    missing = [k for k in wanted if k not in resnet18_state]
    if missing:
        raise ValueError(f"ResNet-18 state dict lacks {len(missing)} trunk tensors, e.g. "
                         f"'{missing[0]}'")
    net.trunk.load_state_dict({k: resnet18_state[k] for k in wanted}, strict=True)


def embed_boxes(
    net: EmbeddingNet,
    frame: np.ndarray,
    boxes_xyxy: np.ndarray,
    masks: Optional[np.ndarray] = None,
    *,
    bgr: bool = False,
    device: Union[None, str, torch.device] = None,
    batch_size: int = EMBED_BATCH_SIZE,
) -> np.ndarray:
    """Correspondence embeddings of N boxes of one frame, e.g. a detector's output.

    Args:
        net: the embedding model (put in eval mode and moved to ``device``).
        frame: H x W x 3 uint8, RGB (BGR with ``bgr=True``).
        boxes_xyxy: (N, 4) (x1, y1, x2, y2) pixels, as ``Detections.boxes``.
        masks: None, or (N, h, w) masks over each box in [0, 1], as ``Detections.masks``
            (28 x 28 RoI masks: they cover the box, as the 224 x 96 crop does).

    Returns:
        (N, D) float32 unit vectors; each box is cropped and resized to 224 x 96 first.
    """
    from .crops import crop_and_resize
    from .detector import resolve_device

    frame = np.asarray(frame)
    if frame.ndim != 3 or frame.shape[2] != 3 or frame.dtype != np.uint8:
        raise ValueError(f"frame must be an H x W x 3 uint8 array, got shape {frame.shape} and "
                         f"dtype {frame.dtype}")
    if bgr:
        frame = np.ascontiguousarray(frame[:, :, ::-1])
    boxes = np.asarray(boxes_xyxy, dtype=np.float64).reshape(-1, 4)
    if masks is not None and len(masks) != len(boxes):
        raise ValueError(f"masks must have one mask per box ({len(boxes)}), got {len(masks)}")
    dev = resolve_device(device)
    net.eval().to(dev)
    crops = np.stack([crop_and_resize(frame, np.array([x1, y1, x2 - x1, y2 - y1]))
                      for x1, y1, x2, y2 in boxes]) if len(boxes) else None
    out = [np.zeros((0, net.embedding_dim), np.float32)]
    with torch.inference_mode():
        for i in range(0, len(boxes), batch_size):
            x = crops_to_tensor(crops[i:i + batch_size], device=dev)
            m = None if masks is None else torch.as_tensor(
                np.asarray(masks[i:i + batch_size], dtype=np.float32), device=dev)
            out.append(net(x, m).float().cpu().numpy())
    return np.concatenate(out)


def crops_to_tensor(crops, *, device: Union[None, str, torch.device] = None) -> torch.Tensor:
    """(B, H, W, 3) uint8 RGB crops (NumPy or torch) -> (B, 3, H, W) float32 in [0, 1]."""
    t = torch.as_tensor(crops)
    if t.ndim != 4 or t.shape[-1] != 3:
        raise ValueError(f"crops must be B x H x W x 3, got {tuple(t.shape)}")
    return t.to(device).permute(0, 3, 1, 2).float().div_(255)


__all__ = ["CROP_SIZE", "EmbeddingNet", "build_embedding_net", "crops_to_tensor",
           "embed_boxes", "embedding_from_checkpoint", "load_trunk"]
