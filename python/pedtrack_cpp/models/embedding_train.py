"""Training the correspondence embedding (paper Sec. II-C).

Adam with a fixed learning rate of 1e-4 and weight decay 1e-4 on all parameters, 10 epochs, the
angular loss with margin (``losses.angular_loss``) on triplets from ``TripletSampler``, crops of
224 x 96. A validation sampler (e.g. held-out frames or sequences) gives the loss used for early
stopping: the best model is written to ``best.pt`` and training stops after ``patience`` epochs
without improvement. ``last.pt`` (model, optimiser, epoch, best so far) allows resuming.

Masks: ground-truth boxes have no Mask R-CNN mask, so training on them uses no mask, which is
the same as an all-ones mask, and the same as a box-shaped mask because the crop is the box.
"""

from __future__ import annotations

from . import _torch  # noqa: F401  (first: a clear ImportError without torch)

import os
import time
from collections import defaultdict
from collections.abc import Sequence as SequenceABC
from pathlib import Path
from typing import Optional, Union

import numpy as np
import torch

from . import _deps
from .crops import crop_and_resize, read_frame
from .defaults import (ANGULAR_ALPHA, ANGULAR_MARGIN, CROP_SIZE, EMBEDDING_BATCH_SIZE,
                       EMBEDDING_EPOCHS, EMBEDDING_LR, EMBEDDING_PATIENCE,
                       EMBEDDING_WEIGHT_DECAY)
from .detector import resolve_device
from .embedding import EmbeddingNet
from .losses import angular_loss
from .mot import Sequence
from .sampler import BoxRef, Triplet, TripletSampler


class CropBank:
    """Crops of many boxes, each frame decoded once: (N, 224, 96, 3) uint8 RGB in memory.

    ``index[box]`` is the row of ``box`` (a ``BoxRef``) in ``crops``.
    """

    def __init__(self, sequences: SequenceABC[Sequence], boxes: SequenceABC[BoxRef], *,
                 size: tuple[int, int] = CROP_SIZE, progress: bool = False) -> None:
        unique = list(dict.fromkeys(boxes))
        self.index = {b: i for i, b in enumerate(unique)}
        self.crops = np.zeros((len(unique), size[0], size[1], 3), dtype=np.uint8)
        by_frame: dict[tuple[int, int], list[BoxRef]] = defaultdict(list)
        for b in unique:
            by_frame[(b.sequence, b.frame)].append(b)
        tqdm = _deps.tqdm().tqdm
        for (s, frame), group in tqdm(sorted(by_frame.items()), desc="cropping",
                                      disable=not progress, leave=False):
            image = read_frame(sequences[s].frame_path(frame))
            for b in group:
                self.crops[self.index[b]] = crop_and_resize(image, np.asarray(b.box), size)

    def __len__(self) -> int:
        return len(self.index)

    def tensor(self, boxes: SequenceABC[BoxRef]) -> torch.Tensor:
        """(B, 3, H, W) float32 in [0, 1] for ``boxes``."""
        rows = np.fromiter((self.index[b] for b in boxes), dtype=np.int64, count=len(boxes))
        x = torch.from_numpy(self.crops[rows]).permute(0, 3, 1, 2).float().div_(255)
        return x.contiguous(memory_format=torch.channels_last)


def triplet_loss(net: EmbeddingNet, bank: CropBank, triplets: SequenceABC[Triplet],
                 device: torch.device, *, alpha: float, margin: float) -> torch.Tensor:
    """Mean angular loss of a batch of triplets (one forward pass over all 3B crops)."""
    boxes = ([t.reference for t in triplets] + [t.positive for t in triplets]
             + [t.negative for t in triplets])
    e = net(bank.tensor(boxes).to(device))
    r, p, q = e.split(len(triplets))
    return angular_loss(r, p, q, alpha=alpha, margin=margin)


def validation_loss(net: EmbeddingNet, bank: CropBank, triplets: SequenceABC[Triplet],
                    device: torch.device, *, alpha: float = ANGULAR_ALPHA,
                    margin: float = ANGULAR_MARGIN, batch_size: int = EMBEDDING_BATCH_SIZE
                    ) -> float:
    """Mean angular loss over ``triplets`` in eval mode, without gradients."""
    net.eval()
    total = 0.0
    with torch.inference_mode():
        for i in range(0, len(triplets), batch_size):
            batch = triplets[i:i + batch_size]
            total += float(triplet_loss(net, bank, batch, device, alpha=alpha,
                                        margin=margin)) * len(batch)
    return total / max(len(triplets), 1)


