"""Leave-one-sequence-out choice of the clutter map's prior weight, and the map against no map.

The spatial clutter map (``learning.clutter_map``, cpp/include/pedtrack/learning/clutter_map.hpp)
has one value that is not fixed by its definition: ``learning.clutter_map_prior_frames`` w, the
frames' worth of the global clutter density that every place starts with. The grid below includes
the map switched off. On MOT15 train ``det/frcnn.txt`` each of the 11 sequences is held out in turn:
the grid value with the best combined HOTA on the other 10 is chosen, and only the held-out
sequence is tracked with it; the 11 held-out result files are then scored together, so no
sequence is scored with a value chosen on it. The value chosen on all 11 frcnn sequences is then
run, unchanged, on the ACF detections (``det/det.txt``, leave-one-detector-out).

Usage: PEDTRACK_DATA=/path/to/shared/data python benchmarks/loso_clutter_map.py
Writes results/loso_clutter_map.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402

#: None: the map off (the image_plane() default before the map).
GRID: tuple[float | None, ...] = (None, 50.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0)
FAMILIES = ("HOTA", "CLEAR", "Identity")


def config(prior: float | None) -> Any:
    c = pt.TrackerConfig.image_plane()
    c.learning.clutter_map = prior is not None
    if prior is not None:
        c.learning.clutter_map_prior_frames = prior
    return c


def label(prior: float | None) -> str:
    return "map off" if prior is None else f"map, w = {prior:g}"


def run(split: Path, seqs: list[str], detector: str, prior: float | None,
        ev: mc.FastEvaluator) -> dict[str, dict]:
    out = {}
    for seq in seqs:
        r = pt.track_sequence(mc.detection_path(split, seq, detector), mc.seqinfo(split, seq),
                              config(prior))
        out[seq] = ev.sequence(seq, r["frame"], r["ids"], r["boxes"])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    seqs = mc.sequences(split, "frcnn")
    ev = mc.FastEvaluator(split, mc.ALL_SEQUENCES, FAMILIES)
    per = {prior: run(split, seqs, "frcnn", prior, ev) for prior in GRID}
    chosen: dict[str, Any] = {}
    held: dict[str, dict] = {}
    for seq in seqs:
        others = [s for s in seqs if s != seq]
        hota = {p: mc.summary(ev.combine({s: per[p][s] for s in others}))["HOTA"] for p in GRID}
        best = max(GRID, key=lambda p: hota[p])
        chosen[seq] = best
        held[seq] = per[best][seq]
        print(f"{seq:16s} chose {label(best):16s} (HOTA on the other {len(others)}: "
              f"{hota[best]:.2f})", flush=True)
    rows = {"held out: each sequence with the value chosen on the other 10":
            mc.summary(ev.combine(held))}
    for p in GRID:
        rows[f"{label(p)}, on all 11 (in-sample)"] = mc.summary(ev.combine(per[p]))
    all_hota = {p: rows[f"{label(p)}, on all 11 (in-sample)"]["HOTA"] for p in GRID}
    on_all = max(GRID, key=lambda p: all_hota[p])
    acf_seqs = mc.sequences(split, "det")
    acf = {p: mc.summary(ev.combine(run(split, acf_seqs, "det", p, ev))) for p in (None, on_all)}
    for name, r in rows.items():
        print(f"{name:64s} " + " ".join(f"{m} {r[m]:.1f}" for m in mc.HEADLINE), flush=True)
    for p, r in acf.items():
        print(f"ACF (held out) {label(p):49s} " + " ".join(f"{m} {r[m]:.1f}" for m in mc.HEADLINE))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "loso_clutter_map.json").write_text(json.dumps(
        {"grid": [label(p) for p in GRID], "chosen": {s: label(p) for s, p in chosen.items()},
         "frcnn": rows, "chosen_on_all_frcnn": label(on_all),
         "acf_held_out": {label(p): r for p, r in acf.items()}}, indent=2) + "\n")
    head = "| | " + " | ".join(mc.HEADLINE) + " |\n| --- |" + " --- |" * len(mc.HEADLINE) + "\n"
    fmt = lambda r: " | ".join(f"{r[m]:.1f}" if isinstance(r[m], float) else str(r[m])  # noqa: E731
                               for m in mc.HEADLINE)
    md = ["# The clutter map's prior weight, chosen leave-one-sequence-out\n",
          "Command: `PEDTRACK_DATA=... python benchmarks/loso_clutter_map.py` (TrackEval's metric "
          "code through `mot15_common.FastEvaluator`, MOT15 rules). See the module docstring.\n",
          "## MOT15 train, frcnn: 11 sequences\n", head +
          "".join(f"| {n} | {fmt(r)} |\n" for n, r in rows.items()),
          "Chosen per held-out sequence: " +
          ", ".join(f"{s} {label(p)}" for s, p in chosen.items()) + ".\n",
          f"## MOT15 train, ACF (det.txt): 8 sequences, held out\n\nThe value chosen on all 11 "
          f"frcnn sequences ({label(on_all)}) against the map off:\n", head +
          "".join(f"| {label(p)} | {fmt(r)} |\n" for p, r in acf.items())]
    (args.out / "loso_clutter_map.md").write_text("\n".join(md))
    print(f"wrote {args.out / 'loso_clutter_map.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
