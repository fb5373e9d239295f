"""Per-frame time of a dense pile-up (README "Limits and guarantees"): N detections at one spot,
frame after frame, through pedtrack_cpp.Tracker (the image-plane default), so every track gates
every detection and the frame is one dense cluster.

Baselines, in the same process:
  * the same association without the belief-propagation work budget
    (``jipda_association(..., belief_propagation_work=inf)``: messages run to the tolerance or
    10000 iterations, the behaviour before the budget), on the pile-up's likelihoods;
  * a small pile-up (12 detections) that the exact hypothesis tree solves, the cost of a
    normal crowded frame.
The up-front exactness decision cannot be switched off, so the first baseline does not contain
the cost of building a tree until it exceeds the bound, which the old code also paid (about
0.3 s on 210 x 300): the "before" it shows is a lower bound.

Many clusters at the exactness bound (``--clusters K``, default 136): K spots 2000 px apart
with 15 detections each (1 px jitter), so after the first frame each spot is one 15 x 15 cluster,
all gated, whose exact tree (245,761 nodes) is just under jipda.max_exact_nodes. Timed with the
default frame budget (jipda.max_frame_nodes) and, as the baseline in the same
process, without it (2^62: every tree built, the behaviour before the budget; one frame).

    PYTHONPATH=python python benchmarks/bench_pileup.py [--sizes 300 500] [--frames 8]
        [--clusters 136]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import pedtrack_cpp as pt


def pile_up(rng: np.random.Generator, n: int) -> np.ndarray:
    xy = np.array([500.0, 500.0]) + rng.normal(0.0, 2.0, (n, 2))
    return np.c_[xy - [20.0, 50.0], xy + [20.0, 50.0]]


def tracker_frames(n: int, frames: int, seed: int = 0) -> list[tuple[float, int, int]]:
    """(seconds, tracks, approximated clusters) of each frame after the first."""
    rng = np.random.default_rng(seed)
    tracker = pt.Tracker(pt.TrackerConfig.image_plane())
    tracker.step(pile_up(rng, n), rng.uniform(0.5, 1.0, n))
    out = []
    for _ in range(frames):
        boxes, scores = pile_up(rng, n), rng.uniform(0.5, 1.0, n)
        start = time.perf_counter()
        result = tracker.step(boxes, scores)
        out.append((time.perf_counter() - start, len(result.ids), result.approximated_clusters))
    return out


def dense_likelihoods(rng: np.random.Generator, t: int, n: int) -> np.ndarray:
    """g_ij of t tracks and n detections at one spot: N(z; z^, S) / P_G, S = 8^2 I px^2."""
    tracks = rng.normal(0.0, 2.0, (t, 2))
    dets = rng.normal(0.0, 2.0, (n, 2))
    d2 = ((tracks[:, None, :] - dets[None, :, :]) ** 2).sum(axis=2) / 64.0
    return np.exp(-0.5 * d2) / (2.0 * math.pi * 64.0) / 0.99999


def many_clusters_frames(k: int, frames: int, max_frame_nodes: int | None,
                         seed: int = 0) -> list[tuple[float, int, int]]:
    """(seconds, exact tree nodes, approximated clusters) of each frame after the first."""
    rng = np.random.default_rng(seed)
    spots = np.array([(2000.0 * (i % 16), 2000.0 * (i // 16)) for i in range(k)])

    def frame() -> np.ndarray:
        xy = (spots[:, None, :] + rng.normal(0.0, 1.0, (k, 15, 2))).reshape(-1, 2)
        return np.c_[xy - [20.0, 50.0], xy + [20.0, 50.0]]

    config = pt.TrackerConfig.image_plane()
    config.surveillance_area = 3.2e4 ** 2
    if max_frame_nodes is not None:
        config.jipda.max_frame_nodes = max_frame_nodes
    tracker = pt.Tracker(config)
    tracker.step(frame(), np.ones(15 * k))  # births only
    out = []
    for _ in range(frames):
        start = time.perf_counter()
        r = tracker.step(frame(), np.ones(15 * k))
        out.append((time.perf_counter() - start, r.hypothesis_nodes, r.approximated_clusters))
    return out


def timed(fn, repeat: int = 3) -> float:
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[300, 500])
    parser.add_argument("--frames", type=int, default=8)
    parser.add_argument("--clusters", type=int, default=136)
    args = parser.parse_args()

    small = tracker_frames(12, args.frames)
    small_ms = 1e3 * float(np.median([s for s, _, _ in small]))
    print(f"baseline: 12-detection pile-up (exact tree), median {small_ms:.2f} ms per frame")
    for n in args.sizes:
        frames = tracker_frames(n, args.frames)
        times = [1e3 * s for s, _, _ in frames]
        print(f"\n{n}-detection pile-up, Tracker.step per frame (ms): "
              + " ".join(f"{x:.1f}" for x in times))
        print(f"  median {np.median(times):.1f} ms, max {max(times):.1f} ms; "
              f"{frames[-1][1]} tracks, {frames[-1][2]} approximated cluster(s); "
              f"{np.median(times) / small_ms:.1f}x the 12-detection frame")
        rng = np.random.default_rng(n)
        g = dense_likelihoods(rng, n, n)
        r = np.full(n, 0.6)
        new = timed(lambda: pt.jipda_association(g, r, 0.7, 0.99999, 4.0 / (1920 * 1080)))
        old = timed(lambda: pt.jipda_association(g, r, 0.7, 0.99999, 4.0 / (1920 * 1080),
                                                 belief_propagation_work=math.inf), repeat=1)
        print(f"  jipda_association {n} x {n}: {1e3 * new:.1f} ms with the work budget, "
              f"{1e3 * old:.1f} ms without it (before): {old / new:.0f}x")

    k = args.clusters
    budget = many_clusters_frames(k, 3, None)
    before = many_clusters_frames(k, 1, 2 ** 62)
    print(f"\n{k} clusters of 15 x 15 (all gated), Tracker.step per frame:")
    print(f"  with the frame budget (jipda.max_frame_nodes {pt.JipdaConfig().max_frame_nodes}): "
          + ", ".join(f"{s:.2f} s" for s, _, _ in budget)
          + f"; {budget[-1][1]} exact tree nodes, {budget[-1][2]} clusters approximated")
    print(f"  without it (2^62, before): {before[0][0]:.2f} s; {before[0][1]} exact tree nodes, "
          f"{before[0][2]} approximated: {before[0][0] / np.median([s for s, _, _ in budget]):.1f}x")


if __name__ == "__main__":
    main()
