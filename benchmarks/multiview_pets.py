"""Many cameras, one ground plane: PETS09-S2L1's trajectories through its 7 real calibrations,
synthetic detections per view (pedtrack_cpp.synthetic_views), three ways to track, judged in 3D.

For each detector profile (``synthetic_views.PROFILES``) and seed, a scene is built in a
temporary folder and tracked
  * by each view alone: ``pedtrack track SCENE/VIEW --calibration CAL --camera VIEW`` (preset
    ground, the defaults); its world tracks are scored against the scene's world gt of all
    persons, so a view is charged for the persons it never sees;
  * by a naive merge of those single-view ground tracks: two tracks from different views are
    one person when they share at least MERGE_MIN_COMMON frames and their mean ground distance
    over the common frames is below MERGE_MAX_DIST; the groups are the connected components
    (union-find), and a group's position in a frame is the mean of its members' positions there;
  * by the fused multi-camera tracker: ``pedtrack track SCENE --calibration CAL --fuse``
    (writes <scene>.txt with world tracks); where the CLI has no --fuse this prints
    "fused: not available" and goes on.
Every method is scored with ``evaluate_ground_plane`` (py-motmetrics, ground distance <= 1 m)
against the scene's gt/gt.txt. A method that raises or returns non-zero is recorded as an
error in the table (its message listed below it), never left out.

The table per profile gives MOTA, IDF1, IDSW, FP and FN: the mean over seeds and the worst
seed (the smallest MOTA and IDF1, the largest IDSW, FP and FN). "minus best single view" is,
per seed, fused (or naive merge) minus the best view on that seed and metric (largest MOTA /
IDF1, smallest IDSW / FP / FN), then mean and worst over seeds.

    PYTHONPATH=python python benchmarks/multiview_pets.py --data ../shared/data \\
        --out benchmarks/results/multiview_pets.md
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import shutil
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from pedtrack_cpp import _core
from pedtrack_cpp.cli import main as pedtrack
from pedtrack_cpp.ground_plane import evaluate_ground_plane
from pedtrack_cpp.mot import write_sequence_results
from pedtrack_cpp.synthetic_views import (
    PROFILES,
    SOURCE_SEQUENCE,
    calibration_cameras,
    make_multiview_scene,
)

#: Naive merge: the largest mean ground distance [m] of two tracks of one person (the 3D
#: evaluation's match distance) and the fewest common frames (1 s at 7 frames/s). Chosen from
#: principle, not tuned.
MERGE_MAX_DIST = 1.0
MERGE_MIN_COMMON = 7
METRICS = ("MOTA", "IDF1", "IDSW", "FP", "FN")
HIGHER_IS_BETTER = {"MOTA": True, "IDF1": True, "IDSW": False, "FP": False, "FN": False}
FUSED, NAIVE = "fused", "naive merge"


def _cli(argv: list[str]) -> tuple[int, str]:
    """pedtrack_cpp.cli.main in this process, its stdout and stderr kept (returned: the exit
    code and stderr's last line)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = pedtrack(argv)
        except SystemExit as done:  # argparse outside main's handler
            rc = done.code if isinstance(done.code, int) else 2
    lines = err.getvalue().strip().splitlines()
    return rc, lines[-1] if lines else ""


def _score(scene: Path, result: Path, into: Path) -> dict[str, float]:
    """evaluate_ground_plane of the result file against the scene's world gt: the file is
    copied as <into>/<scene>.txt."""
    into.mkdir(parents=True, exist_ok=True)
    shutil.copy(result, into / f"{scene.name}.txt")
    m = evaluate_ground_plane(scene.parent, into, [scene.name])[scene.name]
    return {k: float(m[k]) for k in METRICS}


def _tracks(path: Path) -> dict[int, dict[str, np.ndarray]]:
    """id -> frame (n,), world (n, 2), boxes (n, 4) of a result file."""
    r = _core.read_results(path)
    if r["world"].shape[1] != 2:
        raise ValueError(f"'{path}' has no world x, y in columns 8-9")
    out = {}
    for i in np.unique(r["id"]):
        k = r["id"] == i
        out[int(i)] = {"frame": r["frame"][k], "world": r["world"][k], "boxes": r["boxes"][k]}
    return out


def naive_merge(per_view: dict[str, Path], out_dir: Path, name: str) -> Path:
    """Merge single-view ground tracks by position (module docstring) into
    <out_dir>/<name>.txt. Two tracks a, b of different views are a candidate pair when
    |F_a cap F_b| >= MERGE_MIN_COMMON and their mean distance
    d_ab = (1 / |F_a cap F_b|) sum_f |x_a(f) - x_b(f)| < MERGE_MAX_DIST. Pairs are joined in
    increasing d_ab (union-find, Kruskal's order) unless the join would put two tracks of one
    view that overlap in time into one group (one view sees a person once per frame; without
    this rule the groups chain through the far views' noisy tracks and swallow several people).
    A group's position in frame f is the mean of its members' positions in f, its box the first
    member's there."""
    tracks = [(view, t) for view, path in per_view.items() for t in _tracks(path).values()]
    parent = list(range(len(tracks)))
    members: dict[int, list[int]] = {k: [k] for k in range(len(tracks))}

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    def compatible(ra: int, rb: int) -> bool:
        for a in members[ra]:
            for b in members[rb]:
                (va, ta), (vb, tb) = tracks[a], tracks[b]
                if va == vb and ta["frame"][0] <= tb["frame"][-1] and \
                        tb["frame"][0] <= ta["frame"][-1] and \
                        len(np.intersect1d(ta["frame"], tb["frame"], assume_unique=True)):
                    return False
        return True

    pairs = []
    for a in range(len(tracks)):
        for b in range(a + 1, len(tracks)):
            (va, ta), (vb, tb) = tracks[a], tracks[b]
            if va == vb:
                continue
            _, ia, ib = np.intersect1d(ta["frame"], tb["frame"], assume_unique=True,
                                       return_indices=True)
            if len(ia) < MERGE_MIN_COMMON:
                continue
            d = float(np.linalg.norm(ta["world"][ia] - tb["world"][ib], axis=1).mean())
            if d < MERGE_MAX_DIST:
                pairs.append((d, a, b))
    for _, a, b in sorted(pairs):
        ra, rb = find(a), find(b)
        if ra != rb and compatible(ra, rb):
            parent[ra] = rb
            members[rb] += members.pop(ra)
    groups: dict[int, list[int]] = {}
    for k in range(len(tracks)):
        groups.setdefault(find(k), []).append(k)
    ordered = sorted(groups.values(), key=lambda g: min(int(tracks[k][1]["frame"][0]) for k in g))
    rows_f, rows_id, rows_box, rows_w = [], [], [], []
    for gid, members in enumerate(ordered, start=1):
        frames = np.unique(np.concatenate([tracks[k][1]["frame"] for k in members]))
        total = np.zeros((len(frames), 2))
        count = np.zeros(len(frames))
        box = np.full((len(frames), 4), np.nan)
        for k in members:
            t = tracks[k][1]
            at = np.searchsorted(frames, t["frame"])
            total[at] += t["world"]
            count[at] += 1
            fresh = np.isnan(box[at, 0])
            box[at[fresh]] = t["boxes"][fresh]
        rows_f.append(frames)
        rows_id.append(np.full(len(frames), gid))
        rows_box.append(box)
        rows_w.append(total / count[:, None])
    frame = np.concatenate(rows_f) if rows_f else np.zeros(0, dtype=np.int64)
    order = np.argsort(frame, kind="stable")
    cat = (lambda xs, w: np.concatenate(xs)[order] if xs else np.zeros((0, w)))  # noqa: E731
    return write_sequence_results(out_dir, name, frame[order],
                                  np.concatenate(rows_id)[order] if rows_id else frame,
                                  cat(rows_box, 4), np.ones(len(frame)), cat(rows_w, 2))


def run_scene(data: Path, profile: str, seed: int, views: list[str] | None,
              frames: int | None) -> dict:
    """Build one scene and score every method: {"scene", "counts", "seconds", "methods":
    {method: metrics dict or {"error": message} or {"unavailable": message}}}."""
    cal = data / "calibration" / SOURCE_SEQUENCE / "calibration.json"
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="multiview_pets_") as tmp_name:
        tmp = Path(tmp_name)
        scene = make_multiview_scene(tmp / "scenes", data_dir=data, profile=profile, seed=seed,
                                     views=views, frames=frames)
        meta = json.loads((scene / "scene.json").read_text())
        methods: dict[str, dict] = {}
        per_view: dict[str, Path] = {}
        for view in meta["views"]:
            out = tmp / "single" / view
            try:
                rc, err = _cli(["track", str(scene / view), "--calibration", str(cal),
                                "--camera", view, "--out", str(out)])
                if rc != 0:
                    raise RuntimeError(f"exit code {rc}: {err}")
                per_view[view] = out / f"{view}.txt"
                methods[view] = _score(scene, per_view[view], tmp / "scored" / view)
            except Exception as e:  # noqa: BLE001 -- recorded in the table, not hidden
                methods[view] = {"error": f"{type(e).__name__}: {e}"}
        try:
            merged = naive_merge(per_view, tmp / "naive", scene.name)
            methods[NAIVE] = _score(scene, merged, tmp / "scored" / "naive")
        except Exception as e:  # noqa: BLE001
            methods[NAIVE] = {"error": f"{type(e).__name__}: {e}"}
        try:
            out = tmp / "fused"
            rc, err = _cli(["track", str(scene), "--calibration", str(cal), "--fuse",
                            "--out", str(out)])
            if rc != 0 and "unrecognized arguments" in err and "--fuse" in err:
                methods[FUSED] = {"unavailable": err}
            elif rc != 0:
                raise RuntimeError(f"exit code {rc}: {err}")
            else:
                methods[FUSED] = _score(scene, out / f"{scene.name}.txt", tmp / "scored" / "f")
        except Exception as e:  # noqa: BLE001
            methods[FUSED] = {"error": f"{type(e).__name__}: {e}"}
    return {"scene": scene.name, "profile": profile, "seed": seed, "counts": meta["counts"],
            "frames": meta["frames"], "methods": methods,
            "seconds": time.perf_counter() - start}


