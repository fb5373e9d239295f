"""GNN's per-frame cost in crowds: the walking crowds of benchmarks/crowds.py (its scene,
config and timing) at 0.5 pedestrians per m², no clutter, tracked by kinematic GNN with the
paper's metre values (crowds.scene_config with method = gnn). Prints the mean and the largest
Tracker.step time (wall clock, frames 5 to 30) for N = 100, 300 and 1,000. A benchmark, not a
test:

    PYTHONPATH=python python benchmarks/gnn_scale.py
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import pedtrack_cpp as pt  # noqa: E402
from crowds import run_tracker, scene, scene_config  # noqa: E402


def main() -> None:
    for n in (100, 300, 1000):
        sc = scene(n, 0.5, 0.0, 30, seed=n)
        config = scene_config(sc, 0.0)
        config.method = pt.Method.gnn
        r = run_tracker(sc, config, warmup=5)
        print(f"{n} pedestrians: GNN step mean {r['ms_mean']:.2f} ms, max {r['ms_max']:.2f} ms, "
              f"{r['tracks']} tracks")


if __name__ == "__main__":
    main()