def train_embedding(
    net: EmbeddingNet,
    train_sampler: TripletSampler,
    val_sampler: Optional[TripletSampler] = None,
    *,
    epochs: int = EMBEDDING_EPOCHS,
    batch_size: int = EMBEDDING_BATCH_SIZE,
    lr: float = EMBEDDING_LR,
    weight_decay: float = EMBEDDING_WEIGHT_DECAY,
    alpha: float = ANGULAR_ALPHA,
    margin: float = ANGULAR_MARGIN,
    patience: int = EMBEDDING_PATIENCE,
    triplets_per_epoch: Optional[int] = None,
    val_triplets: Optional[int] = None,
    checkpoint_dir: Union[None, str, os.PathLike] = None,
    resume: bool = False,
    device: Union[None, str, torch.device] = None,
    progress: bool = True,
    seed: int = 0,
) -> list[dict[str, float]]:
    """Train ``net`` in place on ``train_sampler``'s triplets; early-stop on ``val_sampler``.

    Args:
        net: the embedding model (``build_embedding_net``).
        train_sampler, val_sampler: triplet sources; the validation triplets are
            ``val_sampler.epoch(0)`` (fixed), optionally limited to ``val_triplets``.
        epochs, batch_size, lr, weight_decay: Adam's schedule (paper defaults in
            ``pedtrack_cpp.models.defaults``); batch_size counts triplets.
        alpha, margin: the angular loss (see ``angular_loss``).
        patience: epochs without a lower validation loss before stopping.
        triplets_per_epoch: use only this many of each epoch's triplets (to fit a budget).
        checkpoint_dir: write ``last.pt`` each epoch and ``best.pt`` (lowest validation loss,
            or the last epoch without validation); both load with
            ``build_embedding_net(weights=path)``.
        resume: continue from ``checkpoint_dir/last.pt`` when it exists.
        device, progress, seed: as in ``finetune_detector``; seed fixes the batch order.

    Returns:
        One dict per epoch: ``epoch``, ``train_loss`` (mean over the epoch), ``val_loss`` (NaN
        without validation), ``seconds`` (wall time of the epoch, crops excluded).
    """
    if epochs < 1 or batch_size < 1:
        raise ValueError(f"epochs and batch_size must be positive, got {epochs} and {batch_size}")
    if resume and checkpoint_dir is None:
        raise ValueError("resume=True needs checkpoint_dir")
    dev = resolve_device(device)
    # NHWC is about twice as fast as NCHW for these convolutions on CPU (oneDNN), and no slower
    # on GPU.
    net.to(dev, memory_format=torch.channels_last)
    torch.manual_seed(seed)
    val = [] if val_sampler is None else val_sampler.epoch(0, limit=val_triplets)
    optimizer = torch.optim.Adam(net.parameters(), lr=lr, weight_decay=weight_decay)
    ckpt_dir = Path(checkpoint_dir) if checkpoint_dir is not None else None
    start, best, since_best = 0, float("inf"), 0
    history: list[dict[str, float]] = []
    if resume and ckpt_dir is not None and (ckpt_dir / "last.pt").is_file():
        state = torch.load(ckpt_dir / "last.pt", map_location=dev, weights_only=True)
        net.load_state_dict(state["model"])
        optimizer.load_state_dict(state["optimizer"])
        start, best = int(state["epoch"]), float(state["best"])
        since_best = int(state["since_best"])
        history = [dict(h) for h in state.get("history", [])]
    if start >= epochs or (val and since_best >= patience):
        return history
    banks = {"train": CropBank(train_sampler.sequences, train_sampler.all_boxes(),
                               progress=progress)}
    if val:
        banks["val"] = CropBank(val_sampler.sequences, [b for t in val for b in
                                                         (t.reference, t.positive, t.negative)],
                                progress=progress)
    tqdm = _deps.tqdm().tqdm
    for epoch in range(start, epochs):
        if val and since_best >= patience:
            break
        tic = time.perf_counter()
        triplets = train_sampler.epoch(epoch, limit=triplets_per_epoch)
        net.train()
        total = 0.0
        bar = tqdm(range(0, len(triplets), batch_size),
                   desc=f"embedding epoch {epoch + 1}/{epochs}", disable=not progress, leave=False)
        for i in bar:
            batch = triplets[i:i + batch_size]
            loss = triplet_loss(net, banks["train"], batch, dev, alpha=alpha, margin=margin)
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * len(batch)
            bar.set_postfix(loss=f"{float(loss.detach()):.4f}")
        bar.close()
        val_loss = (validation_loss(net, banks["val"], val, dev, alpha=alpha, margin=margin,
                                    batch_size=batch_size) if val else float("nan"))
        record = {"epoch": float(epoch + 1), "train_loss": total / max(len(triplets), 1),
                  "val_loss": val_loss, "seconds": time.perf_counter() - tic}
        history.append(record)
        improved = (not val) or val_loss < best
        if val and improved:
            best, since_best = val_loss, 0
        elif val:
            since_best += 1
        if ckpt_dir is not None:
            ckpt_dir.mkdir(parents=True, exist_ok=True)
            config = {"blocks": net.blocks, "embedding_dim": net.embedding_dim,
                      "mask_mode": net.mask_mode or "none"}
            if improved:
                _save({"model": net.state_dict(), "epoch": epoch + 1, "config": config},
                      ckpt_dir / "best.pt")
            _save({"model": net.state_dict(), "optimizer": optimizer.state_dict(),
                   "epoch": epoch + 1, "best": best, "since_best": since_best,
                   "history": history, "config": config}, ckpt_dir / "last.pt")
        if progress:
            tqdm.write(f"epoch {epoch + 1}: train loss {record['train_loss']:.4f}, "
                       f"val loss {val_loss:.4f}, {record['seconds']:.0f} s")
    return history


def _save(obj: dict, path: Path) -> None:
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save(obj, tmp)
    os.replace(tmp, path)
