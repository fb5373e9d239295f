"""Tests of pedtrack_cpp.ground_plane (and the bound C++ maps): the PETS09-S2L1 calibration
against its ground truth, round trips, homography fitting, the 3D metric against a brute-force
CLEAR MOT / IDF1, the command lines and their errors."""

from __future__ import annotations

import itertools
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import _core
from pedtrack_cpp.cli import main
from pedtrack_cpp.ground_plane import (
    detection_foot_points,
    evaluate_ground_plane,
    fit_homography,
    foot_points,
    ground_truth_world,
    track_sequence_ground,
)
from pedtrack_cpp.mot import write_sequence_results

SEQ = "PETS09-S2L1"
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
_EXE = os.environ.get("PEDTRACK_MOT_EXE") or shutil.which("pedtrack-mot")


def _calibration_path(data: Path) -> Path:
    return data / "calibration" / SEQ / "calibration.json"


def _seq(data: Path) -> Path:
    return data / "MOT15" / "train" / SEQ


# ---- the PETS09-S2L1 calibration against its ground truth -----------------------------------


def test_gt_world_positions_project_onto_the_foot_points(data: Path) -> None:
    cal = _core.read_calibration(_calibration_path(data), "View_001")
    gt = ground_truth_world(_seq(data) / "gt" / "gt.txt")
    pixels = cal.plane.to_image(gt["world"])
    err = np.linalg.norm(pixels - foot_points(gt["boxes"]), axis=1)
    assert len(err) > 4000
    assert np.median(err) < 5.0


def test_foot_points_back_project_onto_the_world_positions(data: Path) -> None:
    cal = _core.read_calibration(_calibration_path(data), "View_001")
    gt = ground_truth_world(_seq(data) / "gt" / "gt.txt")
    ground = cal.plane.to_ground(foot_points(gt["boxes"]))
    err = np.linalg.norm(ground - gt["world"], axis=1)
    assert np.median(err) < 0.15


def test_first_camera_is_the_default_and_units_are_millimetres(data: Path) -> None:
    first = _core.read_calibration(_calibration_path(data))
    assert first.camera == "View_001"
    metres = _core.read_calibration(_calibration_path(data), "View_001", "m")
    np.testing.assert_allclose(metres.plane.camera.t, 1000.0 * first.plane.camera.t)


# ---- synthetic maps ---------------------------------------------------------------------------


def _synthetic_camera() -> object:
    cam = _core.PinholeCamera()
    cam.K = np.array([[900.0, 0.0, 640.0], [0.0, 905.0, 360.0], [0.0, 0.0, 1.0]])
    cam.distortion = np.array([-0.2, 0.08, 0.001, -0.002, -0.01])
    pitch = 0.45
    forward = np.array([0.0, math.cos(pitch), -math.sin(pitch)])
    right = np.array([1.0, 0.0, 0.0])
    r = np.vstack([right, np.cross(forward, right), forward])
    cam.R = r
    cam.t = -r @ np.array([3.0, -12.0, 6.0])
    return cam


def test_world_image_world_round_trip_is_exact() -> None:
    plane = _core.GroundPlane.from_camera(_synthetic_camera())
    rng = np.random.default_rng(0)
    world = np.column_stack([rng.uniform(-3, 9, 500), rng.uniform(-2, 20, 500)])
    back = plane.to_ground(plane.to_image(world))
    np.testing.assert_allclose(back, world, rtol=0, atol=1e-9)


def test_covariance_grows_with_distance() -> None:
    plane = _core.GroundPlane.from_camera(_synthetic_camera())
    feet = plane.to_image(np.array([[3.0, -4.0], [3.0, 18.0]]))
    h = 80.0  # the same box height for both: the growth is the projection's
    boxes = np.column_stack([feet[:, 0] - 10, feet[:, 1] - h, feet[:, 0] + 10, feet[:, 1]])
    positions, cov = _core.foot_points_to_ground(plane, boxes)
    np.testing.assert_allclose(positions, [[3.0, -4.0], [3.0, 18.0]], atol=1e-9)
    assert np.linalg.det(cov[1]) > 20 * np.linalg.det(cov[0])
    # first order: J Sigma_px J^T with J from central differences of to_ground
    noise = _core.FootPointNoise()
    sx, sy = noise.x_ratio * noise.sigma * h, noise.sigma * h
    eps = 1e-4
    for k in range(2):
        jac = np.column_stack([
            (plane.to_ground(feet[[k]] + d) - plane.to_ground(feet[[k]] - d))[0] / (2 * eps)
            for d in (np.array([[eps, 0.0]]), np.array([[0.0, eps]]))])  # fmt: skip
        expected = jac @ np.diag([sx**2, sy**2]) @ jac.T
        np.testing.assert_allclose(cov[k], expected, rtol=1e-5)


