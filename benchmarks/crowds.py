"""Synthetic crowds: per-frame cost of the JIPDA tracker from 10 to 1,000 pedestrians at several
densities and clutter rates, cluster sizes, the share of clusters approximated, and Stone Soup's
JPDA with EHM2 on the same frames.

    PYTHONPATH=python python benchmarks/crowds.py [--frames 60] [--repeat 1]
        [--pedestrians N ..] [--densities D ..] [--clutter C ..] [--dump-scenes DIR]
        [--max-frame-nodes N]

Scenes (metres, 25 fps): N pedestrians walk at about 1.3 m/s (constant velocity with a random
acceleration of 0.5 m/s^2, reflected at the walls) in a square whose side gives the density
(pedestrians per m^2: 0.05 well separated, 0.5 dense, 2 a packed crowd). Each is detected with
P_D = 0.9 and noise 0.1 m; clutter falls uniformly at the given rate per m^2 per frame. The
tracker is ``TrackerConfig()`` (the paper's metric defaults) with the true surveillance area,
P_D and clutter rate (at least 0.5 per frame), fed
positions (``positions=``), timed around each ``step`` call; the first 10 frames (births) are
not counted.

Stone Soup: on frames 20, 30 and 40 of each scene with N <= 100, ``JPDAwithEHM2.associate`` is
timed with a ``PDAHypothesiser`` (same P_D, clutter density and gate) over tracks placed at the
true states with the tracker's covariance, against ``pedtrack_cpp.jipda_association`` on the same
frame's likelihood matrix (the association step alone) and the whole ``Tracker.step``.
Both association timings include building the likelihoods (Stone Soup's prediction and
hypothesis generation; for pedtrack NumPy's Gaussian densities are not counted, only the call).

Writes benchmarks/results/crowds.csv and crowds.png (the whole grid only: with a row filter it
prints the rows and writes nothing). --repeat R runs each scene R times and keeps each frame's
fastest step. --dump-scenes writes the detections of each scene for
benchmarks/cpp/profile_step.cpp --scene, which then times the same frames without Python.
max_frame_nodes is the most hypothesis-tree nodes of one frame (all its exact clusters).
--max-frame-nodes N runs under the frame budget jipda.max_frame_nodes = N and adds how far that
run is from the exact one (frames whose track ids differ, largest position and existence
difference on the tracks both have).
A benchmark: nothing asserts a time.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import pedtrack_cpp as pt

RESULTS = Path(__file__).resolve().parent / "results"
DT = 0.04
P_D = 0.9
SIGMA = 0.1


def scene(n: int, density: float, clutter: float, frames: int, seed: int) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    side = float(np.sqrt(n / density))
    pos = rng.uniform(0, side, (n, 2))
    heading = rng.uniform(0, 2 * np.pi, n)
    vel = 1.3 * np.column_stack([np.cos(heading), np.sin(heading)])
    truth, dets = [], []
    for _ in range(frames):
        vel += rng.normal(0, 0.5 * DT, vel.shape)
        pos += vel * DT
        for axis in range(2):  # reflect at the walls
            low, high = pos[:, axis] < 0, pos[:, axis] > side
            pos[low, axis] *= -1
            pos[high, axis] = 2 * side - pos[high, axis]
            vel[low | high, axis] *= -1
        truth.append(np.column_stack([pos[:, 0], vel[:, 0], pos[:, 1], vel[:, 1]]))
        seen = pos[rng.random(n) < P_D]
        z = np.vstack([seen + rng.normal(0, SIGMA, seen.shape),
                       rng.uniform(0, side, (rng.poisson(clutter * side * side), 2))])
        dets.append(z[rng.permutation(len(z))])
    return {"side": side, "truth": truth, "dets": dets}


def boxes_at(z: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(np.hstack([z - [0.25, 0.85], z + [0.25, 0.85]]).reshape(-1, 4))


def dump_scene(sc: dict[str, Any], n: int, density: float, clutter: float, out: Path) -> None:
    """The scene's detections as benchmarks/cpp/profile_step.cpp --scene reads them (repr()
    of a float reads back as the same double)."""
    out.mkdir(parents=True, exist_ok=True)
    lines = ["pedtrack-crowd-scene 1",
             f"pedestrians {n} density {density!r} clutter {clutter!r} side {sc['side']!r} "
             f"frames {len(sc['dets'])}"]
    for k, z in enumerate(sc["dets"]):
        lines.append(f"frame {k} {len(z)}")
        lines.extend(f"{float(x)!r} {float(y)!r}" for x, y in z)
    (out / f"crowd_{n}_{density:g}_{clutter:g}.txt").write_text("\n".join(lines) + "\n")


def run_tracker(sc: dict[str, Any], config: Any, warmup: int = 10,
                repeat: int = 1) -> dict[str, Any]:
    best: list[float] = []
    for _ in range(max(repeat, 1)):
        tracker = pt.Tracker(config)
        times, clusters, nodes, approx, total_clusters = [], [], [], 0, 0
        for k, z in enumerate(sc["dets"]):
            b, s, p = boxes_at(z), np.ones(len(z)), np.ascontiguousarray(z)
            t0 = time.perf_counter()
            r = tracker.step(b, s, positions=p, timestamp=k * DT)
            dt = time.perf_counter() - t0
            if k >= warmup:
                times.append(dt)
                cs = list(r.cluster_sizes)
                clusters.extend(cs)
                nodes.append(r.hypothesis_nodes)
                approx += r.approximated_clusters
                total_clusters += len(cs)
        best = times if not best else [min(a, b) for a, b in zip(best, times)]
    times_ms = 1e3 * np.array(best)
    return {"ms_mean": float(times_ms.mean()), "ms_p99": float(np.percentile(times_ms, 99)),
            "ms_max": float(times_ms.max()),
            "largest_cluster": int(max(clusters)) if clusters else 0,
            "max_frame_nodes": int(max(nodes)) if nodes else 0,
            "mean_cluster": float(np.mean(clusters)) if clusters else 0.0,
            "approximated_share": approx / total_clusters if total_clusters else 0.0,
            "tracks": int(tracker.num_tracks)}


def scene_config(sc: dict[str, Any], clutter: float) -> Any:
    """TrackerConfig() with the scene's area, P_D and clutter rate (the models agree; the gate
    is the default's)."""
    config = pt.TrackerConfig(surveillance_area=sc["side"] ** 2, default_dt=DT)
    config.jipda.p_detect = P_D
    config.jipda.clutter_count = max(clutter * sc["side"] ** 2, 0.5)
    return config


