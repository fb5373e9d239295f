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
                                                method=method or "orb")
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


if __name__ == "__main__":
    meeting(40)
    panning(10)
    if os.environ.get("PEDTRACK_DATA"):
        adl_rundle_6(["flow", "orb"])
