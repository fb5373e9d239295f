"""pedtrack_cpp.synthetic_views: the projection against OpenCV, the visible fraction against a
pixel raster, the clutter against the Poisson law, determinism, and the written scene read back
and scored (ground truth against itself: 100)."""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from pedtrack_cpp import _core
from pedtrack_cpp.ground_plane import evaluate_ground_plane, ground_truth_world
from pedtrack_cpp.synthetic_views import (
    PROFILES,
    DetectorProfile,
    calibration_cameras,
    camera_projection,
    detection_probability,
    make_multiview_scene,
    person_boxes,
    scene_name,
    visible_fractions,
)

SEQ = "PETS09-S2L1"
VIEWS = ["View_001", "View_003", "View_004", "View_005", "View_006", "View_007", "View_008"]


def _cal(data: Path) -> Path:
    return data / "calibration" / SEQ / "calibration.json"


def _quiet(**changes: object) -> DetectorProfile:
    """frcnn-like with some parts switched off."""
    return dataclasses.replace(PROFILES["frcnn-like"], **changes)


def test_the_calibration_lists_the_seven_views(data: Path) -> None:
    assert calibration_cameras(_cal(data)) == VIEWS


@pytest.mark.parametrize("view", VIEWS)
def test_projection_equals_opencv_and_maps_back_to_the_ground(data: Path, view: str) -> None:
    """Feet and heads of every gt position, through our camera model, equal cv2.projectPoints
    within 1e-6 px in and around the image (relative 1e-9 far outside it); the in-image feet map back to the same ground point through the C++
    undistortion and ray-plane intersection (GroundPlane.to_ground) within 1e-6 m."""
    cv2 = pytest.importorskip("cv2", reason="OpenCV (the models extra) is not installed")
    plane = _core.read_calibration(_cal(data), view).plane
    cam = plane.camera
    world = ground_truth_world(data / "MOT15" / "train" / SEQ / "gt" / "gt.txt")["world"]
    pts = np.vstack([np.c_[world, np.zeros(len(world))], np.c_[world, np.full(len(world), 1.8)]])
    pix, ok = camera_projection(cam, pts)
    depth = pts @ cam.R[2] + cam.t.ravel()[2]
    assert np.array_equal(ok, depth > 0)  # r_max is far outside these views for every point
    rvec, _ = cv2.Rodrigues(cam.R)
    ref, _ = cv2.projectPoints(pts[ok], rvec, cam.t.ravel(), cam.K, cam.distortion.ravel())
    ref = ref.reshape(-1, 2)
    near = (np.abs(ref - [384, 288]) < [1152, 864]).all(axis=1)  # the image and its margins
    assert near.sum() > 1000
    np.testing.assert_allclose(pix[ok][near], ref[near], rtol=0, atol=1e-6)
    np.testing.assert_allclose(pix[ok], ref, rtol=1e-9)  # far outside: pixels up to 1e12
    n = len(world)
    feet, fok = pix[:n], ok[:n]
    inside = fok & (feet[:, 0] >= 0) & (feet[:, 0] < 768) & (feet[:, 1] >= 0) & (feet[:, 1] < 576)
    assert inside.sum() > 1000
    np.testing.assert_allclose(plane.to_ground(feet[inside]), world[inside], rtol=0, atol=1e-6)
    boxes = person_boxes(cam, world, np.full(n, 1.8))
    bok = boxes["ok"]
    assert not (bok & ~fok).any() and bok[inside].all()  # everyone in view has a box
    b = boxes["boxes"][inside]
    np.testing.assert_allclose(b[:, 0] + 0.5 * b[:, 2], feet[inside, 0], rtol=0, atol=1e-9)
    np.testing.assert_allclose(b[:, 1] + b[:, 3], feet[inside, 1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(b[:, 3], feet[inside, 1] - pix[n:][inside, 1], rtol=0, atol=1e-9)
    np.testing.assert_allclose(b[:, 2], 0.4 * b[:, 3], rtol=1e-12)  # no one in view has the width cap
    centre = -cam.R.T @ cam.t.ravel()
    mid = np.c_[world, np.full(n, 0.9)]
    np.testing.assert_allclose(boxes["depth"], np.linalg.norm(mid - centre, axis=1), rtol=1e-12)


def test_a_point_beyond_the_distortion_fold_is_not_projected(data: Path) -> None:
    """View_004 (k2 = -1.5): the radial map r (1 + k1 r^2 + k2 r^4 + k3 r^6), sampled, first
    decreases at r_max; points inside it project, points beyond it do not."""
    cam = _core.read_calibration(_cal(data), "View_004").plane.camera
    k1, k2, _, _, k3 = cam.distortion.ravel()
    r = np.linspace(0, 2, 2_000_001)
    f = r * (1 + k1 * r**2 + k2 * r**4 + k3 * r**6)
    r_fold = r[np.argmax(np.diff(f) < 0)]
    assert 0.3 < r_fold < 1.0
    # camera-frame points at radius r_fold -/+ 1e-3, 10 m ahead, to the world
    radii = np.array([r_fold - 1e-3, r_fold + 1e-3])
    xc = np.c_[radii * 10.0, np.zeros(2), np.full(2, 10.0)]
    world = (xc - cam.t.ravel()) @ cam.R  # R^T (X_c - t), row-wise
    _, ok = camera_projection(cam, world)
    assert ok.tolist() == [True, False]


def _raster_visible(boxes: np.ndarray, depth: np.ndarray, width: int, height: int,
                    step: float) -> np.ndarray:
    """Brute force: the share of each box's area covered by the image's raster cells (of
    side `step`, by their centres) that it holds and no nearer box holds."""
    cx, cy = np.meshgrid(np.arange(step / 2, width, step), np.arange(step / 2, height, step),
                         indexing="ij")

    def holds(b: np.ndarray) -> np.ndarray:
        return (cx >= b[0]) & (cx < b[0] + b[2]) & (cy >= b[1]) & (cy < b[1] + b[3])

    out = np.zeros(len(boxes))
    for i, b in enumerate(boxes):
        seen = holds(b)
        for j, o in enumerate(boxes):
            if depth[j] < depth[i]:
                seen &= ~holds(o)
        out[i] = seen.sum() * step * step / (b[2] * b[3])
    return out


@pytest.mark.parametrize("trial", range(6))
def test_visible_fraction_equals_a_pixel_raster(trial: int) -> None:
    """Boxes on a quarter-pixel lattice, some out of the 40 x 30 image, some at equal depth
    (which do not occlude each other): the exact area equals the raster count at 1/4 px."""
    rng = np.random.default_rng(trial)
    n = 7
    xy = rng.integers(-40, 150, size=(n, 2)) / 4.0
    wh = rng.integers(8, 80, size=(n, 2)) / 4.0
    boxes = np.c_[xy, wh]
    depth = rng.integers(0, 4, n).astype(float)  # ties on purpose
    got = visible_fractions(boxes, depth, 40, 30)
    ref = _raster_visible(boxes, depth, 40, 30, 0.25)
    np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12)
    assert (got > 0).any() and (got < 1).any()


def test_visible_fraction_hand_case() -> None:
    """A 10 x 10 box half behind a nearer one and a quarter out of the image: 1/4 visible."""
    boxes = np.array([[5.0, 0.0, 10.0, 10.0], [0.0, -5.0, 10.0, 20.0], [20, 0, 5, 5]])
    got = visible_fractions(boxes, np.array([2.0, 1.0, 0.5]), 12.5, 100)
    np.testing.assert_allclose(got, [0.25, 0.75, 0.0], atol=1e-15)


def test_detection_probability_ramp() -> None:
    p = _quiet(miss=0.1, occluded_below=0.4, visible_above=0.8)
    got = detection_probability(p, np.array([0.0, 0.4, 0.6, 0.8, 1.0]))
    np.testing.assert_allclose(got, [0.0, 0.0, 0.45, 0.9, 0.9], atol=1e-15)


def test_bad_profiles_are_named() -> None:
    with pytest.raises(ValueError, match=r"'x': miss must be in \[0, 1\], got 1.5"):
        _quiet(name="x", miss=1.5)
    with pytest.raises(ValueError, match="occluded_below < visible_above"):
        _quiet(occluded_below=0.9, visible_above=0.5)
    with pytest.raises(ValueError, match="false_score must be Beta"):
        _quiet(false_score=(0.0, 1.0))
    with pytest.raises(ValueError, match="clutter_rate must be finite"):
        _quiet(clutter_rate=math.inf)


def _rows_per_frame(det: Path, frames: int) -> np.ndarray:
    d = _core.read_detections(det)
    return np.bincount(d["frame"], minlength=frames + 1)[1:]


def test_clutter_follows_the_poisson_law_and_its_scores_the_beta(data: Path,
                                                                 tmp_path: Path) -> None:
    """No person detected (miss = 1): every box is clutter. Over 2 x 795 frames the count per
    frame has mean lambda = 2 (within 4 standard errors), its histogram fits Poisson(2)
    (chi-square p > 1e-3, scipy), scores have the Beta's mean on the profile's range, and the
    share of feet above the horizon in View_007 is the share of its rows [8, 576) that see no
    ground (a grid of GroundPlane.sees_ground, within 4 binomial standard errors + 1%)."""
    stats = pytest.importorskip("scipy.stats")
    lam = 2.0
    profile = _quiet(name="clutter", miss=1.0, clutter_rate=lam, false_score=(2.0, 5.0),
                     score_range=(-1.0, 9.0))
    scene = make_multiview_scene(tmp_path, data_dir=data, profile=profile, seed=3,
                                 views=["View_001", "View_007"])
    counts = np.concatenate([_rows_per_frame(scene / v / "det" / "det.txt", 795)
                             for v in ("View_001", "View_007")])
    assert len(counts) == 1590
    assert abs(counts.mean() - lam) < 4 * math.sqrt(lam / len(counts))
    k = np.arange(0, 7)
    observed = np.array([(counts == i).sum() for i in k[:-1]] + [(counts >= 6).sum()])
    pmf = stats.poisson.pmf(k[:-1], lam)
    expected = len(counts) * np.r_[pmf, 1 - pmf.sum()]
    assert stats.chisquare(observed, expected).pvalue > 1e-3
    d = _core.read_detections(scene / "View_007" / "det" / "det.txt")
    s = d["scores"]
    assert s.min() >= -1.0 and s.max() <= 9.0
    assert abs(s.mean() - (-1 + 10 * 2 / 7)) < 4 * s.std() / math.sqrt(len(s))
    plane = _core.read_calibration(_cal(data), "View_007").plane
    u, v = np.meshgrid(np.arange(0.5, 768), np.arange(8.5, 576))
    sky_share = 1 - plane.sees_ground(np.c_[u.ravel(), v.ravel()]).mean()
    b = d["boxes"]
    feet = np.c_[b[:, 0] + b[:, 2] / 2, b[:, 1] + b[:, 3]]
    above = 1 - plane.sees_ground(feet).mean()
    assert sky_share > 0.05
    assert abs(above - sky_share) < 4 * math.sqrt(sky_share * (1 - sky_share) / len(b)) + 0.01


def test_noise_free_detections_are_the_clipped_true_boxes(data: Path, tmp_path: Path) -> None:
    """No miss, no noise, no clutter, detected from any visible share: every detection is a
    view gt box clipped to the image, and a frame has no more detections than gt rows."""
    profile = _quiet(name="exact", miss=0.0, box_noise=0.0, clutter_rate=0.0,
                     occluded_below=0.0, visible_above=1e-9)
    scene = make_multiview_scene(tmp_path, data_dir=data, profile=profile, seed=0,
                                 views=["View_008"], frames=120)
    det = _core.read_detections(scene / "View_008" / "det" / "det.txt")
    gt = _core.read_ground_truth(scene / "View_008" / "gt" / "gt.txt")
    g = gt["boxes"]
    clipped = np.c_[np.clip(g[:, 0], 0, 768), np.clip(g[:, 1], 0, 576),
                    np.clip(g[:, 0] + g[:, 2], 0, 768), np.clip(g[:, 1] + g[:, 3], 0, 576)]
    assert len(det["frame"]) > 200
    for f in np.unique(det["frame"]):
        d = det["boxes"][det["frame"] == f]
        c = clipped[gt["frame"] == f]
        assert len(d) <= len(c)
        dx = np.c_[d[:, :2], d[:, :2] + d[:, 2:]]
        err = np.abs(dx[:, None, :] - c[None, :, :]).max(axis=2).min(axis=1)
        assert err.max() < 2e-3, (f, err)


def _files(scene: Path) -> dict[str, str]:
    return {str(p.relative_to(scene)): p.read_text() for p in sorted(scene.rglob("*"))
            if p.is_file()}


def test_same_seed_same_files_and_subsets_are_the_same_rows(data: Path, tmp_path: Path) -> None:
    """Same seed: identical files; another seed: other detections; fewer frames or views: the
    same rows for those frames and views (the streams are keyed by seed, view and frame)."""
    views = ["View_001", "View_005"]
    a = make_multiview_scene(tmp_path / "a", data_dir=data, profile="acf-like", seed=7,
                             views=views, frames=60)
    b = make_multiview_scene(tmp_path / "b", data_dir=data, profile="acf-like", seed=7,
                             views=views, frames=60)
    c = make_multiview_scene(tmp_path / "c", data_dir=data, profile="acf-like", seed=8,
                             views=views, frames=60)
    assert a.name == scene_name(PROFILES["acf-like"], 7) == "PETS09-S2L1-acf-like-seed7"
    fa = _files(a)
    assert fa == _files(b)
    fc = _files(c)
    assert fa["View_001/det/det.txt"] != fc["View_001/det/det.txt"]
    assert fa["View_001/gt/gt.txt"] != fc["View_001/gt/gt.txt"]  # the person heights differ
    assert fa["gt/gt.txt"] == fc["gt/gt.txt"]  # the world gt does not
    d = make_multiview_scene(tmp_path / "d", data_dir=data, profile="acf-like", seed=7,
                             views=["View_005"], frames=30)
    rows30 = [r for r in fa["View_005/det/det.txt"].splitlines() if int(r.split(",")[0]) <= 30]
    assert _files(d)["View_005/det/det.txt"].splitlines() == rows30


def test_the_scene_reads_back_and_its_gt_scores_100_against_itself(data: Path,
                                                                   tmp_path: Path) -> None:
    """Every file reads with the project's readers; boxes lie in the image; each view's gt
    rows are its persons in view with the world gt's positions; the scene gt, written as a
    result, scores MOTA = IDF1 = 100 on ground distance (evaluate_ground_plane), and so does a
    view's gt against the view."""
    scene = make_multiview_scene(tmp_path, data_dir=data, profile="frcnn-like", seed=1)
    info = _core.read_seqinfo(scene / "seqinfo.ini")
    assert (info["name"], info["seq_length"], info["frame_rate"]) == (scene.name, 795, 7.0)
    world = _core.read_ground_truth(scene / "gt" / "gt.txt")
    pets = _core.read_ground_truth(data / "MOT15" / "train" / SEQ / "gt" / "gt.txt")
    assert len(world["frame"]) == len(pets["frame"]) == 4650 and (world["consider"] == 1).all()
    np.testing.assert_allclose(world["world"][:, :2], pets["world"][:, :2], atol=1e-6)
    where = {(f, i): w for f, i, w in zip(world["frame"], world["id"], world["world"][:, :2])}
    for view in VIEWS:
        seq = scene / view
        vi = _core.read_seqinfo(seq / "seqinfo.ini")
        assert (vi["name"], vi["im_width"], vi["im_height"], vi["seq_length"]) == \
            (view, 768, 576, 795)  # fmt: skip
        det = _core.read_detections(seq / "det" / "det.txt")
        b = det["boxes"]
        assert len(b) > 1000 and (b[:, 2:] >= 1).all()
        assert (b[:, :2] >= 0).all() and (b[:, 0] + b[:, 2] <= 768).all()
        assert (b[:, 1] + b[:, 3] <= 576).all()
        assert (det["scores"] >= 0).all() and (det["scores"] <= 1).all()
        g = _core.read_ground_truth(seq / "gt" / "gt.txt")
        feet = np.c_[g["boxes"][:, 0] + g["boxes"][:, 2] / 2, g["boxes"][:, 1] + g["boxes"][:, 3]]
        assert (feet >= 0).all() and (feet[:, 0] < 768.001).all() and (feet[:, 1] < 576.001).all()
        ref = np.array([where[(f, i)] for f, i in zip(g["frame"], g["id"])])
        np.testing.assert_allclose(g["world"][:, :2], ref, atol=1e-6)
    res = tmp_path / "res"
    res.mkdir()
    shutil.copy(scene / "gt" / "gt.txt", res / f"{scene.name}.txt")
    shutil.copy(scene / "View_004" / "gt" / "gt.txt", res / "View_004.txt")
    m = evaluate_ground_plane(tmp_path, res, [scene.name])[scene.name]
    assert (m["MOTA"], m["IDF1"], m["IDSW"], m["FP"], m["FN"]) == (100.0, 100.0, 0, 0, 0)
    m = evaluate_ground_plane(scene, res, ["View_004"])["View_004"]
    assert (m["MOTA"], m["IDF1"]) == (100.0, 100.0)


def test_unknown_names_are_errors(data: Path, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="camera 'View_002' is not in .*View_001, View_003"):
        make_multiview_scene(tmp_path, data_dir=data, profile="acf-like", seed=0,
                             views=["View_002"])
    with pytest.raises(ValueError, match="unknown detector profile 'hog'; known: frcnn-like"):
        make_multiview_scene(tmp_path, data_dir=data, profile="hog", seed=0)
    with pytest.raises(ValueError, match=r"frames must be in \[1, 795\]"):
        make_multiview_scene(tmp_path, data_dir=data, profile="acf-like", seed=0, frames=796)
