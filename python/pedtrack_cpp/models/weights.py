"""Finding and loading checkpoints without surprise downloads.

A weight source is one of

* ``None``: no weights (random initialisation);
* a keyword naming torchvision weights (``"coco"`` for the detector, ``"imagenet"`` for the
  backbones) or the torchvision weight enum itself. These are read from the torch hub cache
  (``<torch.hub.get_dir()>/checkpoints/<file name of the enum's URL>``, where torchvision puts
  them) and downloaded only when the caller passes ``allow_download=True``;
* a path to a local file holding a state dict, or a pedtrack training checkpoint (a dict with a
  ``"model"`` state dict, as written by the training loops here).

A missing file raises FileNotFoundError naming the path and how to obtain the file.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Union
from urllib.parse import urlparse

import torch
from torchvision.models._api import WeightsEnum

WeightSource = Union[None, str, os.PathLike, WeightsEnum]


def hub_cache_path(weights: WeightsEnum) -> Path:
    """Where torchvision caches ``weights``: ``<torch hub dir>/checkpoints/<url file name>``."""
    name = os.path.basename(urlparse(weights.url).path)
    return Path(torch.hub.get_dir()) / "checkpoints" / name


def _load_file(path: Path) -> dict[str, torch.Tensor]:
    obj: Any = torch.load(path, map_location="cpu", weights_only=True)
    if isinstance(obj, Mapping) and "model" in obj and isinstance(obj["model"], Mapping):
        obj = obj["model"]
    if not isinstance(obj, Mapping) or not all(isinstance(v, torch.Tensor) for v in obj.values()):
        raise ValueError(f"{path}: expected a state dict (str -> tensor) or a checkpoint with a "
                         f"'model' state dict, got {type(obj).__name__}")
    return dict(obj)


def load_state_dict(
    source: WeightSource,
    *,
    keywords: Mapping[str, WeightsEnum],
    allow_download: bool = False,
    progress: bool = True,
) -> dict[str, torch.Tensor] | None:
    """Resolve ``source`` (see the module docstring) to a CPU state dict, or None for ``None``.

    ``keywords`` maps the accepted keyword strings to torchvision weight enums, e.g.
    ``{"coco": MaskRCNN_ResNet50_FPN_Weights.COCO_V1}``. A string that is not a keyword is a path.
    """
    if source is None:
        return None
    enum: WeightsEnum | None = None
    if isinstance(source, WeightsEnum):
        enum = source
    elif isinstance(source, str) and source in keywords:
        enum = keywords[source]
    if enum is not None:
        cached = hub_cache_path(enum)
        if cached.is_file():
            return _load_file(cached)
        if allow_download:
            return dict(enum.get_state_dict(progress=progress, check_hash=True))
        raise FileNotFoundError(
            f"{cached}: torchvision weights {enum} are not in the torch hub cache; download them "
            f"once with allow_download=True (CLI: --download), or fetch {enum.url} into "
            f"{cached.parent}/, or pass the path of a local copy")
    if not isinstance(source, (str, os.PathLike)):
        raise TypeError(f"weights must be None, a keyword {sorted(keywords)}, a torchvision "
                        f"weight enum or a path, got {type(source).__name__}")
    path = Path(source)
    if not path.is_file():
        hints = ", ".join(f"'{k}' ({v.url})" for k, v in keywords.items())
        raise FileNotFoundError(
            f"{path}: weight file not found; pass an existing state-dict or checkpoint file "
            f"(written by torch.save, e.g. by pedtrack's training commands) or one of the "
            f"keywords {hints}")
    return _load_file(path)
