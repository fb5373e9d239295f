"""Peak memory of a streamed run against the sequence length (issue 12, item 11).

Writes a synthetic MOTChallenge sequence (walkers crossing the image in lanes, detected with
P_D = 0.9, plus clutter: about 6 detections per frame) into a temporary folder and runs, each in
a fresh child process whose peak RSS is read with resource.getrusage(RUSAGE_CHILDREN):

  pedtrack-mot SEQ -o OUT              streamed (detections read, results written frame by frame)
  pedtrack track SEQ --out DIR         streamed too (pedtrack_cpp.track_sequence_to_file)
  pedtrack_cpp.track_sequence + write_results, the in-memory API (results held in memory)

on a baseline of 2*10^4 frames and on 2*10^5 frames, and prints the peak RSS of each, the ratio
long / baseline (1 = constant memory; 10 = linear) and the target (< 150 MB at 2*10^5 frames).
The streamed files are checked byte-identical to the in-memory API's.

    PYTHONPATH=python python benchmarks/bench_streaming.py [--exe build/py/pedtrack-mot]
    PYTHONPATH=python python benchmarks/bench_streaming.py --soak   # 10^6 frames, not in CI

--soak runs pedtrack-mot alone on 10^6 frames (about 6*10^6 detections) and reports peak RSS,
wall time and output sanity: the file reads back with read_results (frames within seqLength,
(frame, id) unique), rows sorted by frame, and the row count the executable printed.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import pedtrack_cpp as pt

WIDTH, HEIGHT, RATE = 1920, 1080, 30.0
LANES = 5          # walkers at a time, one per lane
CLUTTER = 1.0      # false detections per frame (Poisson)
P_DETECT = 0.9
CHUNK = 50_000     # frames generated at a time (the generator's own memory stays small)

# Peak RSS of a child: run it from a small Python parent and read RUSAGE_CHILDREN there, so
# each measurement is of one process alone.
_MEASURE = (
    "import resource, subprocess, sys, time\n"
    "t = time.perf_counter()\n"
    "p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
    "t = time.perf_counter() - t\n"
    "import json\n"
    "print(json.dumps({'rc': p.returncode, 'kib': resource.getrusage("
    "resource.RUSAGE_CHILDREN).ru_maxrss, 's': t, 'out': p.stdout, 'err': p.stderr[-2000:]}))\n"
)


def write_sequence(folder: Path, frames: int, seed: int = 0) -> Path:
    """<folder>/seq/{seqinfo.ini, det/det.txt} with `frames` frames; returns the sequence."""
    seq = folder / "seq"
    (seq / "det").mkdir(parents=True, exist_ok=True)
    (seq / "seqinfo.ini").write_text(
        "[Sequence]\nname=seq\nimDir=img1\nframeRate=30\n"
        f"seqLength={frames}\nimWidth={WIDTH}\nimHeight={HEIGHT}\nimExt=.jpg\n")
    rng = np.random.default_rng(seed)
    speed = rng.uniform(1.0, 4.0, LANES)  # px per frame
    phase = rng.uniform(0.0, WIDTH, LANES)
    lane_y = 150.0 + 160.0 * np.arange(LANES)
    with open(seq / "det" / "det.txt", "w") as out:
        for start in range(1, frames + 1, CHUNK):
            f = np.arange(start, min(start + CHUNK, frames + 1))
            # walkers: x wraps around the image (leaves right, a new one enters left)
            x = (phase[None, :] + speed[None, :] * f[:, None]) % (WIDTH - 60)
            frame = np.repeat(f, LANES)
            left = x.ravel() + rng.normal(0.0, 1.5, x.size)
            top = np.tile(lane_y, len(f)) + rng.normal(0.0, 1.5, x.size)
            keep = rng.random(x.size) < P_DETECT
            frame, left, top = frame[keep], left[keep], top[keep]
            score = rng.uniform(0.5, 1.0, frame.size)
            # clutter
            n_c = rng.poisson(CLUTTER, len(f))
            c_frame = np.repeat(f, n_c)
            c_left = rng.uniform(0, WIDTH - 60, c_frame.size)
            c_top = rng.uniform(0, HEIGHT - 130, c_frame.size)
            c_score = rng.uniform(0.0, 0.7, c_frame.size)
            all_frame = np.concatenate([frame, c_frame])
            order = np.argsort(all_frame, kind="stable")
            rows = np.column_stack([
                all_frame[order], np.concatenate([left, c_left])[order],
                np.concatenate([top, c_top])[order], np.concatenate([score, c_score])[order],
            ])
            np.savetxt(out, rows, fmt="%d,-1,%.2f,%.2f,50,120,%.3f", newline="\n")
    return seq


def measure(argv: list[str], env: dict[str, str] | None = None) -> dict:
    done = subprocess.run([sys.executable, "-c", _MEASURE, *argv], capture_output=True,
                          text=True, check=True, env=env)
    result = json.loads(done.stdout)
    if result["rc"] != 0:
        raise RuntimeError(f"{argv[0]} failed ({result['rc']}): {result['err']}")
    return result


def in_memory_api(seq: Path, out: Path) -> list[str]:
    code = (
        "import sys, pedtrack_cpp as pt\n"
        "seq = sys.argv[1]\n"
        "c = pt.config_for_sequence(pt.TrackerConfig.image_plane(), seq + '/seqinfo.ini')\n"
        "r = pt.track_sequence(seq + '/det/det.txt', seq + '/seqinfo.ini', c)\n"
        "pt.write_results(sys.argv[2], r['frame'], r['ids'], r['boxes'], r['scores'])\n"
    )
    return [sys.executable, "-c", code, str(seq), str(out)]


def runs(exe: str, frames: int, folder: Path) -> dict[str, dict]:
    seq = write_sequence(folder, frames)
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(Path(pt.__file__).parent.parent),
                                         env.get("PYTHONPATH", "")])
    out: dict[str, dict] = {}
    out["pedtrack-mot"] = measure([exe, str(seq), "-o", str(folder / "mot.txt")])
    out["pedtrack track"] = measure([sys.executable, "-m", "pedtrack_cpp.cli", "track", str(seq),
                                     "--out", str(folder / "cli")], env)
    out["track_sequence (in memory)"] = measure(in_memory_api(seq, folder / "api.txt"), env)
    reference = (folder / "api.txt").read_bytes()
    for name, path in (("pedtrack-mot", folder / "mot.txt"),
                       ("pedtrack track", folder / "cli" / "seq.txt")):
        if path.read_bytes() != reference:
            raise AssertionError(f"{name} wrote other bytes than track_sequence + write_results")
    out["rows"] = {"count": reference.count(b"\n"),
                   "detections": sum(1 for _ in open(seq / "det" / "det.txt"))}
    shutil.rmtree(seq)
    return out


def soak(exe: str, frames: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        t = time.perf_counter()
        seq = write_sequence(folder, frames)
        generated = time.perf_counter() - t
        size = (seq / "det" / "det.txt").stat().st_size
        res = measure([exe, str(seq), "-o", str(folder / "mot.txt")])
        table = pt.read_results(folder / "mot.txt", frames)  # frames <= seqLength, ids unique
        sorted_ok = bool(np.all(np.diff(table["frame"]) >= 0))
        printed = int(res["out"].split(": ")[1].split(" rows")[0])
        print(f"soak: {frames} frames, detection file {size / 2**20:.0f} MiB "
              f"(generated in {generated:.0f} s)")
        print(f"  pedtrack-mot: peak RSS {res['kib'] / 1024:.1f} MiB, wall {res['s']:.1f} s "
              f"({res['s'] / frames * 1e6:.1f} us/frame)")
        print(f"  output: {len(table['frame'])} rows (printed {printed}), last frame "
              f"{int(table['frame'][-1]) if len(table['frame']) else 0}, sorted {sorted_ok}, "
              f"read back with read_results(num_frames={frames}): ok")
        if printed != len(table["frame"]) or not sorted_ok:
            raise AssertionError("soak output is not sane")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--exe", default=os.environ.get("PEDTRACK_MOT_EXE")
                        or shutil.which("pedtrack-mot") or "build/py/pedtrack-mot")
    parser.add_argument("--baseline-frames", type=int, default=20_000)
    parser.add_argument("--frames", type=int, default=200_000)
    parser.add_argument("--soak", action="store_true", help="10^6-frame soak (not in CI)")
    parser.add_argument("--soak-frames", type=int, default=1_000_000)
    args = parser.parse_args()
    if args.soak:
        soak(args.exe, args.soak_frames)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        base = runs(args.exe, args.baseline_frames, Path(tmp) / "base")
        long = runs(args.exe, args.frames, Path(tmp) / "long")
    print(f"synthetic sequence, {LANES} walkers + {CLUTTER} clutter per frame; rows: "
          f"{base['rows']['detections']} / {long['rows']['detections']} detections, "
          f"{base['rows']['count']} / {long['rows']['count']} result rows")
    print(f"{'run':30s} {args.baseline_frames:>10d} fr {args.frames:>10d} fr   ratio   time")
    for name in ("pedtrack-mot", "pedtrack track", "track_sequence (in memory)"):
        b, l = base[name], long[name]
        print(f"{name:30s} {b['kib'] / 1024:10.1f} MiB {l['kib'] / 1024:10.1f} MiB "
              f"{l['kib'] / b['kib']:6.2f}  {l['s']:5.1f} s")
    peak = long["pedtrack-mot"]["kib"] / 1024
    print(f"target: pedtrack-mot peak RSS < 150 MB at {args.frames} frames: "
          f"{'met' if peak * 2**20 < 150e6 else 'NOT met'} ({peak * 2**20 / 1e6:.1f} MB)")
    print("streamed files byte-identical to track_sequence + write_results: yes")
    return 0


if __name__ == "__main__":
    sys.exit(main())
