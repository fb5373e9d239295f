"""pedtrack_cpp.models.sampler on the real MOT17-09 ground truth (ADL-Rundle-6 frames)."""

import numpy as np
import pytest

pytest.importorskip("torch")
pytestmark = pytest.mark.data

from _models_data import adl_rundle_6, mot17_09_gt  # noqa: E402

from pedtrack_cpp.models import TripletSampler  # noqa: E402
from pedtrack_cpp.models.sampler import EASY_IDENTITY  # noqa: E402


@pytest.fixture(scope="module")
def seq(data):
    return adl_rundle_6(data)


@pytest.fixture(scope="module")
def raw_gt(data):
    """The gt file parsed independently: frame, id, x, y, w, h, considered, class, visibility."""
    return np.loadtxt(mot17_09_gt(data), delimiter=",")


@pytest.fixture(scope="module")
def sampler(seq):
    return TripletSampler([seq], seed=11)


def rows_of(raw, box):
    """Ground-truth rows with exactly this frame and box."""
    frame, (x, y, w, h) = box.frame, box.box
    return raw[(raw[:, 0] == frame) & (raw[:, 2] == x) & (raw[:, 3] == y)
               & (raw[:, 4] == w) & (raw[:, 5] == h)]


def test_kept_boxes_are_visible_considered_pedestrians(sampler, raw_gt):
    keep = (raw_gt[:, 6] == 1) & (raw_gt[:, 7] == 1) & (raw_gt[:, 8] >= 0.5)
    assert len(sampler.kept[0]) == int(keep.sum()) == 3154
    for b in sampler.kept[0][::37]:
        rows = rows_of(raw_gt, b)
        assert len(rows) == 1
        frame, ident, *_, considered, cls, vis = rows[0]
        assert (ident, considered, cls) == (b.identity, 1, 1) and vis >= 0.5


def test_triplet_constraints(sampler, raw_gt, seq):
    triplets = sampler.epoch(0)
    assert len(triplets) == len(sampler.references()) > 2000
    height, width = seq.image_size()
    easy = 0
    for t in triplets:
        r, p, q = t.reference, t.positive, t.negative
        for b in (r, p):
            row = rows_of(raw_gt, b)[0]
            assert row[8] >= 0.5 and row[7] == 1 and row[6] == 1
        assert p.identity == r.identity
        assert 1 <= abs(p.frame - r.frame) <= 4
        if q.identity == EASY_IDENTITY:
            easy += 1
            assert q.frame == r.frame
            x, y, w, h = q.box
            assert 0 <= x and x + w <= width and 0 <= y and y + h <= height
            others = raw_gt[raw_gt[:, 0] == q.frame]  # every row, any class or visibility
            overlap = ((x < others[:, 2] + others[:, 4]) & (others[:, 2] < x + w)
                       & (y < others[:, 3] + others[:, 5]) & (others[:, 3] < y + h))
            assert not overlap.any()
        else:
            assert q.identity != r.identity
            row = rows_of(raw_gt, q)[0]
            assert row[1] == q.identity and row[8] >= 0.5 and row[7] == 1
    # the easy-negative probability is 1/4 where a pool exists
    assert 0.15 < easy / len(triplets) < 0.35


def test_deterministic_per_seed_and_epoch(seq, sampler):
    again = TripletSampler([seq], seed=11)
    assert again.epoch(0) == sampler.epoch(0)
    assert again.epoch(1) != sampler.epoch(0)
    assert TripletSampler([seq], seed=12).epoch(0) != sampler.epoch(0)
    assert sampler.epoch(3, limit=10) == sampler.epoch(3)[:10]


def test_frame_subsets_stay_inside(seq):
    s = TripletSampler([seq], frames=[range(100, 140)], seed=0)
    for t in s.epoch(0):
        for b in (t.reference, t.positive, t.negative):
            assert 100 <= b.frame < 140
    boxes = s.all_boxes()
    assert len(set(boxes)) == len(boxes)


def test_requires_visibility_column(data):
    from pedtrack_cpp.models.mot import load_sequence

    mot15 = load_sequence(data / "MOT15" / "train" / "ADL-Rundle-6")
    with pytest.raises(ValueError, match="ADL-Rundle-6: ground truth has no visibility column"):
        TripletSampler([mot15])
