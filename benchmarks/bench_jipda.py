"""Time per JIPDA association (pedtrack_cpp.jipda_association) on one chain-shaped cluster of
T tracks, each gating 3 measurements (track j gates j, j + 1, j + 2: every pair of neighbours
shares two measurements), against a brute-force enumeration of all joint events measured in the
same process where it can run (T <= 10). The brute force is Python (itertools.product over the
tracks' choices, as in tests/python/test_jipda.py), so the ratio also contains the Python/C++
gap; benchmarks/cpp/bench_jipda.cpp compares against a brute force in C++.

    PYTHONPATH=python python benchmarks/bench_jipda.py [--min-seconds S]
"""

import argparse
import itertools
import random
import sys
import time

import numpy as np

import pedtrack_cpp as pt

P_D, P_G, LAMBDA = 0.99, 0.99, 0.5


def band(rng, tracks, width=3):
    g = np.zeros((tracks, tracks + width - 1))
    for j in range(tracks):
        for k in range(width):
            g[j, j + k] = rng.uniform(0.05, 3.0)
    return g


def brute_force(g, r):
    t, m = g.shape
    choices = [[-1] + [i for i in range(m) if g[j, i] > 0.0] for j in range(t)]
    total = 0.0
    miss = np.zeros(t)
    joint = np.zeros((t, m))
    for event in itertools.product(*choices):
        taken = [i for i in event if i >= 0]
        if len(taken) != len(set(taken)):
            continue
        weight = 1.0
        for j, i in enumerate(event):
            weight *= 1.0 - P_D * P_G * r[j] if i < 0 else P_D * P_G * r[j] * g[j, i] / LAMBDA
        total += weight
        for j, i in enumerate(event):
            if i < 0:
                miss[j] += weight
            else:
                joint[j, i] += weight
    return miss / total, joint / total


def per_call(fn, min_seconds):
    """Best of 5 runs of the mean time per call over at least min_seconds."""
    calls = 1
    while True:
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        elapsed = time.perf_counter() - start
        if elapsed >= min_seconds:
            break
        calls *= 2
    best = elapsed / calls
    for _ in range(4):
        start = time.perf_counter()
        for _ in range(calls):
            fn()
        best = min(best, (time.perf_counter() - start) / calls)
    return best


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--min-seconds", type=float, default=0.2, help="per timing run")
    args = parser.parse_args(argv)
    rng = random.Random(0)
    print(f"{'tracks':>6} {'meas':>5} {'nodes':>7} {'exact [us]':>11} {'brute force [us]':>17} "
          f"{'ratio':>9}")
    for tracks in (8, 10, 20, 30, 40):
        g = band(rng, tracks)
        r = np.array([rng.uniform(0.2, 1.0) for _ in range(tracks)])
        result = pt.jipda_association(g, r, P_D, P_G, LAMBDA)
        assert result.approximated_clusters == 0 and result.largest_cluster == tracks
        exact = per_call(lambda: pt.jipda_association(g, r, P_D, P_G, LAMBDA), args.min_seconds)
        line = (f"{tracks:>6} {g.shape[1]:>5} {result.hypothesis_nodes:>7} {exact * 1e6:>11.2f}")
        if tracks <= 10:
            start = time.perf_counter()
            miss, joint = brute_force(g, r)
            slow = time.perf_counter() - start
            assert np.allclose(joint, result.joint, atol=1e-9)
            line += f" {slow * 1e6:>17.0f} {slow / exact:>8.0f}x"
        else:
            line += f" {'-':>17} {'-':>9}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
