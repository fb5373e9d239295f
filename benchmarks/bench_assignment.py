"""Time pedtrack_cpp.linear_assignment against scipy.optimize.linear_sum_assignment.

Both solve the same matrices in this process; each figure is the median over repeats of one
call, and the ratio is ours / SciPy (below 1 means faster). Run from the repository root:

    PYTHONPATH=python python benchmarks/bench_assignment.py [--repeats N]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from scipy.optimize import linear_sum_assignment

import pedtrack_cpp as pt


def median_seconds(fn, matrices, repeats):
    times = []
    for _ in range(repeats):
        for cost in matrices:
            start = time.perf_counter()
            fn(cost)
            times.append(time.perf_counter() - start)
    return statistics.median(times)


def gated(rng, shape):
    """Mahalanobis-like costs with pairs outside the P_G = 0.99 gate forbidden (+inf)."""
    cost = rng.chisquare(2, size=shape) * rng.uniform(0.2, 3.0)
    cost[cost > pt.gate_threshold(0.99, 2)] = np.inf
    return cost


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="passes over the matrices")
    parser.add_argument("--matrices", type=int, default=5, help="random matrices per case")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(0)
    cases = [
        ("uniform 100x100", [rng.random((100, 100)) for _ in range(args.matrices)]),
        ("uniform 300x300", [rng.random((300, 300)) for _ in range(args.matrices)]),
        ("uniform 80x120", [rng.random((80, 120)) for _ in range(args.matrices)]),
        ("uniform 120x80", [rng.random((120, 80)) for _ in range(args.matrices)]),
        ("integer 300x300",
         [rng.integers(0, 10, (300, 300)).astype(float) for _ in range(args.matrices)]),
        ("uniform 1000x1000", [rng.random((1000, 1000)) for _ in range(2)]),
    ]
    print(f"{'case':<28}{'pedtrack [ms]':>15}{'scipy [ms]':>13}{'ratio':>8}")
    for name, matrices in cases:
        ours = median_seconds(pt.linear_assignment, matrices, args.repeats)
        ref = median_seconds(linear_sum_assignment, matrices, args.repeats)
        print(f"{name:<28}{ours * 1e3:>15.3f}{ref * 1e3:>13.3f}{ours / ref:>8.2f}")
    # With forbidden pairs SciPy needs a finite stand-in (and a feasible matrix); pedtrack takes
    # +inf directly and leaves unmatched rows at -1.
    big_cases = [("gated 80x120 (+inf)", [gated(rng, (80, 120)) for _ in range(args.matrices)]),
                 ("gated 300x300 (+inf)", [gated(rng, (300, 300)) for _ in range(args.matrices)])]
    for name, matrices in big_cases:
        stand_ins = [np.where(np.isinf(c), 1e6, c) for c in matrices]
        ours = median_seconds(pt.linear_assignment, matrices, args.repeats)
        ref = median_seconds(linear_sum_assignment, stand_ins, args.repeats)
        print(f"{name:<28}{ours * 1e3:>15.3f}{ref * 1e3:>13.3f}{ours / ref:>8.2f}"
              "   (scipy on inf -> 1e6)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
