"""Instructions per Tracker.step call on MOT15-frcnn, through Python: the steady measure of the
per-frame cost (the host's speed does not move it).

Runs this script under callgrind twice, looping over all 11 train sequences once and then
twice, and prints the difference per call (so the loading and the set-up cancel out). Needs
valgrind; about two minutes per method:

    PYTHONPATH=python PEDTRACK_DATA=../shared/data python benchmarks/step_instructions.py [jipda gnn]
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent


def loop(method: str, runs: int) -> None:
    import numpy as np

    import pedtrack_cpp as pt

    sys.path.insert(0, str(HERE))
    import throughput

    datas = throughput.mot15_frames(Path(os.environ["PEDTRACK_DATA"]))
    prepared = []
    for d in datas:
        config = pt.config_for_sequence(pt.TrackerConfig.image_plane(), d["seqinfo"])
        config.method = getattr(pt.Method, method)
        stamps = [k / d["frame_rate"] for k in range(len(d["frames"]))]
        frames = [(np.ascontiguousarray(b), np.ascontiguousarray(s)) for b, s in d["frames"]]
        prepared.append((config, frames, stamps))
    for _ in range(runs):
        for config, frames, stamps in prepared:
            step = pt.Tracker(config).step
            for (b, s), ts in zip(frames, stamps):
                step(b, s, timestamp=ts)
    print(sum(len(p[1]) for p in prepared))


def instructions(method: str, runs: int) -> tuple[int, int]:
    # One BLAS thread: NumPy's idle BLAS workers spin for a while after a call, and callgrind
    # would count their instructions, a timing-dependent amount.
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    out = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                          sys.executable, __file__, "--loop", method, str(runs)],
                         capture_output=True, text=True, check=True, env=env)
    refs = re.search(r"I\s+refs:\s+([\d,]+)", out.stderr)
    return int(refs.group(1).replace(",", "")), int(out.stdout.split()[-1])


def main(argv: list[str]) -> int:
    if argv[:1] == ["--loop"]:
        loop(argv[1], int(argv[2]))
        return 0
    for method in argv or ["jipda", "gnn"]:
        once, frames = instructions(method, 1)
        twice, _ = instructions(method, 2)
        print(f"{method}: {(twice - once) / frames:,.0f} instructions per Tracker.step call "
              f"({frames} frames)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
