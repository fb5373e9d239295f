"""Ground-plane JIPDA against image-plane JIPDA on PETS09-S2L1, judged in 3D.

For each public detection file of PETS09-S2L1 (det.txt: ACF; frcnn.txt: Faster R-CNN), track
  * on the ground plane: ``pedtrack track --calibration`` (preset ground: the paper's metre
    values, per-detection covariances propagated from the foot-point pixel noise, score evidence
    and rates learned), and
  * in the image plane: ``pedtrack track`` (preset image), whose boxes' foot points are then
    mapped to the ground by the same calibration,
and evaluate both with ``evaluate_ground_plane`` (py-motmetrics, ground distance <= 1 m).
Optional ``--set KEY=VALUE`` items apply to the ground-plane runs (for probes).

    PYTHONPATH=python python benchmarks/ground_plane_pets.py --data ../shared/data
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from pedtrack_cpp import _core
from pedtrack_cpp.cli import apply_override
from pedtrack_cpp.ground_plane import evaluate_ground_plane, foot_points, track_sequence_ground
from pedtrack_cpp.mot import write_sequence_results

SEQ = "PETS09-S2L1"


def run(data: Path, det: str, overrides: list[str], noise_sigma: float | None,
        ground_only: bool = False) -> dict:
    seq = data / "MOT15" / "train" / SEQ
    cal = _core.read_calibration(data / "calibration" / SEQ / "calibration.json", "View_001")
    seqinfo, det_path = seq / "seqinfo.ini", seq / "det" / det
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        config = _core.preset_config("ground")
        for item in overrides:
            apply_override(config, item)
        noise = _core.FootPointNoise()
        if noise_sigma is not None:
            noise.sigma = noise_sigma
        g = track_sequence_ground(det_path, seqinfo, config, cal, noise=noise)
        write_sequence_results(Path(tmp) / "ground", SEQ, g["frame"], g["ids"], g["boxes"],
                               g["scores"], g["world"])  # fmt: skip
        if not ground_only:
            img = _core.track_sequence(det_path, seqinfo, _core.preset_config("image"))
            world = cal.plane.to_ground(foot_points(img["boxes"]))
            write_sequence_results(Path(tmp) / "image", SEQ, img["frame"], img["ids"],
                                   img["boxes"], img["scores"], world)  # fmt: skip
        for name in ("ground",) if ground_only else ("ground", "image"):
            out[name] = evaluate_ground_plane(data / "MOT15" / "train", Path(tmp) / name,
                                              [SEQ])[SEQ]  # fmt: skip
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="../shared/data", type=Path)
    parser.add_argument("--det", nargs="+", default=["det.txt", "frcnn.txt"])
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--noise-sigma", type=float, help="FootPointNoise.sigma (probe)")
    parser.add_argument("--ground-only", action="store_true", help="skip the image-plane runs")
    args = parser.parse_args(argv)
    print(f"{SEQ}, ground distance <= 1 m (py-motmetrics); MOTP = (1 - mean d) * 100")
    print(f"{'detections':<12}{'tracker':<16}{'MOTA':>7}{'MOTP':>7}{'IDF1':>7}{'IDSW':>6}"
          f"{'FP':>6}{'FN':>6}")  # fmt: skip
    for det in args.det:
        res = run(args.data, det, args.set, args.noise_sigma, args.ground_only)
        for name, label in (("ground", "ground JIPDA"), ("image", "image JIPDA")):
            if name not in res:
                continue
            m = res[name]
            print(f"{det:<12}{label:<16}{m['MOTA']:7.1f}{m['MOTP']:7.1f}{m['IDF1']:7.1f}"
                  f"{int(m['IDSW']):6d}{int(m['FP']):6d}{int(m['FN']):6d}")  # fmt: skip
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    np.set_printoptions(precision=4)
    sys.exit(main())
