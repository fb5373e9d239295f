"""Torch models of pedtrack: the pedestrian detector and the correspondence embedding.

Needs the ``models`` extra (``pip install 'pedtrack-cpp[models]'``: torch, torchvision, OpenCV,
tqdm). ``import pedtrack_cpp`` never imports this package, and this package imports torch only
when one of its models or functions is first used.

Detector (paper Sec. II-A): ``build_detector`` (two-class Mask R-CNN ResNet-50 FPN),
``coco_to_pedestrian`` (COCO head slicing), ``detect`` (frames -> ``Detections``),
``finetune_detector`` on ``CityPersonsDataset`` and ``MotBoxDataset``.

Correspondence embedding (Sec. II-B, II-C): ``EmbeddingNet`` / ``build_embedding_net``,
``embed_boxes`` (detections -> embeddings), ``angular_loss``, ``TripletSampler``,
``train_embedding``, ``evaluate_embedding``.
Defaults (crop size, loss and optimiser settings) are in ``pedtrack_cpp.models.defaults``.
"""

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # the lazy exports below, for type checkers
    from .crops import crop_and_resize, read_frame
    from .detector import (Detections, build_detector, coco_to_pedestrian,
                           default_score_threshold, detect)
    from .detector_data import CityPersonsDataset, MotBoxDataset
    from .detector_train import detector_loss, finetune_detector
    from .embedding import (EmbeddingNet, build_embedding_net, embed_boxes,
                            embedding_from_checkpoint)
    from .embedding_eval import EmbeddingEvaluation, evaluate_embedding, roc_auc
    from .embedding_train import CropBank, train_embedding, validation_loss
    from .losses import angular_loss
    from .mot import GroundTruth, Sequence, load_sequence, read_gt
    from .sampler import BoxRef, Triplet, TripletSampler

# Exports are loaded on first use (PEP 562), so that registering the CLI subcommands
# (``cli.add_subcommands``) and reading ``defaults`` work without torch; using a model without
# torch raises ImportError naming the extra to install.
_EXPORTS = {
    "crop_and_resize": "crops",
    "read_frame": "crops",
    "Detections": "detector",
    "build_detector": "detector",
    "coco_to_pedestrian": "detector",
    "detect": "detector",
    "default_score_threshold": "detector",
    "CityPersonsDataset": "detector_data",
    "MotBoxDataset": "detector_data",
    "detector_loss": "detector_train",
    "finetune_detector": "detector_train",
    "EmbeddingNet": "embedding",
    "build_embedding_net": "embedding",
    "embedding_from_checkpoint": "embedding",
    "embed_boxes": "embedding",
    "EmbeddingEvaluation": "embedding_eval",
    "evaluate_embedding": "embedding_eval",
    "roc_auc": "embedding_eval",
    "CropBank": "embedding_train",
    "train_embedding": "embedding_train",
    "validation_loss": "embedding_train",
    "angular_loss": "losses",
    "GroundTruth": "mot",
    "Sequence": "mot",
    "load_sequence": "mot",
    "read_gt": "mot",
    "BoxRef": "sampler",
    "Triplet": "sampler",
    "TripletSampler": "sampler",
}


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))


__all__ = sorted(_EXPORTS)
