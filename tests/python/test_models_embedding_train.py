"""pedtrack_cpp.models.embedding_train / embedding_eval / cli on real MOT17 frames."""

import json
import math

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from _models_data import mini  # noqa: E402

from pedtrack_cpp.models import (CropBank, EmbeddingNet, TripletSampler,  # noqa: E402
                                 embed_boxes, embedding_from_checkpoint, read_frame, evaluate_embedding, roc_auc,
                                 train_embedding, validation_loss)
from pedtrack_cpp.models import cli  # noqa: E402
from pedtrack_cpp.models.crops import crop_and_resize  # noqa: E402
from pedtrack_cpp.models.mot import load_sequence  # noqa: E402


@pytest.mark.data
@pytest.mark.slow
def test_short_training_run_lowers_validation_loss(data, tmp_path):
    seq = load_sequence(mini(data, "MOT17-04"))  # 8 real frames, about 50 visible people each
    train = TripletSampler([seq], frames=[range(1, 7)], easy_per_frame=2, seed=0)
    val = TripletSampler([seq], frames=[range(7, 9)], seed=1)
    torch.manual_seed(0)
    net = EmbeddingNet(blocks=1)
    val_triplets = val.epoch(0, limit=16)
    bank = CropBank([seq], [b for t in val_triplets for b in (t.reference, t.positive, t.negative)])
    before = validation_loss(net, bank, val_triplets, torch.device("cpu"))
    history = train_embedding(net, train, val, epochs=2, batch_size=16, lr=1e-3,
                              triplets_per_epoch=32, val_triplets=16, checkpoint_dir=tmp_path,
                              progress=False, device="cpu")
    assert [h["epoch"] for h in history] == [1.0, 2.0]
    best = min(h["val_loss"] for h in history)
    print("validation loss before", before, "history", history)
    assert best < before, (before, history)
    # best.pt holds the model of the best epoch and reloads with its architecture
    back = embedding_from_checkpoint(tmp_path / "best.pt")
    assert back.blocks == 1
    assert validation_loss(back, bank, val_triplets, torch.device("cpu")) == pytest.approx(best,
                                                                                          rel=1e-4)
    # resuming a finished run adds no epoch
    assert len(train_embedding(net, train, val, epochs=2, val_triplets=16, resume=True,
                               checkpoint_dir=tmp_path, progress=False, device="cpu")) == 2


def test_roc_auc_against_all_pairs():
    rng = np.random.default_rng(0)
    pos = np.round(rng.normal(0.7, 0.2, 60), 1)  # rounding makes ties
    neg = np.round(rng.normal(0.5, 0.2, 45), 1)
    brute = np.mean([(p > n) + 0.5 * (p == n) for p in pos for n in neg])
    assert roc_auc(pos, neg) == pytest.approx(brute, abs=1e-12)
    assert roc_auc([1.0, 2.0], [0.0]) == 1.0 and roc_auc([0.0], [1.0, 2.0]) == 0.0
    assert math.isnan(roc_auc([], [1.0]))


@pytest.mark.data
def test_evaluation_pairs_and_plot(data, tmp_path):
    pytest.importorskip("matplotlib")
    seq = load_sequence(mini(data, "MOT17-05"))
    torch.manual_seed(0)
    result = evaluate_embedding(EmbeddingNet(blocks=1), [seq], gaps=(1, 3), device="cpu")
    gt = seq.gt.subset(seq.gt.pedestrians(min_visibility=0.5))
    for g in result.gaps:
        # count pairs independently from the ground truth
        n_pos = n_neg = 0
        for f in np.unique(gt.frames):
            a, b = gt.ids[gt.frames == f], gt.ids[gt.frames == f + g.gap]
            same = int(np.isin(a, b).sum())
            n_pos += same
            n_neg += a.size * b.size - same
        assert g.positive.size == n_pos > 0 and g.negative.size == n_neg > 0
        assert ((g.positive >= 0) & (g.positive <= 1)).all()
        assert g.auc == pytest.approx(roc_auc(g.positive, g.negative))
        assert 0.0 <= g.rank1 <= 1.0 and g.queries == n_pos
    assert result.boxes == len(gt)
    part = evaluate_embedding(EmbeddingNet(blocks=1), [seq], gaps=(1,), frames=[range(2, 4)])
    assert part.boxes == int(np.isin(gt.frames, [2, 3]).sum())
    result.plot(tmp_path / "fig.png")
    assert (tmp_path / "fig.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.data
def test_identical_crops_have_similarity_one(data):
    """An oracle check of the mapping: a box compared with itself scores (1 + 1) / 2."""
    seq = load_sequence(mini(data, "MOT17-05"))
    image = np.zeros((480, 640, 3), np.uint8)
    crop = crop_and_resize(image, seq.gt.boxes[0])
    assert crop.shape == (224, 96, 3)
    net = EmbeddingNet(blocks=1).eval()
    x = torch.rand(1, 3, 224, 96)
    with torch.no_grad():
        e = net(torch.cat([x, x]))
    assert float((1 + e[0] @ e[1]) / 2) == pytest.approx(1.0)


@pytest.mark.data
def test_embed_boxes_of_a_real_frame(data):
    seq = load_sequence(mini(data, "MOT17-05"))
    frame = read_frame(seq.frame_path(1))
    xywh = seq.gt.boxes[seq.gt.frames == 1][:5]
    xyxy = np.concatenate([xywh[:, :2], xywh[:, :2] + xywh[:, 2:]], axis=1)
    torch.manual_seed(0)
    net = EmbeddingNet(blocks=1)
    masks = np.random.default_rng(0).random((5, 28, 28)).astype(np.float32)
    e = embed_boxes(net, frame, xyxy, masks, batch_size=2, device="cpu")
    assert e.shape == (5, 64) and e.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(e, axis=1), 1.0, rtol=1e-5)
    crops = np.stack([crop_and_resize(frame, b) for b in xywh])
    with torch.no_grad():
        direct = net(torch.from_numpy(crops).permute(0, 3, 1, 2).float() / 255,
                     torch.from_numpy(masks)).numpy()
    np.testing.assert_allclose(e, direct, rtol=1e-4, atol=1e-5)
    np.testing.assert_allclose(embed_boxes(net, frame[:, :, ::-1].copy(), xyxy, masks, bgr=True),
                               e, rtol=1e-5, atol=1e-6)
    assert embed_boxes(net, frame, np.zeros((0, 4))).shape == (0, 64)
    with pytest.raises(ValueError, match="one mask per box"):
        embed_boxes(net, frame, xyxy, masks[:2])