def against_exact(sc: dict[str, Any], config: Any, exact_config: Any,
                  warmup: int = 10) -> dict[str, Any]:
    """How far a run under config is from one under exact_config (the same without a frame
    budget): frames whose track ids differ, and over the tracks both have, the largest
    difference of position [m] and of existence, frames from `warmup` on."""
    a, b = pt.Tracker(config), pt.Tracker(exact_config)
    id_frames, dp, de = 0, 0.0, 0.0
    for k, z in enumerate(sc["dets"]):
        args = (boxes_at(z), np.ones(len(z)), None, np.ascontiguousarray(z), k * DT)
        ra, rb = a.step(*args), b.step(*args)
        if k < warmup:
            continue
        ia, ib = np.asarray(ra.ids), np.asarray(rb.ids)
        id_frames += int(not np.array_equal(ia, ib))
        common, xa, xb = np.intersect1d(ia, ib, return_indices=True)
        if len(common):
            dp = max(dp, float(np.abs(np.asarray(ra.positions)[xa]
                                      - np.asarray(rb.positions)[xb]).max()))
            de = max(de, float(np.abs(np.asarray(ra.existence)[xa]
                                      - np.asarray(rb.existence)[xb]).max()))
    return {"frames_ids_differ": id_frames, "max_position_diff_m": dp, "max_existence_diff": de}


