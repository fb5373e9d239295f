"""Measured effect of the two extensions beyond the paper (docs/beyond_the_paper.md).

1. Appearance inside JIPDA: the meeting scenario of tests/python/test_appearance.py over many
   seeds, identities kept with and without embeddings.
2. Camera motion compensation: the panning scenario of tests/python/test_camera.py, and
   ADL-Rundle-6 (static camera, MOT15 train, det/frcnn.txt) tracked with and without CMC,
   evaluated with TrackEval (needs $PEDTRACK_DATA).

    PYTHONPATH=python PEDTRACK_DATA=/work/shared/data python benchmarks/bench_beyond_the_paper.py
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pedtrack_cpp as pt
from pedtrack_cpp import camera

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
import test_appearance as ta  # noqa: E402
import test_camera as tc  # noqa: E402


def meeting(seeds: int) -> None:
    same, other = ta.similarity_samples(100)
    ks, ko = pt.fit_appearance_kappa(same), pt.fit_appearance_kappa(other)
    config = pt.TrackerConfig(surveillance_area=ta.AREA, default_dt=ta.DT)
    config.appearance = pt.AppearanceConfig(kappa_same=ks, kappa_other=ko)
    kin = sum(ta.run_meeting(s, pt.TrackerConfig(surveillance_area=ta.AREA, default_dt=ta.DT),
                             False) for s in range(seeds))
    app = sum(ta.run_meeting(s, config, True) for s in range(seeds))
    print(f"meeting scenario: fitted kappa_same = {ks:.2f}, kappa_other = {ko:.2f}")
    print(f"  identities kept: kinematic JIPDA {kin}/{seeds}, JIPDA + appearance {app}/{seeds}")


def panning(seeds: int) -> None:
    with_ids = [tc.run_pan(True, s) for s in range(seeds)]
    without = [tc.run_pan(False, s) for s in range(seeds)]
    print("panning scenario (6 people):")
    print(f"  distinct confirmed ids, with CMC: mean {np.mean([w[0] for w in with_ids]):.1f}, "
          f"confirmed at end {np.mean([w[1] for w in with_ids]):.1f}")
    print(f"  distinct confirmed ids, without:  mean {np.mean([w[0] for w in without]):.1f}, "
          f"confirmed at end {np.mean([w[1] for w in without]):.1f}")


def adl_rundle_6(methods: list[str]) -> None:
    from pedtrack_cpp.evaluation import evaluate

    root = Path(os.environ["PEDTRACK_DATA"]) / "MOT15" / "train"
    seq = root / "ADL-Rundle-6"
    det = seq / "det" / "frcnn.txt"
    config = pt.TrackerConfig.image_plane()
    config.detection.score_threshold = 0.5
    print("ADL-Rundle-6 (static camera, 525 frames, frcnn detections, image-plane JIPDA):")
    for method in [None, *methods]:
        start = time.perf_counter()
        out = camera.track_sequence_with_images(seq, det, config, cmc=method is not None,
                                                method=method or "flow")
        seconds = time.perf_counter() - start
        with tempfile.TemporaryDirectory() as tmp:
            pt.write_results(Path(tmp) / "ADL-Rundle-6.txt", out["frame"], out["ids"],
                             out["boxes"], out["scores"])
            m = evaluate(root, tmp, ["ADL-Rundle-6"])["ADL-Rundle-6"]
        extra = ""
        if method is not None:
            aff = out["camera_motion"]["affines"][1:]
            shift = np.abs(aff[:, :, 2]).max()
            lin = np.abs(aff[:, :, :2] - np.eye(2)).max()
            extra = (f", failures {int((~out['camera_motion']['ok']).sum())}, "
                     f"max |t| {shift:.2f} px, max |A - I| {lin:.2e}")
        print(f"  cmc={method or 'off':5s} HOTA {m['HOTA']:.2f} MOTA {m['MOTA']:.2f} "
              f"IDF1 {m['IDF1']:.2f} IDSW {m['IDSW']} ({seconds:.1f} s{extra})")


def _warp_boxes(ltwh: np.ndarray, affine: np.ndarray) -> np.ndarray:
    """(left, top, width, height) boxes: centre mapped by the affine, size by sqrt|det A|."""
    centre = ltwh[:, :2] + ltwh[:, 2:] / 2
    moved = centre @ affine[:, :2].T + affine[:, 2]
    size = ltwh[:, 2:] * np.sqrt(abs(np.linalg.det(affine[:, :2])))
    return np.hstack([moved - size / 2, size])


def virtual_pan(methods: list[str]) -> None:
    """ADL-Rundle-6 re-shot by a virtual moving camera: every frame, its detections and its
    ground truth warped by a known, changing similarity (a sinusoidal pan of +-300 px with a
    120-frame period, 4 px hand shake, +-1 degree roll)."""
    import cv2

    from pedtrack_cpp.evaluation import evaluate

    root = Path(os.environ["PEDTRACK_DATA"]) / "MOT15" / "train"
    src = root / "ADL-Rundle-6"
    info = pt.read_seqinfo(src / "seqinfo.ini")
    n, w, h = info["seq_length"], info["im_width"], info["im_height"]
    rng = np.random.default_rng(0)
    k = np.arange(n)
    pan = np.column_stack([300 * np.sin(2 * np.pi * k / 120), 60 * np.sin(2 * np.pi * k / 90)])
    pan += rng.normal(0, 4.0, pan.shape)
    roll = np.deg2rad(1.0) * np.sin(2 * np.pi * k / 200)
    warps = []
    for i in range(n):
        m = cv2.getRotationMatrix2D((w / 2, h / 2), np.rad2deg(roll[i]), 1.0)
        m[:, 2] += pan[i]
        warps.append(m)
    det = pt.read_detections(src / "det" / "frcnn.txt")
    gt = pt.read_ground_truth(src / "gt" / "gt.txt")
    config = pt.TrackerConfig.image_plane()
    config.detection.score_threshold = 0.5
    print("ADL-Rundle-6 seen by a virtual moving camera (pan +-300 px, shake, roll):")
    with tempfile.TemporaryDirectory() as tmp:
        split = Path(tmp) / "split"
        seq = split / "ADL-Rundle-6"
        (seq / "img1").mkdir(parents=True)
        (seq / "det").mkdir()
        (seq / "gt").mkdir()
        (seq / "seqinfo.ini").write_text((src / "seqinfo.ini").read_text())
        for i in range(n):
            name = f"{i + 1:06d}.jpg"
            image = cv2.imread(str(src / "img1" / name))
            cv2.imwrite(str(seq / "img1" / name), cv2.warpAffine(image, warps[i], (w, h)))

        def write(table, path, ids, tail):
            rows = []
            for r in range(len(table["frame"])):
                f = int(table["frame"][r])
                b = _warp_boxes(table["boxes"][r:r + 1], warps[f - 1])[0]
                rows.append(f"{f},{ids[r]},{b[0]:.3f},{b[1]:.3f},{b[2]:.3f},{b[3]:.3f},"
                            f"{tail(r)}\n")
            path.write_text("".join(rows))

        write(det, seq / "det" / "frcnn.txt", [-1] * len(det["frame"]),
              lambda r: f"{det['scores'][r]:.6f},-1,-1,-1")
        write(gt, seq / "gt" / "gt.txt", gt["id"], lambda r: f"{gt['consider'][r]},-1,-1,-1")
        for method in [None, *methods]:
            start = time.perf_counter()
            out = camera.track_sequence_with_images(seq, seq / "det" / "frcnn.txt", config,
                                                    cmc=method is not None,
                                                    method=method or "flow")
            seconds = time.perf_counter() - start
            res = Path(tmp) / f"res-{method}"
            res.mkdir()
            pt.write_results(res / "ADL-Rundle-6.txt", out["frame"], out["ids"], out["boxes"],
                             out["scores"])
            m = evaluate(split, res, ["ADL-Rundle-6"])["ADL-Rundle-6"]
            extra = ""
            if method is not None:
                est = out["camera_motion"]["affines"]
                corners = np.array([[0, 0, 1], [w, 0, 1], [0, h, 1], [w, h, 1]], float).T
                errs = []
                for i in range(1, n):
                    a = np.vstack([warps[i], [0, 0, 1]]) @ np.linalg.inv(
                        np.vstack([warps[i - 1], [0, 0, 1]]))
                    errs.append(np.abs(est[i] @ corners - a[:2] @ corners).max())
                extra = (f", failures {int((~out['camera_motion']['ok']).sum())}, "
                         f"corner error median {np.median(errs):.2f} px, max {max(errs):.2f} px")
            print(f"  cmc={method or 'off':5s} HOTA {m['HOTA']:.2f} MOTA {m['MOTA']:.2f} "
                  f"IDF1 {m['IDF1']:.2f} IDSW {m['IDSW']} ({seconds:.1f} s{extra})")


if __name__ == "__main__":
    meeting(40)
    panning(10)
    if os.environ.get("PEDTRACK_DATA"):
        adl_rundle_6(["flow", "orb"])
        virtual_pan(["flow", "orb"])
