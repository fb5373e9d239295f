"""Writes tests/golden/mot15_results.json: the SHA-256 of every result file that pedtrack-mot
writes on the MOT15 train sequences, for both methods and every preset that fits the detector.

The file is the regression oracle of tests/python/test_golden.py: a restructuring of the engine
must leave every one of these files byte-identical. Regenerate it only for an intended change of
behaviour, and say so in the commit:

    python tests/golden/make_golden.py PEDTRACK_MOT_EXE $PEDTRACK_DATA/MOT15/train
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

#: Named configurations: pedtrack-mot options. "fixed" covers the fixed-noise, centre-anchor
#: paths (pixels, sigma values of a typical 100 px pedestrian).
CONFIGS = {
    "mot15-frcnn": ["--preset", "mot15-frcnn"],
    "mot15-acf": ["--preset", "mot15-acf"],
    "fixed": ["--preset", "mot15-frcnn", "--measurement.noise-scale", "fixed",
              "--measurement.anchor", "centre", "--kinematic.sigma-q", "80",
              "--kinematic.sigma-r", "8", "--birth.velocity-sigma", "100"],
}
#: The configurations run on each detector file. det.txt holds ACF scores (not probabilities).
CASES = {"frcnn": ("mot15-frcnn", "fixed"), "det": ("mot15-acf", "mot15-frcnn")}
METHODS = ("jipda", "gnn")


def cases(split: Path):
    """(sequence, detector, preset, method) for every detection file of the split."""
    for seq in sorted(p.name for p in split.iterdir() if (p / "seqinfo.ini").is_file()):
        for det, presets in CASES.items():
            if not (split / seq / "det" / f"{det}.txt").is_file():
                continue
            for preset in presets:
                for method in METHODS:
                    yield seq, det, preset, method


def key(seq: str, det: str, preset: str, method: str) -> str:
    return f"{seq}/{det}/{preset}/{method}"


def main(argv: list[str]) -> int:
    exe, split = argv[1], Path(argv[2])
    out: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for seq, det, preset, method in cases(split):
            result = Path(tmp) / "r.txt"
            subprocess.run([exe, str(split / seq), "--det", f"{det}.txt", *CONFIGS[preset],
                            "--tracker", method, "-o", str(result)], check=True,
                           stdout=subprocess.DEVNULL)
            out[key(seq, det, preset, method)] = hashlib.sha256(result.read_bytes()).hexdigest()
    path = Path(__file__).with_name("mot15_results.json")
    path.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}: {len(out)} result files")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