def stone_soup_frames(sc: dict[str, Any], config: Any, frames: list[int]) -> dict[str, float]:
    """Seconds per frame: Stone Soup JPDA+EHM2 associate(), pedtrack jipda_association()."""
    from scipy.stats import chi2, multivariate_normal
    from stonesoup.dataassociator.probability import JPDAwithEHM2
    from stonesoup.hypothesiser.probability import PDAHypothesiser
    from stonesoup.models.measurement.linear import LinearGaussian
    from stonesoup.models.transition.linear import (CombinedLinearGaussianTransitionModel,
                                                    ConstantVelocity)
    from stonesoup.predictor.kalman import KalmanPredictor
    from stonesoup.types.detection import Detection
    from stonesoup.types.state import GaussianState
    from stonesoup.types.track import Track
    from stonesoup.updater.kalman import KalmanUpdater

    k_cfg = config.kinematic
    area = sc["side"] ** 2
    clutter_density = config.jipda.clutter_count / area
    transition = CombinedLinearGaussianTransitionModel([ConstantVelocity(k_cfg.sigma_q**2)] * 2)
    measurement = LinearGaussian(ndim_state=4, mapping=(0, 2),
                                 noise_covar=np.eye(2) * k_cfg.sigma_r**2)
    predictor, updater = KalmanPredictor(transition), KalmanUpdater(measurement)
    hyp = PDAHypothesiser(predictor, updater, clutter_spatial_density=clutter_density,
                          prob_detect=config.jipda.p_detect, prob_gate=config.jipda.p_gate)
    jpda = JPDAwithEHM2(hyp)
    cov = np.diag([0.02, 0.1, 0.02, 0.1])
    gamma = chi2.ppf(config.jipda.p_gate, 2)
    t0 = datetime.datetime(2026, 1, 1)
    t1 = t0 + datetime.timedelta(seconds=DT)
    ss, ours = [], []
    for k in frames:
        prior = sc["truth"][k - 1]
        z = sc["dets"][k]
        tracks = {Track([GaussianState(m.reshape(4, 1), cov, timestamp=t0)]) for m in prior}
        dets = {Detection(row.reshape(2, 1), timestamp=t1, measurement_model=measurement)
                for row in z}
        start = time.perf_counter()
        jpda.associate(tracks, dets, t1)
        ss.append(time.perf_counter() - start)
        g = np.zeros((len(prior), len(z)))
        for j, track in enumerate(tracks):
            mp = updater.predict_measurement(predictor.predict(track, timestamp=t1))
            zhat, s = np.asarray(mp.state_vector, float).ravel(), np.asarray(mp.covar, float)
            d = z - zhat
            d2 = np.einsum("ij,jk,ik->i", d, np.linalg.inv(s), d)
            inside = d2 <= gamma
            if inside.any():
                g[j, inside] = multivariate_normal(zhat, s).pdf(z[inside]) / config.jipda.p_gate
        start = time.perf_counter()
        pt.jipda_association(g, np.ones(len(prior)), config.jipda.p_detect, config.jipda.p_gate,
                             clutter_density)
        ours.append(time.perf_counter() - start)
    return {"stonesoup_ms": 1e3 * float(np.mean(ss)),
            "pedtrack_assoc_ms": 1e3 * float(np.mean(ours))}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=60)
    ap.add_argument("--no-stonesoup", action="store_true")
    ap.add_argument("--pedestrians", type=int, nargs="+", metavar="N",
                    help="only these rows of the grid (10 50 100 300 1000); with any of the "
                         "three row filters the table is printed but no file is written")
    ap.add_argument("--densities", type=float, nargs="+", metavar="D",
                    help="only these densities (0.05 0.5 2)")
    ap.add_argument("--clutter", type=float, nargs="+", metavar="C",
                    help="only these clutter rates (0 0.02)")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run each scene this many times, each frame's fastest step counted "
                         "(the tracking is deterministic; steadier on a shared machine)")
    ap.add_argument("--max-frame-nodes", type=int, metavar="N",
                    help="run under jipda.max_frame_nodes = N (the frame's budget of tree nodes) "
                         "and compare with the exact run; prints, writes no file")
    ap.add_argument("--dump-scenes", type=Path, metavar="DIR",
                    help="also write each scene's detections to DIR/crowd_N_D_C.txt for "
                         "benchmarks/cpp/profile_step.cpp --scene")
    args = ap.parse_args(argv)
    rows = []
    grid = [(n, d, c) for d in (0.05, 0.5, 2.0) for n in (10, 50, 100, 300, 1000)
            for c in (0.0, 0.02)]
    filtered = any(x is not None for x in (args.pedestrians, args.densities, args.clutter,
                                           args.max_frame_nodes))
    grid = [(n, d, c) for n, d, c in grid
            if (args.pedestrians is None or n in args.pedestrians)
            and (args.densities is None or d in args.densities)
            and (args.clutter is None or c in args.clutter)]
    if not grid:
        ap.error("--pedestrians / --densities / --clutter select no row of the grid")
    for n, density, clutter in grid:
        sc = scene(n, density, clutter, args.frames, seed=n)
        if args.dump_scenes is not None:
            dump_scene(sc, n, density, clutter, args.dump_scenes)
        config = scene_config(sc, clutter)
        if args.max_frame_nodes is not None:
            config.jipda.max_frame_nodes = args.max_frame_nodes
        row: dict[str, Any] = {"pedestrians": n, "density_per_m2": density,
                               "clutter_per_m2": clutter}
        row.update(run_tracker(sc, config, repeat=args.repeat))
        if args.max_frame_nodes is not None:
            exact_config = scene_config(sc, clutter)
            exact_config.jipda.max_frame_nodes = 2 ** 62  # no frame budget
            row.update(against_exact(sc, config, exact_config))
        row["us_per_pedestrian"] = 1e3 * row["ms_mean"] / n
        if not args.no_stonesoup and n <= 100 and args.frames > 40:
            row.update(stone_soup_frames(sc, config, [20, 30, 40]))
            row["stonesoup_x"] = row["stonesoup_ms"] / row["ms_mean"]
        rows.append(row)
        print(", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                        for k, v in row.items()), flush=True)
    if filtered:
        print("rows filtered: no file written")
        return 0
    RESULTS.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(k for r in rows for k in r))
    tmp = RESULTS / "crowds.csv.tmp"
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    tmp.replace(RESULTS / "crowds.csv")
    plot(rows)
    print(f"wrote {RESULTS / 'crowds.csv'} and crowds.png")
    return 0


def plot(rows: list[dict[str, Any]]) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for density in sorted({r["density_per_m2"] for r in rows}):
        for clutter, style in ((0.0, "-"), (0.02, "--")):
            sel = [r for r in rows
                   if r["density_per_m2"] == density and r["clutter_per_m2"] == clutter]
            xs = [r["pedestrians"] for r in sel]
            label = f"{density} /m2, clutter {clutter}"
            axes[0].plot(xs, [r["ms_mean"] for r in sel], style, marker="o", label=label)
            axes[1].plot(xs, [r["ms_max"] for r in sel], style, marker="o", label=label)
    for ax, title in zip(axes, ("mean ms per frame", "max ms per frame")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("pedestrians")
        ax.set_title(title)
    axes[1].axhline(5.0, color="grey", lw=0.8)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "crowds.png", dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
