"""pedtrack_cpp.models.detector_train / detector_data: datasets and fine-tuning steps."""

import json

import numpy as np
import pytest

torch = pytest.importorskip("torch")
cv2 = pytest.importorskip("cv2")

from _models_data import mini  # noqa: E402

from pedtrack_cpp.models import (CityPersonsDataset, MotBoxDataset, build_detector,  # noqa: E402
                                 detector_loss, finetune_detector, read_frame)
from pedtrack_cpp.models.detector_train import hflip, warmup_cosine  # noqa: E402
from pedtrack_cpp.models.mot import load_sequence  # noqa: E402

SMALL = dict(min_size=192, max_size=320, rpn_pre_nms_top_n_train=300, rpn_post_nms_top_n_train=150,
             box_batch_size_per_image=64, trainable_backbone_layers=0)


def rect(x1, y1, x2, y2):
    return [[x1, y1], [x2, y1], [x2, y2], [x1, y2]]


@pytest.fixture(scope="module")
def citypersons_root(data, tmp_path_factory):
    """A two-image Cityscapes-format tree: a real MOT17-05 frame (PNG) with its pedestrians as
    full-body boxes and rectangular person polygons; a car polygon drawn after person 0
    occludes its right half; a 'person group' polygon first must not shift the numbering."""
    root = tmp_path_factory.mktemp("citypersons")
    seq = load_sequence(mini(data, "MOT17-05"))
    for n, frame in enumerate((1,)):
        image = read_frame(seq.frame_path(frame))
        stem = f"aachen_000000_{n:06d}"
        for sub in ("leftImg8bit", "gtBboxCityPersons", "gtFine"):
            (root / sub / "train" / "aachen").mkdir(parents=True, exist_ok=True)
        cv2.imwrite(str(root / "leftImg8bit" / "train" / "aachen" / f"{stem}_leftImg8bit.png"),
                    image[:, :, ::-1])
        rows = seq.gt.pedestrians(min_visibility=0.3)
        rows = rows[seq.gt.frames[rows] == frame][:5]
        objects, polygons = [], [{"label": "persongroup", "polygon": rect(0, 0, 30, 30)}]
        for k, r in enumerate(rows):
            x, y, w, h = (int(round(v)) for v in seq.gt.boxes[r])
            x, y = max(x, 0), max(y, 0)
            objects.append({"label": "pedestrian", "instanceId": 24000 + k,
                            "bbox": [x, y, w, h], "bboxVis": [x, y, w, h]})
            polygons.append({"label": "person", "polygon": rect(x + 2, y + 2, x + w - 3,
                                                                 y + h - 3)})
        x, y, w, h = objects[0]["bbox"]
        polygons.insert(2, {"label": "car", "polygon": rect(x + w // 2, 0, 639, 479)})
        objects.append({"label": "rider", "instanceId": 25000, "bbox": [0, 0, 20, 40],
                        "bboxVis": [0, 0, 20, 40]})
        h_img, w_img = image.shape[:2]
        (root / "gtBboxCityPersons" / "train" / "aachen" / f"{stem}_gtBboxCityPersons.json"
         ).write_text(json.dumps({"imgHeight": h_img, "imgWidth": w_img, "objects": objects}))
        (root / "gtFine" / "train" / "aachen" / f"{stem}_gtFine_polygons.json").write_text(
            json.dumps({"imgHeight": h_img, "imgWidth": w_img, "objects": polygons}))
    return root


@pytest.mark.data
def test_citypersons_targets(citypersons_root):
    ds = CityPersonsDataset(citypersons_root)
    assert len(ds) == 1
    image, target = ds[0]
    assert image.shape == (3, 480, 640) and image.dtype == torch.float32
    boxes = json.loads(next((citypersons_root / "gtBboxCityPersons").rglob("*_000000_*.json"))
                       .read_text())["objects"]
    peds = [o for o in boxes if o["label"] == "pedestrian"]
    assert target["boxes"].shape == (len(peds), 4)  # the rider is left out
    assert torch.equal(target["labels"], torch.ones(len(peds), dtype=torch.int64))
    masks = target["masks"].numpy().astype(bool)
    assert masks.shape == (len(peds), 480, 640)
    for k, o in enumerate(peds):
        x, y, w, h = o["bbox"]
        np.testing.assert_allclose(target["boxes"][k].numpy(),
                                   [x, y, min(x + w, 640), min(y + h, 480)])
        expected = np.zeros((480, 640), bool)
        expected[y + 2:y + h - 3 + 1, x + 2:x + w - 3 + 1] = True  # filled rectangle, inclusive
        for j in range(k + 1, len(peds)):  # later person polygons occlude
            xj, yj, wj, hj = peds[j]["bbox"]
            expected[yj + 2:yj + hj - 3 + 1, xj + 2:xj + wj - 3 + 1] = False
        if k == 0:  # the car polygon drawn after person 0
            expected[:, x + w // 2:] = False
        np.testing.assert_array_equal(masks[k], expected, err_msg=f"instance {k}")


def test_citypersons_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match=f"{tmp_path / 'gtBboxCityPersons' / 'train'}"):
        CityPersonsDataset(tmp_path)


def loss_on(model, images, targets, seed=0):
    torch.manual_seed(seed)  # the RPN / RoI samplers draw random anchors and proposals
    with torch.no_grad():
        return {k: float(v) for k, v in detector_loss(model, images, targets).items()}


def one_step_lowers_loss(dataset, with_masks, checkpoint_dir=None):
    torch.manual_seed(3)
    model = build_detector(**SMALL)
    images, targets = zip(*(dataset[i] for i in range(len(dataset))))
    before = loss_on(model, images, targets)
    assert ("loss_mask" in before) == with_masks
    history = finetune_detector(model, [dataset], epochs=1, batch_size=len(dataset), max_steps=1,
                                lr=0.002, warmup_steps=0, flip=False, progress=False,
                                device="cpu", checkpoint_dir=checkpoint_dir)
    assert len(history) == 1 and ("loss_mask" in history[0]) == with_masks
    after = loss_on(model, images, targets)
    print("loss before / after one step:", before, after)
    assert after["loss"] < before["loss"], (before, after)
    return model


@pytest.mark.data
@pytest.mark.slow
def test_one_step_on_real_mot_frames_boxes_only_and_checkpoint(data, tmp_path):
    ds = MotBoxDataset(load_sequence(mini(data, "MOT17-05")), frames=[1, 2])
    _, target = ds[0]
    assert "masks" not in target and target["boxes"].shape[1] == 4
    model = one_step_lowers_loss(ds, with_masks=False, checkpoint_dir=tmp_path)
    state = torch.load(tmp_path / "last.pt", weights_only=True)
    assert state["epoch"] == 1 and state["step"] == 1
    assert set(state["model"]) == set(model.state_dict())
    again = build_detector(weights=tmp_path / "last.pt", **SMALL)
    for k, v in state["model"].items():
        if not k.endswith("num_batches_tracked"):  # reloaded with frozen batch norm
            assert torch.equal(again.state_dict()[k], v), k
    # resuming a finished run trains nothing more
    assert finetune_detector(again, [ds], epochs=1, checkpoint_dir=tmp_path, resume=True,
                             progress=False, device="cpu") == []


@pytest.mark.data
@pytest.mark.slow
def test_one_step_on_citypersons_with_masks(citypersons_root):
    one_step_lowers_loss(CityPersonsDataset(citypersons_root), with_masks=True)


def test_finetune_rejects_bad_arguments():
    with pytest.raises(ValueError, match="non-empty list of non-empty datasets"):
        finetune_detector(None, [], progress=False)
    with pytest.raises(ValueError, match="resume=True needs checkpoint_dir"):
        finetune_detector(None, [[0]], resume=True, progress=False)


def test_hflip_and_schedule():
    image = torch.arange(2 * 3 * 4 * 5, dtype=torch.float32).reshape(2, 3, 4, 5)[0]
    target = {"boxes": torch.tensor([[1.0, 0.0, 3.0, 2.0]]),
              "masks": torch.zeros(1, 4, 5, dtype=torch.uint8)}
    target["masks"][0, 0, 1] = 1
    img2, t2 = hflip(image, target)
    assert torch.equal(img2[:, :, 0], image[:, :, 4])
    assert torch.equal(t2["boxes"], torch.tensor([[2.0, 0.0, 4.0, 2.0]]))
    assert t2["masks"][0, 0, 3] == 1 and int(t2["masks"].sum()) == 1
    f = warmup_cosine(4, 14)
    assert [round(f(s), 6) for s in range(4)] == [0.2, 0.4, 0.6, 0.8]
    assert f(4) == 1.0 and f(9) == pytest.approx(0.5) and f(14) == pytest.approx(0.0)