def test_crop_and_resize_geometry():
    image = np.arange(40 * 60, dtype=np.float32).reshape(40, 60)
    # a box of exactly the output size at an integer offset is a plain slice
    np.testing.assert_allclose(crop_and_resize(image, [5, 7, 20, 30], (30, 20)),
                               image[7:37, 5:25])
    # outside the image is zero
    out = crop_and_resize(image, [-10, 0, 20, 10], (10, 20))
    assert (out[:, :10] == 0).all() and (out[:, 11:] > 0).all()
    with pytest.raises(ValueError, match="box width and height must be positive"):
        crop_and_resize(image, [0, 0, 0, 5])


@pytest.mark.data
@pytest.mark.slow
def test_cli_train_and_eval(data, tmp_path, capsys):
    pytest.importorskip("matplotlib")
    seq = str(mini(data, "MOT17-05"))
    rc = cli.main(["train-embedding", "--sequence", seq, "--blocks", "1", "--epochs", "1",
                   "--triplets-per-epoch", "8", "--val-triplets", "8", "--batch-size", "8",
                   "--out", str(tmp_path / "run"), "--no-progress", "--device", "cpu"])
    assert rc == 0
    history = json.loads((tmp_path / "run" / "history.json").read_text())
    assert len(history["epochs"]) == 1 and history["parameters"] == 161_664
    rc = cli.main(["eval-embedding", "--sequence", seq, "--checkpoint",
                   str(tmp_path / "run" / "best.pt"), "--out", str(tmp_path / "eval")])
    assert rc == 0
    metrics = json.loads((tmp_path / "eval" / "metrics.json").read_text())
    assert [g["gap"] for g in metrics["gaps"]] == [1, 3, 5]
    assert (tmp_path / "eval" / "similarity.png").is_file()
    assert "gap 1: ROC AUC" in capsys.readouterr().out


def test_cli_input_errors_exit_2_with_one_line(tmp_path, capsys):
    """As the pedtrack CLI's own commands: exit code 2, one line "pedtrack <command>: error:"."""
    seq = tmp_path / "Walk"
    (seq / "img1").mkdir(parents=True)
    (seq / "seqinfo.ini").write_text("[Sequence]\nname=Walk\nimDir=img1\n")
    cases = [
        (["eval-embedding", "--sequence", str(tmp_path / "missing"), "--out", str(tmp_path)],
         f"pedtrack eval-embedding: error: {tmp_path / 'missing' / 'img1'}: image folder not "
         "found"),  # an OSError
        (["eval-embedding", "--sequence", str(seq), "--out", str(tmp_path)],
         f"pedtrack eval-embedding: error: {seq / 'seqinfo.ini'}:1: [Sequence] has no key "
         "'frameRate'"),  # a ValueError of the C++ reader
        (["finetune-detector", "--out", str(tmp_path)],
         "pedtrack finetune-detector: error: give --citypersons ROOT and/or --mot SEQ_DIR"),
        (["train-embedding", "--sequence", str(seq), "--out", str(tmp_path), "--val-fraction",
          "1"], "pedtrack train-embedding: error: --val-fraction must be in [0, 1), got 1.0"),
        (["train-embedding"], "pedtrack train-embedding: error: the following arguments are "
         "required: --sequence, --out"),  # a usage error
    ]
    for argv, message in cases:
        assert cli.main(argv) == 2, argv
        captured = capsys.readouterr()
        assert captured.err == message + "\n" and captured.out == ""


def test_cli_commands_set_one_handler_and_defaults_from_the_defaults_module():
    import argparse

    from pedtrack_cpp.models import defaults

    parser = argparse.ArgumentParser()
    cli.add_subcommands(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["eval-embedding", "--sequence", "s", "--out", "o"])
    assert args.run is cli._eval_embedding and not hasattr(args, "func")
    assert args.gaps == list(defaults.EVAL_GAPS)
    args = parser.parse_args(["train-embedding", "--sequence", "s", "--out", "o"])
    assert args.val_fraction == defaults.EMBEDDING_VAL_FRACTION
    args = parser.parse_args(["finetune-detector", "--out", "o"])
    assert (args.min_size, args.max_size) == (defaults.DETECTOR_MIN_SIZE,
                                              defaults.DETECTOR_MAX_SIZE)
