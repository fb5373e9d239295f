"""pedtrack_cpp.models.embedding: architecture, parameter counts, masking maths, weight loading."""

import numpy as np
import pytest

torch = pytest.importorskip("torch")
torchvision = pytest.importorskip("torchvision")

from torch import nn  # noqa: E402

from pedtrack_cpp.models import (EmbeddingNet, build_embedding_net,  # noqa: E402
                                 embedding_from_checkpoint)
from pedtrack_cpp.models.defaults import CROP_SIZE  # noqa: E402
from pedtrack_cpp.models.weights import hub_cache_path  # noqa: E402


def count(module):
    return sum(p.numel() for p in module.parameters())


@pytest.mark.parametrize("blocks, expected", [(1, 161_664), (2, 691_328)])
def test_parameter_counts_exact(blocks, expected):
    assert count(EmbeddingNet(blocks=blocks)) == expected


@pytest.mark.parametrize("blocks, paper", [(1, 161.7e3), (2, 691.3e3), (3, 2.8e6), (4, 11.2e6)])
def test_parameter_counts_match_paper_table_and_resnet18(blocks, paper):
    """Paper Table III (rounded), and torchvision's ResNet-18 layers plus a 1 x 1 conv to 64."""
    net = EmbeddingNet(blocks=blocks)
    n = count(net)
    scale = 1e3 if paper < 1e6 else 1e6
    assert round(n / scale, 1) == pytest.approx(paper / scale)
    resnet = torchvision.models.resnet18(weights=None)
    names = ["conv1", "bn1"] + [f"layer{i}" for i in range(1, blocks + 1)]
    channels = {1: 64, 2: 128, 3: 256, 4: 512}[blocks]
    assert n == sum(count(getattr(resnet, k)) for k in names) + channels * 64 + 64