def test_fit_homography_recovers_a_known_homography_from_noisy_points() -> None:
    h_true = np.array([[0.02, 0.001, -6.0], [0.0005, 0.05, -9.0], [0.00001, 0.0021, 1.0]])
    rng = np.random.default_rng(1)
    image = np.column_stack([rng.uniform(0, 1280, 300), rng.uniform(200, 720, 300)])
    g = np.c_[image, np.ones(len(image))] @ h_true.T
    ground = g[:, :2] / g[:, 2:]
    exact = fit_homography(image, ground)
    np.testing.assert_allclose(exact / exact[2, 2], h_true / h_true[2, 2], rtol=1e-7, atol=1e-12)
    noisy = fit_homography(image + rng.normal(0, 0.5, image.shape), ground)
    plane_true = _core.GroundPlane.from_homography(h_true)
    plane_fit = _core.GroundPlane.from_homography(noisy)
    test_px = np.column_stack([rng.uniform(0, 1280, 100), rng.uniform(200, 720, 100)])
    err = np.linalg.norm(plane_fit.to_ground(test_px) - plane_true.to_ground(test_px), axis=1)
    spread = np.linalg.norm(plane_true.jacobian(np.array([640.0, 460.0])) @ [0.5, 0.5])
    assert np.median(err) < spread  # the fit's error is below one point's noise
    with pytest.raises(ValueError, match="at least 4 point pairs"):
        fit_homography(image[:3], ground[:3])