# ---- tables ----------------------------------------------------------------------------------


def _worst(metric: str, values: list[float]) -> float:
    return min(values) if HIGHER_IS_BETTER[metric] else max(values)


def _fmt(metric: str, v: float) -> str:
    return f"{v:.1f}" if metric in ("MOTA", "IDF1") else f"{v:.0f}" if float(v).is_integer() \
        else f"{v:.1f}"  # fmt: skip


def profile_table(profile: str, scenes: list[dict], views: list[str]) -> tuple[str, list[str]]:
    """The Markdown table of one profile's scenes and the lines of its errors."""
    rows = [FUSED, NAIVE, *views]
    head = "| method | " + " | ".join(f"{m} mean | {m} worst" for m in METRICS) + " |"
    lines = [f"### {profile} ({len(scenes)} seeds: "
             f"{', '.join(str(s['seed']) for s in scenes)})", "", head,
             "| --- |" + " ---: | ---: |" * len(METRICS)]
    notes: list[str] = []
    for method in rows:
        got = [s["methods"].get(method, {"error": "not run"}) for s in scenes]
        bad = [(s["seed"], g) for s, g in zip(scenes, got) if not all(k in g for k in METRICS)]
        if bad:
            what = "not available" if all("unavailable" in g for _, g in bad) else "error"
            lines.append(f"| {method} | " + " | ".join(
                [f"{what} ({len(bad)} of {len(scenes)} seeds)"] + [""] * (2 * len(METRICS) - 1))
                + " |")  # fmt: skip
            for seed, g in bad:
                notes.append(f"- {profile}, {method}, seed {seed}: "
                             f"{g.get('error') or g.get('unavailable')}")
            continue
        cells = []
        for m in METRICS:
            vals = [g[m] for g in got]
            cells += [_fmt(m, float(np.mean(vals))), _fmt(m, _worst(m, vals))]
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    lines.append("")
    for method in (FUSED, NAIVE):
        diffs: dict[str, list[float]] = {m: [] for m in METRICS}
        for s in scenes:
            g = s["methods"].get(method, {})
            singles = [s["methods"][v] for v in views if all(k in s["methods"].get(v, {})
                                                             for k in METRICS)]
            if not all(k in g for k in METRICS) or not singles:
                diffs = {}
                break
            for m in METRICS:
                best = (max if HIGHER_IS_BETTER[m] else min)(v[m] for v in singles)
                diffs[m].append(g[m] - best)
        if not diffs:
            lines.append(f"{method} minus best single view: not available")
            continue
        parts = []
        for m in METRICS:
            worst = min(diffs[m]) if HIGHER_IS_BETTER[m] else max(diffs[m])
            parts.append(f"{m} {np.mean(diffs[m]):+.1f} (worst {worst:+.1f})")
        lines.append(f"{method} minus best single view, mean (worst seed): " + ", ".join(parts))
    lines.append("")
    return "\n".join(lines), notes


