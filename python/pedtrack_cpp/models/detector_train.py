"""Fine-tuning the two-class Mask R-CNN (paper Sec. II-A: COCO -> CityPersons).

Recipe: SGD with momentum and weight decay, a linear learning-rate warm-up followed by cosine
decay to zero (stepped per iteration), gradient-norm clipping, random horizontal flips. Batches
are drawn from one dataset at a time, so a batch of MOTChallenge frames (boxes only,
``MotBoxDataset``) runs with the mask branch switched off (no mask loss) while CityPersons
batches (``CityPersonsDataset``) train all heads. A checkpoint ``last.pt`` is written after
every epoch and can be resumed.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import contextlib
import math
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, Callable, Optional, Union

import torch
from torch.utils.data import Dataset
from torchvision.models.detection import MaskRCNN

from . import _deps
from .defaults import (DETECTOR_BATCH_SIZE, DETECTOR_EPOCHS, DETECTOR_FLIP_PROB, DETECTOR_LR,
                       DETECTOR_MAX_GRAD_NORM, DETECTOR_MOMENTUM, DETECTOR_WARMUP_STEPS,
                       DETECTOR_WEIGHT_DECAY)
from .detector import resolve_device

Target = dict[str, torch.Tensor]
CHECKPOINT_NAME = "last.pt"


@contextlib.contextmanager
def mask_branch_off(model: MaskRCNN) -> Iterator[None]:
    """Temporarily disable the mask branch (torchvision's heads skip it without a mask RoI pool)."""
    heads = model.roi_heads
    saved = heads.mask_roi_pool
    heads.mask_roi_pool = None
    try:
        yield
    finally:
        heads.mask_roi_pool = saved


def detector_loss(model: MaskRCNN, images: Sequence[torch.Tensor], targets: Sequence[Target]
                  ) -> dict[str, torch.Tensor]:
    """torchvision's training losses on one batch (model put in train mode).

    The mask loss is computed only when every target has ``"masks"``; otherwise the mask branch
    is switched off for this batch. Returns the individual losses plus their sum as ``"loss"``.
    """
    model.train()
    with_masks = all("masks" in t for t in targets)
    ctx = contextlib.nullcontext() if with_masks else mask_branch_off(model)
    with ctx:
        losses = model(list(images), [dict(t) for t in targets])
    losses = dict(losses)
    losses["loss"] = sum(losses.values())
    return losses


def hflip(image: torch.Tensor, target: Target) -> tuple[torch.Tensor, Target]:
    """Mirror a 3 x H x W image and its target (boxes, masks) left-right."""
    width = image.shape[-1]
    out = dict(target)
    boxes = target["boxes"].clone()
    boxes[:, [0, 2]] = width - target["boxes"][:, [2, 0]]
    out["boxes"] = boxes
    if "masks" in target:
        out["masks"] = target["masks"].flip(-1)
    return image.flip(-1), out


def warmup_cosine(warmup_steps: int, total_steps: int) -> Callable[[int], float]:
    """Learning-rate factor: linear from 1/(w+1) to 1 over w = ``warmup_steps``, cosine to 0."""

    def factor(step: int) -> float:
        if step < warmup_steps:
            return (step + 1) / (warmup_steps + 1)
        decay = max(total_steps - warmup_steps, 1)
        t = min(step - warmup_steps, decay) / decay
        return 0.5 * (1.0 + math.cos(math.pi * t))

    return factor


def _batches(lengths: Sequence[int], batch_size: int, generator: torch.Generator
             ) -> list[tuple[int, list[int]]]:
    """Shuffled batches (dataset index, item indices), each from a single dataset."""
    batches = []
    for d, n in enumerate(lengths):
        order = torch.randperm(n, generator=generator).tolist()
        batches += [(d, order[i:i + batch_size]) for i in range(0, n, batch_size)]
    perm = torch.randperm(len(batches), generator=generator).tolist()
    return [batches[i] for i in perm]


def finetune_detector(
    model: MaskRCNN,
    datasets: Sequence[Dataset],
    *,
    epochs: int = DETECTOR_EPOCHS,
    batch_size: int = DETECTOR_BATCH_SIZE,
    lr: float = DETECTOR_LR,
    momentum: float = DETECTOR_MOMENTUM,
    weight_decay: float = DETECTOR_WEIGHT_DECAY,
    warmup_steps: int = DETECTOR_WARMUP_STEPS,
    max_grad_norm: Optional[float] = DETECTOR_MAX_GRAD_NORM,
    max_steps: Optional[int] = None,
    flip: bool = True,
    checkpoint_dir: Union[None, str, os.PathLike] = None,
    resume: bool = False,
    device: Union[None, str, torch.device] = None,
    progress: bool = True,
    seed: int = 0,
) -> list[dict[str, float]]:
    """Fine-tune ``model`` (from ``build_detector``) on ``datasets``.

    Args:
        model: two-class Mask R-CNN; trained in place and moved to ``device``.
        datasets: ``CityPersonsDataset`` / ``MotBoxDataset`` (or any dataset of
            ``(image, target)`` in torchvision's detection format); items with masks train the
            mask head, items without do not.
        epochs, batch_size, lr, momentum, weight_decay, warmup_steps: the optimisation (see the
            module docstring); defaults in ``pedtrack_cpp.models.defaults``.
        max_grad_norm: clip the gradient's global L2 norm to this (None: no clipping).
        max_steps: stop after this many optimiser steps in total (default: all epochs).
        flip: random horizontal flips with probability 1/2.
        checkpoint_dir: write ``last.pt`` (model, optimiser, schedule, epoch) there after each
            epoch; ``build_detector(weights=<dir>/last.pt)`` loads the model from it.
        resume: continue from ``checkpoint_dir/last.pt`` when it exists.
        device: see ``detect``. progress: show a tqdm bar. seed: shuffling and flips.

    Returns:
        One dict per epoch run: ``{"epoch": e, "loss": mean total loss, <loss name>: mean}``.
    """
    if epochs < 1 or batch_size < 1:
        raise ValueError(f"epochs and batch_size must be positive, got {epochs} and {batch_size}")
    if not datasets or any(len(d) == 0 for d in datasets):  # type: ignore[arg-type]
        raise ValueError("datasets must be a non-empty list of non-empty datasets")
    if resume and checkpoint_dir is None:
        raise ValueError("resume=True needs checkpoint_dir")
    dev = resolve_device(device)
    model.to(dev)
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = torch.optim.SGD(params, lr=lr, momentum=momentum, weight_decay=weight_decay)
    lengths = [len(d) for d in datasets]  # type: ignore[arg-type]
    per_epoch = sum(math.ceil(n / batch_size) for n in lengths)
    total = epochs * per_epoch if max_steps is None else min(max_steps, epochs * per_epoch)
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, warmup_cosine(warmup_steps, total))
    start_epoch, step = 0, 0
    ckpt_path = Path(checkpoint_dir) / CHECKPOINT_NAME if checkpoint_dir is not None else None
    if resume and ckpt_path is not None and ckpt_path.is_file():
        state = torch.load(ckpt_path, map_location=dev, weights_only=True)
        model.load_state_dict(state["model"])
        optimizer.load_state_dict(state["optimizer"])
        scheduler.load_state_dict(state["scheduler"])
        start_epoch, step = int(state["epoch"]), int(state["step"])
    tqdm = _deps.tqdm().tqdm
    history: list[dict[str, float]] = []
    for epoch in range(start_epoch, epochs):
        if step >= total:
            break
        generator = torch.Generator().manual_seed(seed * 1_000_003 + epoch)
        batches = _batches(lengths, batch_size, generator)
        sums: dict[str, float] = {}
        count = 0
        bar = tqdm(batches, desc=f"detector epoch {epoch + 1}/{epochs}", disable=not progress,
                   leave=False)
        for d, indices in bar:
            if step >= total:
                break
            images, targets = [], []
            for i in indices:
                image, target = datasets[d][i]
                if flip and torch.rand((), generator=generator) < DETECTOR_FLIP_PROB:
                    image, target = hflip(image, target)
                images.append(image.to(dev))
                targets.append({k: v.to(dev) for k, v in target.items()})
            losses = detector_loss(model, images, targets)
            optimizer.zero_grad(set_to_none=True)
            losses["loss"].backward()
            if max_grad_norm is not None:
                torch.nn.utils.clip_grad_norm_(params, max_grad_norm)
            optimizer.step()
            scheduler.step()
            step += 1
            count += 1
            for k, v in losses.items():
                sums[k] = sums.get(k, 0.0) + float(v.detach())
            bar.set_postfix(loss=f"{float(losses['loss'].detach()):.3f}",
                            lr=f"{scheduler.get_last_lr()[0]:.2e}")
        bar.close()
        record: dict[str, float] = {"epoch": float(epoch + 1)}
        record.update({k: v / max(count, 1) for k, v in sums.items()})
        history.append(record)
        if ckpt_path is not None:
            ckpt_path.parent.mkdir(parents=True, exist_ok=True)
            _save({"model": model.state_dict(), "optimizer": optimizer.state_dict(),
                   "scheduler": scheduler.state_dict(), "epoch": epoch + 1, "step": step},
                  ckpt_path)
    return history


def _save(obj: dict[str, Any], path: Path) -> None:
    """Write atomically (a crash mid-write leaves the previous checkpoint intact)."""
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)
