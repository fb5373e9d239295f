"""Model subcommands of the ``pedtrack`` CLI: finetune-detector, train-embedding, eval-embedding.

``add_subcommands(subparsers)`` is a registrar in the sense of ``pedtrack_cpp.cli``: it adds the
commands to an ``argparse`` sub-parser collection and sets each one's handler with
``set_defaults(run=handler)``, ``handler(args) -> int``. Handlers return 0 and raise
``ValueError`` for bad input and ``OSError`` for files (``ImportError`` without the ``models``
extra); ``pedtrack_cpp.cli.main`` turns those into one line on stderr,
``pedtrack <command>: error: <message>``, and exit code 2, as for its own commands. torch is
imported only when a handler runs, so registering the commands works without the ``models``
extra. Every default comes from ``pedtrack_cpp.models.defaults``.

Standalone: ``python -m pedtrack_cpp.models.cli <command> ...`` runs ``pedtrack``'s ``main``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path
from typing import Any, Optional, Sequence


def _defaults() -> Any:
    from . import defaults  # plain Python, no torch

    return defaults


def add_subcommands(subparsers: "argparse._SubParsersAction[argparse.ArgumentParser]") -> None:
    """Register ``finetune-detector``, ``train-embedding`` and ``eval-embedding``."""
    d = _defaults()

    p = subparsers.add_parser(
        "finetune-detector", help="fine-tune the two-class Mask R-CNN",
        description="Fine-tune the two-class Mask R-CNN ResNet-50 FPN on CityPersons (boxes and "
        "masks) and/or MOTChallenge sequences (boxes only, no mask loss). CityPersons ROOT holds "
        "leftImg8bit/, gtBboxCityPersons/ and gtFine/ (Cityscapes layout).")
    g = p.add_argument_group("data")
    g.add_argument("--citypersons", metavar="ROOT", help="CityPersons / Cityscapes root")
    g.add_argument("--citypersons-split", default="train", metavar="SPLIT")
    g.add_argument("--mot", metavar="SEQ_DIR", action="append", default=[],
                   help="MOTChallenge sequence folder (gt/gt.txt, img1/); repeatable")
    g = p.add_argument_group("model")
    g.add_argument("--weights", default="coco", metavar="coco|none|PATH",
                   help="start from torchvision's COCO Mask R-CNN sliced to two classes "
                   "(default, read from the torch hub cache), from scratch, or from a file")
    g.add_argument("--download", action="store_true", help="download missing torchvision weights")
    g.add_argument("--min-size", type=int, default=d.DETECTOR_MIN_SIZE,
                   help="shorter image side fed to the net (default: %(default)s)")
    g.add_argument("--max-size", type=int, default=d.DETECTOR_MAX_SIZE,
                   help="longest image side bound (default: %(default)s)")
    g = p.add_argument_group("training")
    g.add_argument("--epochs", type=int, default=d.DETECTOR_EPOCHS)
    g.add_argument("--batch-size", type=int, default=d.DETECTOR_BATCH_SIZE)
    g.add_argument("--lr", type=float, default=d.DETECTOR_LR)
    g.add_argument("--warmup-steps", type=int, default=d.DETECTOR_WARMUP_STEPS)
    g.add_argument("--max-steps", type=int, default=None)
    g.add_argument("--no-flip", action="store_true", help="no random horizontal flips")
    _common_training(p)
    p.set_defaults(run=_finetune_detector)

    p = subparsers.add_parser(
        "train-embedding", help="train the correspondence embedding",
        description="Train the correspondence embedding with the angular loss on MOT16/17 "
        "ground truth (visibility column needed). The last --val-fraction of each sequence's "
        "frames is held out for early stopping unless --val-sequence is given.")
    g = p.add_argument_group("data")
    g.add_argument("--sequence", metavar="SEQ_DIR", action="append", required=True,
                   help="MOTChallenge sequence folder; repeatable")
    g.add_argument("--gt", metavar="PATH", help="ground truth overriding SEQ_DIR/gt/gt.txt "
                   "(one --sequence only), e.g. MOT17-09's gt for MOT15's ADL-Rundle-6 frames")
    g.add_argument("--val-sequence", metavar="SEQ_DIR", action="append", default=[])
    g.add_argument("--val-fraction", type=float, default=d.EMBEDDING_VAL_FRACTION,
                   help="last fraction of each sequence's frames held out (default: %(default)s)")
    g = p.add_argument_group("model")
    _model_args(g)
    g.add_argument("--weights-trunk", default="none", metavar="imagenet|none|PATH",
                   help="ResNet-18 weights for the trunk (imagenet: torch hub cache)")
    g.add_argument("--download", action="store_true", help="download missing torchvision weights")
    g = p.add_argument_group("training")
    g.add_argument("--epochs", type=int, default=d.EMBEDDING_EPOCHS)
    g.add_argument("--batch-size", type=int, default=d.EMBEDDING_BATCH_SIZE, help="triplets")
    g.add_argument("--lr", type=float, default=d.EMBEDDING_LR)
    g.add_argument("--weight-decay", type=float, default=d.EMBEDDING_WEIGHT_DECAY)
    g.add_argument("--alpha-deg", type=float, default=math.degrees(d.ANGULAR_ALPHA))
    g.add_argument("--margin", type=float, default=d.ANGULAR_MARGIN)
    g.add_argument("--patience", type=int, default=d.EMBEDDING_PATIENCE)
    g.add_argument("--triplets-per-epoch", type=int, default=None)
    g.add_argument("--val-triplets", type=int, default=None)
    _common_training(p)
    p.set_defaults(run=_train_embedding)

    p = subparsers.add_parser(
        "eval-embedding", help="similarity distributions of the embedding (paper Fig. 3)",
        description="Embed the ground-truth boxes of MOT16/17 sequences and compare same-identity "
        f"pairs {', '.join(map(str, d.EVAL_GAPS))} frames apart (--gaps) with different "
        "identities: ROC AUC, rank-1, a PNG plot.")
    g = p.add_argument_group("data")
    g.add_argument("--sequence", metavar="SEQ_DIR", action="append", required=True)
    g.add_argument("--gt", metavar="PATH", help="ground truth overriding SEQ_DIR/gt/gt.txt "
                   "(one --sequence only)")
    g.add_argument("--frame-range", type=int, nargs=2, metavar=("FIRST", "LAST"),
                   help="use only frames FIRST..LAST (inclusive) of every sequence")
    g.add_argument("--gaps", type=int, nargs="+", default=list(d.EVAL_GAPS),
                   help="frame separations of the same-identity pairs (default: %(default)s)")
    g = p.add_argument_group("model")
    g.add_argument("--checkpoint", metavar="PATH",
                   help="train-embedding's best.pt; without it a randomly initialised net")
    _model_args(g)
    g = p.add_argument_group("output")
    g.add_argument("--out", metavar="DIR", required=True,
                   help="writes DIR/similarity.png and DIR/metrics.json")
    g.add_argument("--device", default=None)
    g.add_argument("--seed", type=int, default=0, help="initialisation without --checkpoint")
    p.set_defaults(run=_eval_embedding)


def _model_args(g: Any) -> None:
    g.add_argument("--blocks", type=int, default=_defaults().EMBEDDING_BLOCKS, choices=[1, 2, 3, 4])
    g.add_argument("--mask-mode", default="features", choices=["features", "input", "none"])


def _common_training(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("run")
    g.add_argument("--out", metavar="DIR", required=True, help="checkpoints and history")
    g.add_argument("--resume", action="store_true", help="continue from DIR/last.pt")
    g.add_argument("--device", default=None, help="cpu, cuda, cuda:N (default: cuda if any)")
    g.add_argument("--seed", type=int, default=0)
    g.add_argument("--no-progress", action="store_true")


def _source(value: str) -> Optional[str]:
    return None if value == "none" else value


def _finetune_detector(args: argparse.Namespace) -> int:
    from . import CityPersonsDataset, MotBoxDataset, build_detector, finetune_detector
    from .mot import load_sequence

    if not args.citypersons and not args.mot:
        raise ValueError("give --citypersons ROOT and/or --mot SEQ_DIR")
    datasets: list[Any] = []
    if args.citypersons:
        datasets.append(CityPersonsDataset(args.citypersons, split=args.citypersons_split))
    datasets += [MotBoxDataset(load_sequence(s)) for s in args.mot]
    model = build_detector(weights=_source(args.weights), allow_download=args.download,
                           min_size=args.min_size, max_size=args.max_size)
    history = finetune_detector(
        model, datasets, epochs=args.epochs, batch_size=args.batch_size, lr=args.lr,
        warmup_steps=args.warmup_steps, max_steps=args.max_steps, flip=not args.no_flip,
        checkpoint_dir=args.out, resume=args.resume, device=args.device,
        progress=not args.no_progress, seed=args.seed)
    _write_json(Path(args.out) / "history.json", history)
    print(f"wrote {Path(args.out) / 'last.pt'}")
    return 0


def _train_embedding(args: argparse.Namespace) -> int:
    import numpy as np
    import torch

    from . import TripletSampler, build_embedding_net, train_embedding
    from .mot import load_sequence

    if args.gt and len(args.sequence) != 1:
        raise ValueError("--gt needs exactly one --sequence")
    if not 0.0 <= args.val_fraction < 1.0:
        raise ValueError(f"--val-fraction must be in [0, 1), got {args.val_fraction}")
    torch.manual_seed(args.seed)
    seqs = [load_sequence(s, gt_path=args.gt) for s in args.sequence]
    net = build_embedding_net(weights_trunk=_source(args.weights_trunk),
                              allow_download=args.download, blocks=args.blocks,
                              mask_mode=_source(args.mask_mode))
    alpha = math.radians(args.alpha_deg)
    if args.val_sequence:
        train = TripletSampler(seqs, seed=args.seed)
        val = TripletSampler([load_sequence(s) for s in args.val_sequence], seed=args.seed + 1)
    elif args.val_fraction > 0:
        train_frames, val_frames = [], []
        for seq in seqs:
            frames = seq.available_frames()
            cut = int(round(len(frames) * (1.0 - args.val_fraction)))
            train_frames.append(frames[:cut])
            val_frames.append(frames[cut:])
        train = TripletSampler(seqs, frames=train_frames, seed=args.seed)
        val = TripletSampler(seqs, frames=val_frames, seed=args.seed + 1)
    else:
        train, val = TripletSampler(seqs, seed=args.seed), None
    tic = time.perf_counter()
    history = train_embedding(
        net, train, val, epochs=args.epochs, batch_size=args.batch_size, lr=args.lr,
        weight_decay=args.weight_decay, alpha=alpha, margin=args.margin,
        patience=args.patience, triplets_per_epoch=args.triplets_per_epoch,
        val_triplets=args.val_triplets, checkpoint_dir=args.out, resume=args.resume,
        device=args.device, progress=not args.no_progress, seed=args.seed)
    seconds = time.perf_counter() - tic
    _write_json(Path(args.out) / "history.json",
                {"epochs": history, "total_seconds": seconds,
                 "train_triplets_per_epoch": len(train.references())
                 if args.triplets_per_epoch is None
                 else min(args.triplets_per_epoch, len(train.references())),
                 "val_triplets": 0 if val is None else len(val.epoch(0, limit=args.val_triplets)),
                 "parameters": int(sum(p.numel() for p in net.parameters())),
                 "losses": [float(np.round(h["val_loss"], 6)) for h in history]})
    print(f"trained in {seconds:.0f} s; wrote {Path(args.out) / 'best.pt'}")
    return 0


def _eval_embedding(args: argparse.Namespace) -> int:
    import torch

    from . import build_embedding_net, embedding_from_checkpoint, evaluate_embedding
    from .mot import load_sequence

    if args.checkpoint:
        net = embedding_from_checkpoint(args.checkpoint)
    else:
        torch.manual_seed(args.seed)
        net = build_embedding_net(blocks=args.blocks, mask_mode=_source(args.mask_mode))
    if args.gt and len(args.sequence) != 1:
        raise ValueError("--gt needs exactly one --sequence")
    seqs = [load_sequence(s, gt_path=args.gt) for s in args.sequence]
    frames = None
    if args.frame_range:
        first, last = args.frame_range
        frames = [range(first, last + 1)] * len(seqs)
    result = evaluate_embedding(net, seqs, gaps=args.gaps, device=args.device, frames=frames)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result.save_json(out / "metrics.json")
    result.plot(out / "similarity.png",
                title=Path(args.checkpoint).name if args.checkpoint else "random initialisation")
    print(f"{result.boxes} boxes in {len(seqs)} sequences")
    for g in result.gaps:
        print(f"gap {g.gap}: ROC AUC {g.auc:.4f}, rank-1 {g.rank1:.4f} ({g.queries} queries), "
              f"{g.positive.size} positive / {g.negative.size} negative pairs")
    print(f"wrote {out / 'metrics.json'} and {out / 'similarity.png'}")
    return 0


def _write_json(path: Path, obj: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj, indent=2, default=float) + "\n")


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``pedtrack`` with ``argv`` (default ``sys.argv[1:]``), e.g. ``["train-embedding",
    ...]``; returns the exit code (0, or 2 with one line on stderr). The parser, messages and
    exit codes are ``pedtrack_cpp.cli.main``'s, which registers these commands."""
    from ..cli import main as pedtrack_main

    return pedtrack_main(argv)


if __name__ == "__main__":
    sys.exit(main())