def counts_table(profile: str, scenes: list[dict], views: list[str]) -> str:
    """Per view, mean over seeds: the share of the world gt rows in view, the share of those
    detected, the share hidden (P_D = 0), false boxes per frame."""
    lines = [f"Detections of {profile} (mean over seeds): share of the world gt rows in view, "
             "of those detected and hidden (visible share below occluded_below), false boxes "
             "per frame", "", "| view | in view | detected | hidden | clutter / frame |",
             "| --- | ---: | ---: | ---: | ---: |"]  # fmt: skip
    for view in views:
        c = [s["counts"][view] for s in scenes]
        gt_rows = [s["gt_rows"] for s in scenes]
        inview = np.mean([x["in_view"] / g for x, g in zip(c, gt_rows)])
        det = np.mean([x["detected"] / max(x["in_view"], 1) for x in c])
        hid = np.mean([x["hidden"] / max(x["in_view"], 1) for x in c])
        clut = np.mean([x["clutter"] / s["frames"] for x, s in zip(c, scenes)])
        lines.append(f"| {view} | {inview:.2f} | {det:.2f} | {hid:.2f} | {clut:.2f} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", default="../shared/data", type=Path)
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    parser.add_argument("--profiles", nargs="+", default=list(PROFILES), choices=list(PROFILES))
    parser.add_argument("--views", nargs="+", help="cameras (default: all of the calibration)")
    parser.add_argument("--frames", type=int, help="only the first N frames (a short run)")
    parser.add_argument("--jobs", type=int, default=1, help="scenes in parallel (processes)")
    parser.add_argument("--out", type=Path, help="also write the tables as Markdown")
    args = parser.parse_args(argv)
    if args.seeds < 1 or args.jobs < 1:
        parser.error("--seeds and --jobs must be >= 1")
    cal = args.data / "calibration" / SOURCE_SEQUENCE / "calibration.json"
    views = args.views or calibration_cameras(cal)
    tasks = [(p, s) for p in args.profiles for s in range(args.seeds)]
    start = time.perf_counter()
    call = [(args.data, p, s, args.views, args.frames) for p, s in tasks]
    if args.jobs == 1:
        results = [run_scene(*c) for c in call]
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            results = list(pool.map(run_scene, *zip(*call)))
    wall = time.perf_counter() - start
    if any(r["methods"][FUSED].get("unavailable") for r in results):
        print("fused: not available")
    sections, notes = [], []
    for p in args.profiles:
        scenes = [r for r in results if r["profile"] == p]
        for s in scenes:
            s["gt_rows"] = _gt_rows_upto(args.data, s["frames"])
        table, errs = profile_table(p, scenes, views)
        sections.append(table + "\n" + counts_table(p, scenes, views))
        notes += errs
    body = "\n".join(sections)
    if notes:
        body += "\nErrors and unavailable methods:\n\n" + "\n".join(notes) + "\n"
    per_scene = wall / len(results)
    body += (f"\n{len(results)} scenes of {results[0]['frames']} frames in {wall:.0f} s "
             f"({per_scene:.0f} s a scene, --jobs {args.jobs}).\n")
    print(body)
    if args.out is not None:
        command = " ".join(["python benchmarks/multiview_pets.py",
                            *(argv if argv is not None else sys.argv[1:])])
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(
            "# Many cameras, one ground plane: PETS09-S2L1 through its 7 calibrations\n\n"
            f"`PYTHONPATH=python {command.strip()}`\n\n"
            "Synthetic detections of the PETS09-S2L1 gt trajectories in each calibrated view "
            "(pedtrack_cpp.synthetic_views: occlusion by nearer people, edge noise, Poisson "
            "clutter, Beta scores; profiles frcnn-like and acf-like). Scored by "
            "evaluate_ground_plane (py-motmetrics) at 1 m against the world gt of all persons. "
            "Single views and the naive merge use the defaults (preset ground); nothing was "
            "tuned on these scenes. \"worst\" is the smallest MOTA / IDF1 and the largest "
            "IDSW / FP / FN over the seeds.\n\n" + body)
        print(f"wrote {args.out}")
    return 0


def _gt_rows_upto(data: Path, frames: int) -> int:
    gt = _core.read_ground_truth(data / "MOT15" / "train" / SOURCE_SEQUENCE / "gt" / "gt.txt")
    return int((gt["frame"] <= frames).sum())


if __name__ == "__main__":
    sys.exit(main())