def test_output_is_unit_64d_and_feature_map_size():
    torch.manual_seed(0)
    net = EmbeddingNet().eval()
    x = torch.rand(3, 3, *CROP_SIZE)
    with torch.no_grad():
        e = net(x, torch.rand(3, 28, 28))
        g = net.feature_map(x)
    assert e.shape == (3, 64)
    np.testing.assert_allclose(e.norm(dim=1).numpy(), 1.0, rtol=1e-6)
    assert g.shape == (3, 64, CROP_SIZE[0] // 8, CROP_SIZE[1] // 8)


@pytest.mark.parametrize("mode", ["features", "input"])
def test_all_ones_mask_equals_no_mask(mode):
    torch.manual_seed(1)
    net = EmbeddingNet(mask_mode=mode).eval()
    x = torch.rand(2, 3, *CROP_SIZE)
    with torch.no_grad():
        plain = net(x)
        for shape in [(2, 28, 28), (2, 1, *CROP_SIZE)]:
            torch.testing.assert_close(net(x, torch.ones(shape)), plain, rtol=1e-6, atol=1e-6)
    ignoring = EmbeddingNet(mask_mode=None).eval()
    ignoring.load_state_dict(net.state_dict())
    with torch.no_grad():
        torch.testing.assert_close(ignoring(x, torch.rand(2, 28, 28)), plain)


def one_by_one_stand_in(net, channels=16, stride=8):
    """Replace the trunk by a 1 x 1 convolution of stride 8 (receptive field: one pixel)."""
    torch.manual_seed(2)
    net.trunk = nn.Conv2d(3, channels, kernel_size=1, stride=stride)
    net.head = nn.Conv2d(channels, 8, kernel_size=1)
    return net.eval()


def test_masked_out_features_do_not_influence_embedding():
    net = one_by_one_stand_in(EmbeddingNet(mask_mode="features"))
    h, w = CROP_SIZE
    x = torch.rand(1, 3, h, w)
    mask = torch.ones(1, h, w)
    mask[:, 64:160, 16:56] = 0.0  # whole 8 x 8 cells
    y = x.clone()
    y[:, :, 64:160, 16:56] = torch.rand(1, 3, 96, 40)  # change only masked-out pixels
    z = x.clone()
    z[:, :, 0:8, 0:8] = torch.rand(1, 3, 8, 8)  # change a kept cell
    with torch.no_grad():
        ex, ey, ez = net(x, mask), net(y, mask), net(z, mask)
        # independent oracle: e = normalise(mean over the grid of (W x + b) * M)
        conv1, head = net.trunk, net.head
        mean = torch.tensor([0.485, 0.456, 0.406]).view(1, 3, 1, 1)  # ImageNet statistics
        std = torch.tensor([0.229, 0.224, 0.225]).view(1, 3, 1, 1)
        pix = ((x - mean) / std)[:, :, ::8, ::8]
        g = torch.einsum("oc,bchw->bohw", head.weight[:, :, 0, 0],
                         torch.einsum("oc,bchw->bohw", conv1.weight[:, :, 0, 0], pix)
                         + conv1.bias[None, :, None, None]) + head.bias[None, :, None, None]
        m = mask[:, None, ::8, ::8]
        e = (g * m).mean(dim=(2, 3))
        e = e / e.norm(dim=1, keepdim=True)
    torch.testing.assert_close(ex, ey)
    torch.testing.assert_close(ex, e, rtol=1e-5, atol=1e-6)
    assert not torch.allclose(ex, ez)


def test_mask_sum_and_area_normalisation_agree():
    """Dividing by the mask sum instead of the area gives the same unit vector."""
    net = one_by_one_stand_in(EmbeddingNet())
    x = torch.rand(2, 3, *CROP_SIZE)
    mask = (torch.rand(2, 28, 12) > 0.5).float()
    with torch.no_grad():
        g = net.feature_map(x, mask)
        weighted = g.sum(dim=(2, 3)) / mask.sum(dim=(1, 2))[:, None]
        torch.testing.assert_close(net(x, mask), weighted / weighted.norm(dim=1, keepdim=True))


def test_input_masking_ignores_masked_pixels_entirely():
    torch.manual_seed(3)
    net = EmbeddingNet(mask_mode="input").eval()
    h, w = CROP_SIZE
    x = torch.rand(1, 3, h, w)
    mask = torch.ones(1, h, w)
    mask[:, :, :40] = 0.0
    y = x.clone()
    y[:, :, :, :40] = torch.rand(1, 3, h, 40)
    with torch.no_grad():
        torch.testing.assert_close(net(x, mask), net(y, mask))


def test_rejects_bad_configuration_and_inputs():
    with pytest.raises(ValueError, match="blocks must be 1, 2, 3 or 4, got 5"):
        EmbeddingNet(blocks=5)
    with pytest.raises(ValueError, match="mask_mode must be 'features', 'input' or None, got 'x'"):
        EmbeddingNet(mask_mode="x")
    net = EmbeddingNet(blocks=1)
    with pytest.raises(ValueError, match=r"crops must be B x 3 x H x W, got \(3, 224, 96\)"):
        net(torch.rand(3, 224, 96))
    with pytest.raises(ValueError, match="masks must be"):
        net(torch.rand(2, 3, 64, 32), torch.ones(3, 28, 28))


# ---------------------------------------------------------------------------- weights


def stand_in_resnet18(tmp_path):
    torch.manual_seed(4)
    state = torchvision.models.resnet18(weights=None).state_dict()
    state = {k: torch.randn_like(v.float()).to(v.dtype) if v.is_floating_point() else v
             for k, v in state.items()}
    path = tmp_path / "resnet18.pth"
    torch.save(state, path)
    return path, state


def test_trunk_loads_from_a_local_file(tmp_path):
    path, state = stand_in_resnet18(tmp_path)
    net = build_embedding_net(weights_trunk=path, blocks=2)
    for k, v in net.trunk.state_dict().items():
        torch.testing.assert_close(v, state[k], rtol=0, atol=0)
    assert not any(k.startswith(("trunk.layer3", "trunk.fc")) for k in net.state_dict())


def test_imagenet_keyword_reads_the_hub_cache_only(tmp_path, monkeypatch):
    monkeypatch.setattr(torch.hub, "get_dir", lambda: str(tmp_path / "hub"))
    enum = torchvision.models.ResNet18_Weights.IMAGENET1K_V1
    cached = hub_cache_path(enum)
    assert cached == tmp_path / "hub" / "checkpoints" / "resnet18-f37072fd.pth"
    with pytest.raises(FileNotFoundError, match="resnet18-f37072fd.pth.*allow_download=True"):
        build_embedding_net(weights_trunk="imagenet")
    cached.parent.mkdir(parents=True)
    _, state = stand_in_resnet18(cached.parent)
    (cached.parent / "resnet18.pth").rename(cached)
    net = build_embedding_net(weights_trunk="imagenet", blocks=1)
    torch.testing.assert_close(net.trunk.conv1.weight, state["conv1.weight"], rtol=0, atol=0)


def test_missing_file_error_names_the_path(tmp_path):
    missing = tmp_path / "nope.pt"
    with pytest.raises(FileNotFoundError, match=f"{missing}: weight file not found"):
        build_embedding_net(weights_trunk=missing)
    with pytest.raises(FileNotFoundError, match=f"{missing}: weight file not found"):
        build_embedding_net(weights=str(missing))
    with pytest.raises(FileNotFoundError, match=f"{missing}: embedding checkpoint not found"):
        embedding_from_checkpoint(missing)


def test_whole_model_checkpoint_round_trip(tmp_path):
    torch.manual_seed(5)
    net = EmbeddingNet(blocks=1, mask_mode="input")
    torch.save({"model": net.state_dict(),
                "config": {"blocks": 1, "embedding_dim": 64, "mask_mode": "input"}},
               tmp_path / "best.pt")
    back = embedding_from_checkpoint(tmp_path / "best.pt")
    assert back.blocks == 1 and back.mask_mode == "input"
    for k, v in net.state_dict().items():
        torch.testing.assert_close(back.state_dict()[k], v, rtol=0, atol=0)
    with pytest.raises(RuntimeError, match="size mismatch|Missing key|Unexpected key"):
        build_embedding_net(weights=tmp_path / "best.pt", blocks=2)


def test_wrong_file_content_is_rejected(tmp_path):
    torch.save([1, 2, 3], tmp_path / "list.pt")
    with pytest.raises(ValueError, match="expected a state dict"):
        build_embedding_net(weights_trunk=tmp_path / "list.pt")