def test_calibrate_from_gt_fits_pets(data: Path, tmp_path: Path, capsys) -> None:
    out = tmp_path / "h.json"
    assert main(["calibrate", "--from-gt", str(_seq(data)), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "reprojection error" in text
    doc = json.loads(out.read_text())
    assert doc["reprojection_px"]["median"] < 5.0
    assert doc["backprojection_m"]["median"] < 0.15
    cal = _core.read_calibration(out)
    assert not cal.plane.has_camera
    assert _core.surveillance_area(cal, 768, 576) > 100.0  # the convex hull of the gt


# ---- the tracker with per-measurement covariances ---------------------------------------------


def test_frame_result_reports_positions_in_the_trackers_frame() -> None:
    tracker = pt.Tracker(pt.TrackerConfig())
    boxes = np.array([[0.0, 0.0, 10.0, 30.0], [50.0, 0.0, 60.0, 30.0]])
    positions = np.array([[1.5, 2.5], [-4.0, 7.0]])
    cov = np.array([np.diag([0.04, 0.09]), np.diag([0.25, 0.5])])
    r = tracker.step(boxes, np.ones(2), positions=positions, position_covariances=cov,
                     timestamp=0.0)
    np.testing.assert_array_equal(r.positions, positions)  # born where measured
    with pytest.raises(ValueError, match=r"position_covariances\[1\] must be a finite symmetric"):
        tracker.step(boxes, np.ones(2), positions=positions,
                     position_covariances=np.array([np.eye(2), -np.eye(2)]), timestamp=0.1)


# ---- 3D evaluation against a brute-force CLEAR MOT and IDF1 -----------------------------------


def _brute_force(gt: dict, hyp: dict, thr: float) -> dict:
    """CLEAR MOT (Bernardin and Stiefelhagen 2008) and IDF1 (Ristani et al. 2016) by
    enumeration: per frame, matches of the previous frame are kept while within thr, then the
    rest is matched by the assignment with the most pairs and, among those, the least distance
    (every injective map tried); IDF1 tries every one-to-one map of gt ids to track ids."""
    frames = sorted(set(gt["frame"]) | set(hyp["frame"]))
    last: dict[int, int] = {}
    tp = fp = fn = sw = 0
    dist_sum = 0.0
    num_gt = len(gt["frame"])
    for f in frames:
        gi = [(int(i), w) for i, w, fr in zip(gt["id"], gt["world"], gt["frame"]) if fr == f]
        hi = [(int(i), w) for i, w, fr in zip(hyp["id"], hyp["world"], hyp["frame"]) if fr == f]
        d = {(g, h): float(np.linalg.norm(gw - hw)) for g, gw in gi for h, hw in hi}
        match = {}
        for g, _ in gi:
            h = last.get(g)
            if h is not None and (g, h) in d and d[(g, h)] <= thr:
                match[g] = h
        free_g = [g for g, _ in gi if g not in match]
        free_h = [h for h, _ in hi if h not in match.values()]
        best = (0, 0.0, {})
        for k in range(min(len(free_g), len(free_h)), 0, -1):
            for gs in itertools.combinations(free_g, k):
                for hs in itertools.permutations(free_h, k):
                    pairs = list(zip(gs, hs))
                    if all(d[p] <= thr for p in pairs):
                        cost = sum(d[p] for p in pairs)
                        if k > best[0] or (k == best[0] and cost < best[1]):
                            best = (k, cost, dict(pairs))
            if best[0]:
                break
        for g, h in best[2].items():
            if g in last and last[g] != h:
                sw += 1
            match[g] = h
        for g, h in match.items():
            last[g] = h
            dist_sum += d[(g, h)]
        tp += len(match)
        fp += len(hi) - len(match)
        fn += len(gi) - len(match)
    g_ids, h_ids = sorted(set(map(int, gt["id"]))), sorted(set(map(int, hyp["id"])))
    co = {}
    for g in g_ids:
        for h in h_ids:
            n = 0
            for f in frames:
                gw = [w for i, w, fr in zip(gt["id"], gt["world"], gt["frame"]) if fr == f and i == g]
                hw = [w for i, w, fr in zip(hyp["id"], hyp["world"], hyp["frame"]) if fr == f and i == h]
                n += bool(gw and hw and np.linalg.norm(gw[0] - hw[0]) <= thr)
            co[(g, h)] = n
    idtp = 0
    small, large, flip = (g_ids, h_ids, False) if len(g_ids) <= len(h_ids) else (h_ids, g_ids, True)
    for perm in itertools.permutations(large, len(small)):
        s = sum(co[(b, a) if flip else (a, b)] for a, b in zip(small, perm))
        idtp = max(idtp, s)
    return {"MOTA": 100.0 * (1 - (fn + fp + sw) / num_gt), "IDSW": sw, "FP": fp, "FN": fn,
            "IDF1": 100.0 * 2 * idtp / (num_gt + len(hyp["frame"])),
            "MOTP_m": dist_sum / tp if tp else float("nan")}  # fmt: skip


def _write_case(root: Path, gt: dict, hyp: dict) -> tuple[Path, Path]:
    seq = root / "gt_split" / "S"
    (seq / "gt").mkdir(parents=True)
    res = root / "res"
    res.mkdir()
    with open(seq / "gt" / "gt.txt", "w") as f:
        for fr, i, w in zip(gt["frame"], gt["id"], gt["world"]):
            f.write(f"{fr},{i},10,10,20,50,1,{float(w[0])!r},{float(w[1])!r},0\n")
    pt.write_results(res / "S.txt", np.asarray(hyp["frame"]), np.asarray(hyp["id"]),
                     np.tile([10.0, 10, 20, 50], (len(hyp["frame"]), 1)),
                     np.ones(len(hyp["frame"])), np.asarray(hyp["world"], dtype=float))
    return root / "gt_split", res


def _case(frames: int, offset: float) -> tuple[dict, dict]:
    gt = {"frame": list(range(1, frames + 1)), "id": [1] * frames,
          "world": [np.array([0.3 * k, 1.0]) for k in range(frames)]}  # fmt: skip
    hyp = {"frame": gt["frame"], "id": [7] * frames,
           "world": [w + np.array([0.0, offset]) for w in gt["world"]]}  # fmt: skip
    return gt, hyp


@pytest.mark.parametrize(("offset", "mota", "idf1"), [(0.99, 100.0, 100.0), (1.01, -100.0, 0.0)])
def test_a_match_at_0_99_m_counts_and_at_1_01_m_does_not(tmp_path: Path, offset: float,
                                                           mota: float, idf1: float) -> None:
    gt, hyp = _case(5, offset)
    split, res = _write_case(tmp_path, gt, hyp)
    m = evaluate_ground_plane(split, res, max_dist=1.0)["S"]
    assert m["MOTA"] == pytest.approx(mota)
    assert m["IDF1"] == pytest.approx(idf1)
    bf = _brute_force({k: np.asarray(v) for k, v in gt.items()},
                      {k: np.asarray(v) for k, v in hyp.items()}, 1.0)
    assert bf["MOTA"] == pytest.approx(mota) and bf["IDF1"] == pytest.approx(idf1)


@pytest.mark.parametrize("seed", range(6))
def test_3d_metrics_match_brute_force_on_random_cases(tmp_path: Path, seed: int) -> None:
    rng = np.random.default_rng(seed)
    gt = {"frame": [], "id": [], "world": []}
    hyp = {"frame": [], "id": [], "world": []}
    starts = rng.uniform(0, 3, (3, 2))
    for f in range(1, 9):
        for g in range(3):
            if rng.random() < 0.85:
                w = starts[g] + 0.2 * f
                gt["frame"].append(f); gt["id"].append(g + 1); gt["world"].append(w)  # noqa: E702
        for h in range(3):  # tracks near the targets, swapping and drifting
            if rng.random() < 0.8:
                g = (h + (f > 4 and seed % 2)) % 3
                w = starts[g] + 0.2 * f + rng.normal(0, 0.6, 2)
                hyp["frame"].append(f); hyp["id"].append(h + 10); hyp["world"].append(w)  # noqa: E702
    split, res = _write_case(tmp_path, gt, hyp)
    m = evaluate_ground_plane(split, res, max_dist=1.0)["S"]
    bf = _brute_force({k: np.asarray(v) for k, v in gt.items()},
                      {k: np.asarray(v) for k, v in hyp.items()}, 1.0)
    for key in ("FP", "FN", "IDSW"):
        assert m[key] == bf[key], key
    assert m["MOTA"] == pytest.approx(bf["MOTA"], abs=1e-9)
    assert m["IDF1"] == pytest.approx(bf["IDF1"], abs=1e-9)
    assert m["MOTP_m"] == pytest.approx(bf["MOTP_m"], abs=1e-9)


# ---- the command lines and their errors -------------------------------------------------------


def _error(capsys) -> str:
    return " ".join(capsys.readouterr().err.split())


def test_malformed_calibration_names_the_file_and_the_field(data: Path, tmp_path: Path,
                                                            capsys) -> None:
    doc = json.loads(_calibration_path(data).read_text())
    del doc["View_001"]["R"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc, indent=1))
    rc = main(["track", str(_seq(data)), "--calibration", str(bad), "--out", str(tmp_path / "r")])
    assert rc == 2
    err = _error(capsys)
    assert f"{bad}:" in err and "field 'View_001.R' is missing" in err


def test_camera_looking_above_the_horizon_names_the_file_and_the_field(data: Path,
                                                                        tmp_path: Path,
                                                                        capsys) -> None:
    doc = {"units": "m", "cam": {"K": [[800, 0, 384], [0, 800, 288], [0, 0, 1]],
                                 "dist": [0, 0, 0, 0], "R": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
                                 "t": [0, 0, -10]}}  # fmt: skip
    up = tmp_path / "up.json"
    up.write_text(json.dumps(doc))
    rc = main(["track", str(_seq(data)), "--calibration", str(up), "--out", str(tmp_path / "r")])
    assert rc == 2
    assert (f"calibration '{up}', camera 'cam': field 'cam.R': the camera looks above the "
            "horizon") in _error(capsys)  # fmt: skip


def test_foot_point_above_the_horizon_is_left_out_and_counted(data: Path, tmp_path: Path,
                                                               capsys) -> None:
    seq = tmp_path / SEQ
    (seq / "det").mkdir(parents=True)
    (seq / "seqinfo.ini").write_text((_seq(data) / "seqinfo.ini").read_text())
    # row 2: a box whose foot is 200 px above the image, above the horizon (row -90 or so)
    (seq / "det" / "det.txt").write_text("1,-1,300,300,30,80,50\n1,-1,10,-400,20,200,50\n"
                                         "2,-1,302,300,30,80,50\n")  # fmt: skip
    cal = _calibration_path(data)
    rc = main(["track", str(seq), "--calibration", str(cal), "--out", str(tmp_path / "r")])
    assert rc == 0
    out = capsys.readouterr().out
    assert "2 frames, 3 of 3 detections" not in out  # the left-out one is not used
    assert "1 detections on or above the horizon left out" in out
    # malformed input stays an error
    (seq / "det" / "det.txt").write_text("1,-1,300,300,30,80,50\n1,-1,nan,300,30,80,50\n")
    rc = main(["track", str(seq), "--calibration", str(cal), "--out", str(tmp_path / "r2")])
    assert rc == 2
    assert f"{seq / 'det' / 'det.txt'}:2" in _error(capsys)


# ---- where the ground is seen: a synthetic horizon and the seven PETS2009 S2L1 views ------------


def _rolled_camera(pitch: float, roll: float, height: float, f: float = 800.0) -> object:
    """An undistorted 640 x 480 camera `height` m up looking along +y, pitched down by `pitch`
    and rolled by `roll` radians about its optical axis."""
    cam = _core.PinholeCamera()
    cam.K = np.array([[f, 0.0, 320.0], [0.0, f, 240.0], [0.0, 0.0, 1.0]])
    forward = np.array([0.0, math.cos(pitch), -math.sin(pitch)])
    right = np.array([1.0, 0.0, 0.0])
    down = np.cross(forward, right)
    c, s = math.cos(roll), math.sin(roll)
    r = np.vstack([c * right + s * down, -s * right + c * down, forward])
    cam.R = r
    cam.t = -r @ np.array([0.0, 0.0, height])
    return cam


@pytest.mark.parametrize(("pitch", "roll"), [(0.1, 0.0), (0.05, 0.3), (-0.1, -0.2), (0.6, 0.1)])
def test_which_pixels_see_the_ground_matches_a_brute_force_horizon(pitch: float,
                                                                   roll: float) -> None:
    """Brute force: a pixel's ray d = R^T K^-1 (u, v, 1) meets z = 0 in front of the camera iff
    it points down (d_z < 0, the camera being above the ground). Against sees_ground and the
    clutter area's pixel count (A_g, the share of the image below the horizon)."""
    cam = _rolled_camera(pitch, roll, 4.0)
    plane = _core.GroundPlane.from_camera(cam)
    u, v = np.meshgrid(np.arange(0.5, 640, 3.0), np.arange(0.5, 480, 3.0))
    pixels = np.column_stack([u.ravel(), v.ravel()])
    rays = (np.linalg.inv(cam.K) @ np.c_[pixels, np.ones(len(pixels))].T).T @ cam.R
    brute = rays[:, 2] < 0
    # the horizon line itself is ambiguous to rounding: leave out pixels within 1e-9 of it
    clear = np.abs(rays[:, 2]) > 1e-9
    np.testing.assert_array_equal(plane.sees_ground(pixels)[clear], brute[clear])
    assert 0 < brute.mean() < 1 or pitch > 0.3
    with pytest.raises(ValueError, match=r"pixels\[0\]: pixel must be finite"):
        plane.sees_ground(np.array([[np.nan, 1.0]]))
    if not brute.any():
        return
    # independent V: A_g from the brute-force pixel share, the integral of |det d pixel / d
    # ground| over those pixels from central differences of to_image at their ground points
    seen = pixels[brute]
    g = plane.to_ground(seen)
    eps = 1e-6
    dx = (plane.to_image(g + [eps, 0]) - plane.to_image(g - [eps, 0])) / (2 * eps)
    dy = (plane.to_image(g + [0, eps]) - plane.to_image(g - [0, eps])) / (2 * eps)
    det = np.abs(dx[:, 0] * dy[:, 1] - dx[:, 1] * dy[:, 0])
    a_g = brute.mean() * 640 * 480
    expected = a_g**2 / (det.mean() * a_g)
    assert plane.clutter_area(640, 480) == pytest.approx(expected, rel=0.02)
    # at given foot points: A_g / mean |det d pixel / d ground| over those that see the ground
    # (the sky pixels among them are skipped)
    pick = np.random.default_rng(7).choice(len(pixels), 300, replace=False)
    feet = pixels[pick]
    at = brute[pick] & clear[pick]
    if at.any():
        k = np.flatnonzero(brute)
        index = {j: n for n, j in enumerate(k)}
        mean_det = np.mean([det[index[j]] for j in pick[at]])
        feet = np.vstack([feet[at], feet[~brute[pick] & clear[pick]]])
        assert plane.clutter_area_at(640, 480, feet) == pytest.approx(a_g / mean_det, rel=0.02)
    with pytest.raises(ValueError, match="none of the 1 detections' foot points sees the ground"):
        plane.clutter_area_at(640, 480, np.array([[320.0, -1e5]]))


_VIEWS = ["View_001", "View_003", "View_004", "View_005", "View_006", "View_007", "View_008"]
_PERSON = 1.7  # [m], TrackerConfig.kReferencePedestrianHeight


def _view_detections(data: Path, view: str, root: Path) -> tuple[Path, int, dict]:
    """A detection file for `view`: every PETS09-S2L1 gt world position (metres) projected
    through the view's calibration to a box (foot point; height from a 1.7 m person's head,
    width 0.4 of it) where its foot lands in the 768 x 576 image, plus one box per 10 frames
    whose foot lies above the horizon (the number of those). Returns the sequence folder, the
    above-horizon count and the gt restricted to the persons in view (for the 3D score)."""
    cal = _core.read_calibration(_calibration_path(data), view)
    cam = cal.plane.camera
    gt = ground_truth_world(_seq(data) / "gt" / "gt.txt")
    w = gt["world"]
    xc_foot = np.c_[w, np.zeros(len(w))] @ cam.R.T + cam.t
    xc_head = np.c_[w, np.full(len(w), _PERSON)] @ cam.R.T + cam.t
    front = (xc_foot[:, 2] > 0.1) & (xc_head[:, 2] > 0.1)
    foot = np.full((len(w), 2), np.nan)
    foot[front] = cal.plane.to_image(w[front])
    in_image = front & (foot[:, 0] >= 0) & (foot[:, 0] < 768) & (foot[:, 1] >= 0) & \
        (foot[:, 1] < 576)  # fmt: skip
    # box height: the person's head-to-foot extent in the (undistorted) pinhole image
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.abs(cam.K[1, 1] * (xc_foot[:, 1] / xc_foot[:, 2] - xc_head[:, 1] / xc_head[:, 2]))
    rows = [f"{f},-1,{u - 0.2 * hh:.6f},{v - hh:.6f},{0.4 * hh:.6f},{hh:.6f},0.9"
            for f, (u, v), hh in zip(gt["frame"][in_image], foot[in_image], h[in_image])]
    # above the horizon: sees_ground says no for these foot points (checked below)
    u, v = np.meshgrid(np.arange(4.0, 768, 8.0), np.arange(4.0, 576, 8.0))
    grid = np.column_stack([u.ravel(), v.ravel()])
    sky = grid[~cal.plane.sees_ground(grid)]
    above = 0
    if len(sky):
        for k, f in enumerate(range(1, 796, 10)):
            fu, fv = sky[(7 * k) % len(sky)]
            rows.append(f"{f},-1,{fu - 10.0:.6f},{fv - 50.0:.6f},20.0,50.0,0.95")
            above += 1
    seq = root / view / SEQ
    (seq / "det").mkdir(parents=True)
    (seq / "seqinfo.ini").write_text((_seq(data) / "seqinfo.ini").read_text())
    order = sorted(rows, key=lambda r: int(r.split(",")[0]))
    (seq / "det" / "det.txt").write_text("\n".join(order) + "\n")
    return seq, above, {k: v[in_image] for k, v in gt.items()}


@pytest.mark.parametrize("view", _VIEWS)
def test_every_pets_view_tracks_and_leaves_out_the_boxes_above_the_horizon(
        data: Path, tmp_path: Path, view: str, capsys) -> None:
    """Each of the seven calibrated PETS2009 S2L1 views (View_004 looks at people about 100 m
    away through a long lens; View_003 and View_005..008 see the sky in the image's top rows):
    boxes from the gt's world trajectories, plus boxes whose foot is above the horizon. Every
    view tracks; the above-horizon boxes are counted as left out; the tracks, judged at 1 m
    against the gt of the persons in view (py-motmetrics), reach MOTA >= 70 and IDF1 >= 60
    (measured MOTA / IDF1 99.2 / 92.5 on View_001, 92.3 / 83.9 on View_004, 93.3 / 67.9 and
    95.5 / 65.0 on View_005 and View_006, 95.4 / 80.9 and 91.4 / 69.9 on View_007 and View_008,
    whose default V is small: at the false alarms, GroundPlane.clutter_area, 39 and 44 m^2, the
    cameras 2 m up with people 3-20 m away). With V at the detections' foot points
    (GroundPlane.clutter_area_at: 226 and 209 m^2 on View_007 and View_008) every view reaches
    the same bounds."""
    seq, above, gt = _view_detections(data, view, tmp_path)
    out = tmp_path / "res" / view
    rc = main(["track", str(seq), "--calibration", str(_calibration_path(data)), "--camera",
               view, "--out", str(out)])  # fmt: skip
    assert rc == 0, capsys.readouterr().err
    text = capsys.readouterr().out
    assert f", {above} detections on or above the horizon left out" in text
    if view not in ("View_001", "View_004"):
        assert above > 0  # these views see the sky
    assert len(gt["frame"]) > 1000
    split = tmp_path / "gt_split" / view
    (split / SEQ / "gt").mkdir(parents=True)
    with open(split / SEQ / "gt" / "gt.txt", "w") as f:
        for fr, i, b, w in zip(gt["frame"], gt["id"], gt["boxes"], gt["world"]):
            f.write(f"{fr},{i},{b[0]:.3f},{b[1]:.3f},{b[2]:.3f},{b[3]:.3f},1,{w[0]:.6f},"
                    f"{w[1]:.6f},0\n")
    m = evaluate_ground_plane(split, out, [SEQ])[SEQ]
    assert m["MOTA"] >= 70.0, m
    assert m["IDF1"] >= 60.0, m
    # V at the detections' foot points (GroundPlane.clutter_area_at): every view, 007 and 008
    # included, tracks
    cal = _core.read_calibration(_calibration_path(data), view)
    det = seq / "det" / "det.txt"
    config = _core.config_for_ground_plane(_core.preset_config("ground"), seq / "seqinfo.ini",
                                           cal, detection_foot_points(det))  # fmt: skip
    assert config.surveillance_area > cal.plane.clutter_area(768, 576)
    g = track_sequence_ground(det, seq / "seqinfo.ini", config, cal, configured=True)
    at = tmp_path / "res_at" / view
    write_sequence_results(at, SEQ, g["frame"], g["ids"], g["boxes"], g["scores"], g["world"])
    m = evaluate_ground_plane(split, at, [SEQ])[SEQ]
    assert m["MOTA"] >= 70.0, m
    assert m["IDF1"] >= 60.0, m


def test_track_and_eval_on_the_ground_plane_reach_the_targets(data: Path, tmp_path: Path,
                                                              capsys) -> None:
    """PETS09-S2L1, ACF det.txt (the occlusion model's f(v) = v and the static detection map were
    designed on frcnn.txt, MOT17-09 and from principle), the
    defaults, judged at 1 m. The issue's targets are MOTA >= 80 and IDF1 >= 75; measured MOTA
    82.4, IDF1 78.1 with the clutter area of GroundPlane.clutter_area (386 m^2;
    benchmarks/results/ground_plane.md). FootPointNoise.sigma is the measured pixel noise
    (benchmarks/foot_point_noise.py, not PETS09-S2L1), but the change to it was checked here."""
    out = tmp_path / "res"
    assert main(["track", str(_seq(data)), "--calibration", str(_calibration_path(data)),
                 "--out", str(out)]) == 0  # fmt: skip
    rows = np.loadtxt(out / f"{SEQ}.txt", delimiter=",")
    assert rows.shape[1] == 10 and np.all(rows[:, 9] == -1) and not np.all(rows[:, 7] == -1)
    capsys.readouterr()
    assert main(["eval", str(data / "MOT15" / "train"), str(out), "--ground-plane",
                 "--plot", str(tmp_path / "plots")]) == 0  # fmt: skip
    text = capsys.readouterr().out
    assert SEQ in text
    assert (tmp_path / "plots" / f"{SEQ}_birds_eye.png").stat().st_size > 10_000
    m = evaluate_ground_plane(data / "MOT15" / "train", out)[SEQ]
    assert m["MOTA"] >= 80.0
    assert m["IDF1"] >= 75.0


@pytest.mark.parametrize("seq", ["PETS09-S2L1", "TUD-Stadtmitte"])
@pytest.mark.parametrize("det", ["det.txt", "frcnn.txt"])
def test_the_ground_default_matches_or_beats_pixels_projected_to_the_ground(
        data: Path, seq: str, det: str) -> None:
    """On both static-camera sequences with world ground truth and both public detectors, the
    ground-plane default is at least as good, on MOTA and on IDF1 at 1 m, as the image-plane
    default whose foot points are projected through the same calibration
    (benchmarks/ground_plane_pets.py; PETS09-S2L1 View_001, TUD-Stadtmitte the homography
    fitted on its gt). Measured MOTA / IDF1 ground against projected: PETS09-S2L1 ACF 84.1 / 85.6
    against 83.6 / 66.9, frcnn 78.5 / 72.8 against 72.9 / 53.3; TUD-Stadtmitte ACF 33.3 / 54.4
    against 27.9 / 42.9, frcnn 37.3 / 59.4 against 32.5 / 52.2 (in-sample: the foot-point noise
    change that made TUD-Stadtmitte pass, and the duplicate-track rule with its gate, were checked
    on all four)."""
    import ground_plane_pets as gpp

    res = gpp.run(data, seq, det, [], None)
    ground, image = res["ground"], res["image"]
    assert ground["MOTA"] >= image["MOTA"], (ground, image)
    assert ground["IDF1"] >= image["IDF1"], (ground, image)


def test_the_foot_point_noise_default_is_the_measured_pixel_noise(data: Path) -> None:
    """FootPointNoise() against benchmarks/foot_point_noise.py's measurement on the MOT15
    sequences that the ground-plane benchmark does not use (both detectors pooled): sigma
    within 10% (measured 0.079 against 0.083), x_ratio within 15% (0.53 against 0.50)."""
    import foot_point_noise as fpn

    split = data / "MOT15" / "train"
    off = np.concatenate([
        fpn.foot_offsets(split / s / "gt" / "gt.txt", split / s / "det" / d)
        for d in fpn.DETECTORS for s in sorted(p.name for p in split.iterdir())
        if s not in fpn.GROUND_SEQUENCES and (split / s / "det" / d).is_file()])
    assert len(off) > 20_000
    sigma = np.std(off[:, 1])
    noise = _core.FootPointNoise()
    assert noise.sigma == pytest.approx(sigma, rel=0.10)
    assert noise.x_ratio == pytest.approx(np.std(off[:, 0]) / sigma, rel=0.15)


@pytest.mark.skipif(not (_EXE and Path(_EXE).is_file()),
                    reason="pedtrack-mot not found (PEDTRACK_MOT_EXE)")
def test_python_and_executable_write_the_same_ground_plane_file(data: Path,
                                                                tmp_path: Path) -> None:
    cal = _calibration_path(data)
    assert main(["track", str(_seq(data)), "--calibration", str(cal), "--det", "frcnn.txt",
                 "--out", str(tmp_path / "py")]) == 0  # fmt: skip
    exe_out = tmp_path / "exe" / f"{SEQ}.txt"
    subprocess.run([str(_EXE), str(_seq(data)), "--det", "frcnn.txt", "--calibration",
                    str(cal), "-o", str(exe_out)], check=True, capture_output=True)  # fmt: skip
    assert exe_out.read_bytes() == (tmp_path / "py" / f"{SEQ}.txt").read_bytes()
    direct = track_sequence_ground(_seq(data) / "det" / "frcnn.txt", _seq(data) / "seqinfo.ini",
                                   _core.preset_config("ground"), _core.read_calibration(cal))
    assert len(direct["frame"]) == len(exe_out.read_text().splitlines())
