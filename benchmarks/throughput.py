"""Throughput and scaling: per-frame cost against the peers, binding overhead, many streams.

One command (the README's "Throughput and scaling" section shows its output):

    PYTHONPATH=python PEDTRACK_DATA=/work/shared/data python benchmarks/throughput.py

Sections (each printed as a table and written as benchmarks/results/throughput_<name>.csv, with
PNG plots beside them):

* ``peers``: MOT15-frcnn, all 11 train sequences, frames per second of the per-frame update call
  only, the way the peers are measured: the detections are prepared beforehand in each tracker's
  own input format (NumPy (N, 4) x1, y1, x2, y2 boxes and (N,) scores for pedtrack, one
  ``supervision.Detections`` per frame for SORT, ByteTrack and OC-SORT from the ``trackers``
  package) and the clock runs around the loop of update calls alone. ``--repeat`` rounds, each
  timing every tracker once in turn (so that a change of the host's speed during the benchmark
  reaches every tracker alike), every tracker's best round kept; ratios against the fastest peer,
  and their range over the rounds (each round's pedtrack time against the same round's fastest
  peer).
* ``overhead``: microseconds per ``Tracker.step`` call on an empty frame (no tracks: the call's
  fixed cost, engine included) and on a 20-detection frame (20 well-separated pedestrians, 20
  tracks). The ``peers`` table also times the C++ loop (``track_sequence``: the same trackers with
  no Python call per frame, file parsing included), so the share of the binding shows there.
* ``streams``: ``MultiTracker`` with 1 to 64 streams of the same 20-pedestrian scene, frames per
  second over all streams, 1 thread and all cores, against a Python loop over separate Trackers.
* ``split``: ``pedtrack track`` over the MOT15 train split serially, with ``--workers 2`` and with
  ``--ray`` (local Ray, 2 CPUs; start-up excluded and shown apart), wall time.
* ``crowds``: benchmarks/crowds.py --repeat 3 (synthetic crowds against Stone Soup's JPDA with
  EHM2; each frame's fastest of 3 runs of the tracker).

Benchmarks, not tests: nothing here asserts a time.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import io
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import pedtrack_cpp as pt  # noqa: E402

RESULTS = HERE / "results"


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, Python {sys.version.split()[0]}"


def best_of(fn: Callable[[], Any], repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def write_csv(name: str, rows: list[dict[str, Any]]) -> Path:
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / f"throughput_{name}.csv"
    tmp = path.with_suffix(".csv.tmp")
    with tmp.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    tmp.replace(path)
    return path


def fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:,.0f}" if abs(v) >= 1000 else f"{v:.3g}"
    return str(v)


def print_table(title: str, rows: list[dict[str, Any]]) -> None:
    keys = list(rows[0])
    cells = [keys] + [[fmt(r[k]) for k in keys] for r in rows]
    w = [max(len(c[i]) for c in cells) for i in range(len(keys))]
    print(f"\n{title}")
    for c in cells:
        print("  ".join([c[0].ljust(w[0])] + [x.rjust(y) for x, y in zip(c[1:], w[1:])]))


# ---- peers: MOT15-frcnn per-frame update --------------------------------------------------------


def mot15_frames(data: Path) -> list[dict[str, Any]]:
    import mot15_common as mc
    from mot15 import load_sequence

    split = data / "MOT15" / "train"
    return [load_sequence(split, seq, "frcnn") for seq in mc.sequences(split, "frcnn")]


def bench_peers(datas: list[dict[str, Any]], repeat: int) -> list[dict[str, Any]]:
    import supervision as sv
    import trackers

    frames = sum(len(d["frames"]) for d in datas)
    rows = []

    def pedtrack_loop(method: Any) -> Callable[[], None]:
        prepared = []
        for d in datas:
            config = pt.config_for_sequence(pt.TrackerConfig.image_plane(), d["seqinfo"])
            config.method = method
            stamps = [k / d["frame_rate"] for k in range(len(d["frames"]))]
            frames_ = [(np.ascontiguousarray(b), np.ascontiguousarray(s)) for b, s in d["frames"]]
            prepared.append((config, frames_, stamps))

        def run() -> None:
            for config, frames_, stamps in prepared:
                t = pt.Tracker(config)
                step = t.step
                for (b, s), ts in zip(frames_, stamps):
                    step(b, s, timestamp=ts)

        return run

    def peer_loop(cls: type) -> Callable[[], None]:
        prepared = [(d["frame_rate"], [sv.Detections(xyxy=b.reshape(-1, 4).astype(np.float64),
                                                     confidence=s.astype(np.float64),
                                                     class_id=np.zeros(len(s), dtype=int))
                                       for b, s in d["frames"]]) for d in datas]

        def run() -> None:
            for rate, dets in prepared:
                t = cls(frame_rate=rate)
                update = t.update
                for det in dets:
                    update(det)

        return run

    def cpp_loop(method: Any) -> Callable[[], None]:
        def run() -> None:
            for d in datas:
                config = pt.TrackerConfig.image_plane()
                config.method = method
                pt.track_sequence(d["det_path"], d["seqinfo"], config)
        return run

    runs = {"pedtrack JIPDA": pedtrack_loop(pt.Method.jipda),
            "pedtrack GNN": pedtrack_loop(pt.Method.gnn),
            "SORT (trackers)": peer_loop(trackers.SORTTracker),
            "ByteTrack (trackers)": peer_loop(trackers.ByteTrackTracker),
            "OC-SORT (trackers)": peer_loop(trackers.OCSORTTracker),
            "pedtrack JIPDA, C++ loop (file parsing included)": cpp_loop(pt.Method.jipda),
            "pedtrack GNN, C++ loop (file parsing included)": cpp_loop(pt.Method.gnn)}
    # Round-robin: every tracker once per round, so that the host's speed, which drifts by up to
    # 1.7x within a day, moves the trackers' times together.
    times: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            t0 = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - t0)
    peers = [name for name in runs if not name.startswith("pedtrack")]
    round_peer = [min(times[p][k] for p in peers) for k in range(repeat)]  # fastest peer's time
    for name in runs:
        seconds = min(times[name])
        ratios = [round_peer[k] / times[name][k] for k in range(repeat)]
        rows.append({"tracker": name, "frames_per_s": frames / seconds,
                     "us_per_frame": 1e6 * seconds / frames,
                     "x_fastest_peer_rounds": f"{min(ratios):.1f}-{max(ratios):.1f}"})
    fastest_peer = max(r["frames_per_s"] for r in rows if not r["tracker"].startswith("pedtrack"))
    gnn = {name: r["frames_per_s"] for r in rows for name in [r["tracker"]]
           if name.startswith("pedtrack GNN")}
    for r in rows:
        r["x_fastest_peer"] = r["frames_per_s"] / fastest_peer
        # against GNN timed the same way (the Python loop, or the C++ loop)
        same = [v for k, v in gnn.items() if ("C++" in k) == ("C++" in r["tracker"])]
        r["x_gnn"] = r["frames_per_s"] / same[0]
        r["x_fastest_peer_rounds"] = r.pop("x_fastest_peer_rounds")  # after x_gnn
    return rows


# ---- overhead: empty and 20-detection frames ----------------------------------------------------


def twenty_pedestrians(k: int, n: int = 20) -> tuple[np.ndarray, np.ndarray]:
    """n pedestrians on a grid 150 px apart, walking right at 30 px/s, at frame k (25 fps)."""
    i = np.arange(n)
    x = 100.0 + 150.0 * (i % 10) + 30.0 * k / 25
    y = 300.0 + 300.0 * (i // 10)
    boxes = np.column_stack([x - 25, y - 120, x + 25, y])
    return np.ascontiguousarray(boxes), np.ones(n)


def bench_overhead(calls: int, repeat: int) -> list[dict[str, Any]]:
    rows = []
    empty = (np.zeros((0, 4)), np.zeros(0))
    for method in (pt.Method.jipda, pt.Method.gnn):
        config = pt.TrackerConfig.image_plane()
        config.method = method
        for label, frame_of in (("empty", lambda k: empty), ("20 detections", twenty_pedestrians)):
            frames = [frame_of(k) for k in range(calls)]

            def python_loop() -> None:
                t = pt.Tracker(config)
                step = t.step
                for b, s in frames:
                    step(b, s)

            py_us = 1e6 * best_of(python_loop, repeat) / calls
            rows.append({"method": method.name, "frame": label, "us_per_step_call": py_us,
                         "calls_per_s": 1e6 / py_us})
    return rows


# ---- streams: MultiTracker ----------------------------------------------------------------------


def bench_streams(frames_per_stream: int, repeat: int) -> list[dict[str, Any]]:
    rows = []
    frames = [twenty_pedestrians(k) for k in range(frames_per_stream)]
    config = pt.TrackerConfig.image_plane()
    cores = os.cpu_count() or 1
    for streams in (1, 4, 16, 64):
        def separate() -> None:
            ts = [pt.Tracker(config) for _ in range(streams)]
            for b, s in frames:
                for t in ts:
                    t.step(b, s)

        def multi(threads: int) -> Callable[[], None]:
            def run() -> None:
                m = pt.MultiTracker([config] * streams, threads=threads)
                for b, s in frames:
                    m.step([b] * streams, [s] * streams)
            return run

        total = streams * frames_per_stream
        row = {"streams": streams,
               "python_loop_frames_per_s": total / best_of(separate, repeat),
               "multitracker_1_thread_frames_per_s": total / best_of(multi(1), repeat),
               f"multitracker_{cores}_threads_frames_per_s": total / best_of(multi(cores), repeat)}
        rows.append(row)
    return rows


# ---- split: serial, --workers, --ray ------------------------------------------------------------


def bench_split(data: Path, repeat: int) -> list[dict[str, Any]]:
    from pedtrack_cpp import cli

    split = data / "MOT15" / "train"
    rows = []

    def run(*extra: str) -> Callable[[], None]:
        def go() -> None:
            with tempfile.TemporaryDirectory() as out:
                with contextlib.redirect_stdout(io.StringIO()):  # the per-sequence messages
                    cli.main(["track", str(split), "--det", "frcnn.txt", "--out", out, *extra])
        return go

    serial = best_of(run(), repeat)
    rows.append({"run": "serial", "seconds": serial, "speedup": 1.0})
    workers = best_of(run("--workers", "2"), repeat)
    rows.append({"run": "--workers 2 (pool start included)", "seconds": workers,
                 "speedup": serial / workers})
    try:
        import ray
    except ImportError:
        return rows
    t0 = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    start = time.perf_counter() - t0
    try:
        run("--ray")()  # warm the workers
        seconds = best_of(run("--ray"), repeat)
    finally:
        ray.shutdown()
    rows.append({"run": f"--ray (local, 2 CPUs; start-up {start:.1f} s excluded)",
                 "seconds": seconds, "speedup": serial / seconds})
    return rows


# ---- plots ---------------------------------------------------------------------------------------


def plot(peers: list[dict[str, Any]] | None, streams: list[dict[str, Any]]) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paths = []
    if peers:
        fig, ax = plt.subplots(figsize=(8, 3))
        names = [r["tracker"] for r in peers]
        ax.barh(names, [r["frames_per_s"] for r in peers], color="tab:blue")
        ax.set_xscale("log")
        ax.set_xlabel("frames / s (per-frame update only, MOT15-frcnn)")
        ax.invert_yaxis()
        fig.tight_layout()
        paths.append(RESULTS / "throughput_peers.png")
        fig.savefig(paths[-1], dpi=120)
        plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    xs = [r["streams"] for r in streams]
    for key in streams[0]:
        if key != "streams":
            ax.plot(xs, [r[key] for r in streams], marker="o",
                    label=key.replace("_frames_per_s", "").replace("_", " "))
    ax.set_xscale("log")
    ax.set_xlabel("streams (20 pedestrians each)")
    ax.set_ylabel("frames / s, all streams")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths.append(RESULTS / "throughput_streams.png")
    fig.savefig(paths[-1], dpi=120)
    plt.close(fig)
    return paths


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=5, help="timing runs (best kept)")
    ap.add_argument("--calls", type=int, default=2000, help="step calls per overhead run")
    ap.add_argument("--skip", nargs="*", default=[],
                    choices=("peers", "overhead", "streams", "split", "crowds"))
    args = ap.parse_args(argv)
    print(f"machine: {machine()}")
    root = os.environ.get("PEDTRACK_DATA")
    data = Path(root) if root else None
    peers = None
    if "peers" not in args.skip and data is not None:
        peers = bench_peers(mot15_frames(data), args.repeat)
        print_table("MOT15-frcnn, per-frame update only (11 sequences, 5,500 frames)", peers)
        write_csv("peers", peers)
    if "overhead" not in args.skip:
        rows = bench_overhead(args.calls, args.repeat)
        print_table("Per-call cost [us]", rows)
        write_csv("overhead", rows)
    streams = []
    if "streams" not in args.skip:
        streams = bench_streams(200, max(1, args.repeat // 2))
        print_table("MultiTracker, 20 pedestrians per stream [frames/s over all streams]", streams)
        write_csv("streams", streams)
    if "split" not in args.skip and data is not None:
        rows = bench_split(data, max(1, args.repeat // 2))
        print_table("pedtrack track MOT15/train --det frcnn.txt [s]", rows)
        write_csv("split", rows)
    if streams:
        for p in plot(peers, streams):
            print(f"wrote {p}")
    if "crowds" not in args.skip:
        # Each frame's fastest of 3 runs (the tracking is deterministic): a frame's cost without
        # the host's scheduling noise, which a single run's slowest frame mostly measures.
        subprocess.run([sys.executable, str(HERE / "crowds.py"), "--repeat", "3"], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
