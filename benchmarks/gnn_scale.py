"""GNN's per-frame cost in crowds: N pedestrians walking at 1.3 m/s on a square of 0.5 per m²,
detected with P_D 0.9 and 0.1 m noise, tracked by kinematic GNN with the paper's metre values
(TrackerConfig() with method = gnn). Prints the mean and the largest Tracker.step time (wall
clock, frames 5 to 30) for N = 100, 300 and 1,000. A benchmark, not a test:

    PYTHONPATH=python python benchmarks/gnn_scale.py
"""

from __future__ import annotations

import time

import numpy as np

import pedtrack_cpp as pt


def main() -> None:
    rng = np.random.default_rng(0)
    for n in (100, 300, 1000):
        side = np.sqrt(n / 0.5)
        pos = rng.uniform(0, side, size=(n, 2))
        vel = rng.normal(0, 1, size=(n, 2))
        vel *= 1.3 / np.linalg.norm(vel, axis=1, keepdims=True)
        config = pt.TrackerConfig()
        config.method = pt.Method.gnn
        config.surveillance_area = side * side
        tracker = pt.Tracker(config)
        times = []
        for k in range(30):
            pos = pos + vel * 0.04
            z = pos + rng.normal(0, 0.1, size=pos.shape)
            seen = rng.uniform(size=n) < 0.9
            boxes = np.column_stack([z[:, 0] - 0.25, z[:, 1] - 1.7, z[:, 0] + 0.25, z[:, 1]])[seen]
            t0 = time.perf_counter()
            result = tracker.step(boxes, np.ones(len(boxes)), timestamp=0.04 * k)
            times.append(time.perf_counter() - t0)
        steady = times[5:]
        print(f"{n} pedestrians: GNN step mean {1e3 * np.mean(steady):.2f} ms, "
              f"max {1e3 * max(steady):.2f} ms, {len(result)} tracks")


if __name__ == "__main__":
    main()
