"""The image-plane default (TrackerConfig.image_plane(): the score's rank as evidence, P_D and
clutter learned from the stream; pedtrack/learning/detector_model.hpp) as a user meets it: invariant
to any increasing transform of the scores on a real MOT15 sequence, and identities kept when two
pedestrians cross, with and without clutter."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt


@pytest.mark.data
@pytest.mark.parametrize("detector", ["frcnn", "det"])
def test_tracks_are_invariant_to_increasing_score_transforms(data: Path, tmp_path: Path,
                                                            detector: str) -> None:
    seq = data / "MOT15" / "train" / "TUD-Campus"
    det = seq / "det" / f"{detector}.txt"
    rows = np.loadtxt(det, delimiter=",", ndmin=2)
    s = rows[:, 6]
    transforms = {"affine": 100.0 * s - 50.0, "logit-like": np.arctan(s) * 3.0 - 7.0,
                  "negative": -1.0 / (s + 10.0)}
    config = pt.TrackerConfig.image_plane()
    reference = pt.track_sequence(det, seq / "seqinfo.ini", config)
    assert len(reference["ids"]) > 100
    for name, t in transforms.items():
        # strictly increasing on these scores: every pair keeps its order and its ties
        assert np.array_equal(np.sign(np.subtract.outer(t, t)), np.sign(np.subtract.outer(s, s)))
        moved = rows.copy()
        moved[:, 6] = t
        path = tmp_path / f"{name}.txt"
        np.savetxt(path, moved, delimiter=",", fmt="%.17g")
        got = pt.track_sequence(path, seq / "seqinfo.ini", config)
        for key in ("frame", "ids", "boxes", "scores"):
            np.testing.assert_array_equal(got[key], reference[key], err_msg=f"{name}: {key}")


def _crossing(seed: int, angle_deg: float, speed: float, clutter: float) -> tuple[bool, int]:
    """Two pedestrians (100 px tall) walk through the same point at frame 30 from directions
    `angle_deg` apart at `speed` box heights per second (30 fps), each detected with probability
    0.9 (boxes jittered by 2 % of the height); `clutter` false detections per frame, uniform over
    the 1280 x 720 image. Returns (identities kept, crossings judged): kept when the track that
    covers a pedestrian 10 frames before the crossing covers the same pedestrian 10 frames after."""
    rng = np.random.default_rng(seed)
    h, w = 100.0, 40.0
    fps, frames, meet = 30.0, 60, 30
    centre = np.array([640.0, 500.0])
    headings = np.radians([0.0, angle_deg]) + rng.uniform(0, 2 * np.pi)
    v = speed * h * np.column_stack([np.cos(headings), np.sin(headings)]) / fps  # px / frame
    config = pt.TrackerConfig.image_plane()
    config.surveillance_area = 1280.0 * 720.0
    config.default_dt = 1.0 / fps
    tracker = pt.Tracker(config)
    owner: dict[int, list[int]] = {0: [], 1: []}
    for k in range(frames):
        foot = centre + (k - meet) * v
        boxes, scores, truth = [], [], []
        for p in range(2):
            if rng.random() < 0.9:
                x, y = foot[p] + rng.normal(0, 0.02 * h, 2)
                boxes.append([x - w / 2, y - h, x + w / 2, y])
                scores.append(rng.uniform(0.6, 1.0))
                truth.append(p)
        for _ in range(rng.poisson(clutter)):
            x, y = rng.uniform([w, h], [1280 - w, 720])
            boxes.append([x - w / 2, y - h, x + w / 2, y])
            scores.append(rng.uniform(0.0, 0.8))
            truth.append(-1)
        res = tracker.step(np.array(boxes).reshape(-1, 4), np.array(scores), timestamp=k / fps)
        if k in (meet - 10, meet + 10):
            for p in range(2):
                # the confirmed track nearest to the pedestrian's true foot point
                tb = res.boxes[res.confirmed]
                ids = res.ids[res.confirmed]
                if len(ids) == 0:
                    owner[p].append(-1)
                    continue
                feet = np.column_stack([(tb[:, 0] + tb[:, 2]) / 2, tb[:, 3]])
                d = np.linalg.norm(feet - foot[p], axis=1)
                owner[p].append(int(ids[np.argmin(d)]) if d.min() < 0.5 * h else -1)
    kept = all(o[0] == o[1] and o[0] >= 0 for o in owner.values()) and owner[0][0] != owner[1][0]
    return kept, 1


@pytest.mark.slow
@pytest.mark.parametrize("clutter", [0.0, 3.0])
def test_two_pedestrians_crossing_keep_their_identities(clutter: float) -> None:
    kept = total = 0
    for angle in (30.0, 60.0, 90.0, 150.0):
        for speed in (0.5, 1.0, 1.5):
            for seed in range(5):
                ok, n = _crossing(1000 * seed + int(angle) + int(10 * speed), angle, speed, clutter)
                kept += ok
                total += n
    assert kept >= 0.95 * total, f"identities kept in {kept} of {total} crossings"
