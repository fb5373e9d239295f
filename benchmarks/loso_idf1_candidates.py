"""Leave-one-sequence-out probes of the image-plane default's IDF1 on MOT15 frcnn (issue 25).

Each family below varies one value of ``TrackerConfig.image_plane()`` over a grid that includes
the default; every other value stays at its default:

* ``existence.p_survival`` per step (the existence odds cap that sets how many misses an
  established track survives),
* the same as a survival time tau [s] per second of the sequence, P_S = exp(-dt / tau), so that
  it does not depend on the frame rate (set per sequence from seqinfo.ini),
* ``existence.w_confirm`` = ``report.min_existence`` (a confirmation that needs more evidence),
* ``report.max_misses`` (frames a missed track is still written).

On MOT15 train ``det/frcnn.txt`` each of the 11 sequences is held out in turn: the grid value
with the best combined score (HOTA, then separately IDF1) on the other 10 is chosen, and only the
held-out sequence is scored with it; the 11 held-out results are combined. No other detection
set is run: ACF and HOG are held out for whatever this selects. Under each family's table, the
per-sequence IDF1 change at every value shows which sequences carry an in-sample gain and which
pay for it.

Usage: PEDTRACK_DATA=/path/to/shared/data python benchmarks/loso_idf1_candidates.py
Writes results/loso_idf1_candidates.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402

FAMILIES = ("HOTA", "CLEAR", "Identity")
#: family -> (label of each value, the grid); the first value of each grid is the default.
GRID: dict[str, tuple[str, tuple[float, ...]]] = {
    "p_survival per step": ("P_S", (0.999, 0.9995, 0.9998, 0.9999, 0.99995, 0.99999)),
    "survival time [s]": ("tau", (33.3, 100.0, 333.0, 1000.0, 3333.0)),
    "w_confirm = min_existence": ("w", (0.5, 0.7, 0.8, 0.9, 0.95)),
    "report.max_misses": ("m", (2, 0, 1)),
}


def config(family: str, value: float, frame_rate: float) -> Any:
    c = pt.TrackerConfig.image_plane()
    if family == "p_survival per step":
        c.existence.p_survival = value
    elif family == "survival time [s]":
        c.existence.p_survival = math.exp(-1.0 / (frame_rate * value))
    elif family == "w_confirm = min_existence":
        c.existence.w_confirm = value
        c.report.min_existence = value
    else:
        c.report.max_misses = int(value)
    return c


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    seqs = mc.sequences(split, "frcnn")
    ev = mc.FastEvaluator(split, seqs, FAMILIES)
    rate = {s: float(pt.read_seqinfo(mc.seqinfo(split, s))["frame_rate"]) for s in seqs}
    lines = ["# Leave-one-sequence-out probes of the default's IDF1 (MOT15 frcnn)", "",
             "    PEDTRACK_DATA=... python benchmarks/loso_idf1_candidates.py", "",
             "Every number is MOT15 train det/frcnn.txt. `held out`: each sequence scored with the "
             "value chosen on the other 10 (by the criterion named), combined over the 11. "
             "`in-sample`: one value on all 11.", ""]
    record: dict[str, Any] = {}
    for family, (name, grid) in GRID.items():
        per = {}
        for v in grid:
            per[v] = {}
            for s in seqs:
                r = pt.track_sequence(mc.detection_path(split, s, "frcnn"), mc.seqinfo(split, s),
                                      config(family, v, rate[s]))
                per[v][s] = ev.sequence(s, r["frame"], r["ids"], r["boxes"])
        lines += [f"## {family}", "", "| row | HOTA | MOTA | IDF1 | chosen |",
                  "| --- | --- | --- | --- | --- |"]
        rec: dict[str, Any] = {}
        for crit in ("HOTA", "IDF1"):
            m, chosen = mc.leave_one_sequence_out(ev, seqs, grid, per, crit)
            picks = ", ".join(f"{name} = {v:g}" for v in sorted(set(chosen.values())))
            lines.append(f"| held out, chosen by {crit} | {m['HOTA']:.2f} | {m['MOTA']:.2f} | "
                         f"{m['IDF1']:.2f} | {picks} |")
            rec[f"held out by {crit}"] = {"metrics": m, "chosen": chosen}
        for v in grid:
            m = mc.summary(ev.combine(per[v]))
            tag = " (default)" if v == grid[0] else ""
            lines.append(f"| {name} = {v:g}{tag}, in-sample | {m['HOTA']:.2f} | {m['MOTA']:.2f} "
                         f"| {m['IDF1']:.2f} | |")
            rec[f"{name} = {v:g}"] = m
        lines += [""] + mc.idf1_change_lines(
            seqs, per, [(v, f"{name} = {v:g}") for v in grid],
            "per sequence: IDF1 at the default, and the change at each value")
        rec["per sequence IDF1"] = {f"{name} = {v:g}": {s: mc.summary(per[v][s])["IDF1"]
                                                       for s in seqs} for v in grid}
        lines.append("")
        record[family] = rec
        print("\n".join(lines[-(len(grid) + 5):]), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "loso_idf1_candidates.md").write_text("\n".join(lines) + "\n")
    (args.out / "loso_idf1_candidates.json").write_text(
        json.dumps(record, indent=1, default=float) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
