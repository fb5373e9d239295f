"""Leave-one-sequence-out check of the values chosen for the default on MOT15 frcnn.

``TrackerConfig.image_plane()`` sets three values by measurement (config.hpp says which and
why): jipda.p_gate, report.max_misses and existence.w_delete. Here each of the 11 frcnn
sequences is held out in turn: the combination of those three, from the grid below, with the
best combined HOTA on the other 10 sequences is chosen, and only the held-out sequence is tracked
with it. The 11 held-out result files are then evaluated together: a number in which no
sequence was seen by the choice made for it.

Usage: PYTHONPATH=python PEDTRACK_DATA=/path/to/shared/data python benchmarks/loso_default.py
Writes results/loso_default.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import itertools
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402
from pedtrack_cpp.evaluation import COMBINED, evaluate  # noqa: E402

GRID = {"jipda.p_gate": (0.99, 0.99999), "report.max_misses": (1, 2),
        "existence.w_delete": (0.03, 0.01)}


def config(values: dict) -> pt.TrackerConfig:
    c = pt.TrackerConfig.image_plane()
    for key, value in values.items():
        c.set(key, value)
    return c


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--detector", default="frcnn", choices=mc.DETECTORS)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    seqs = mc.sequences(split, args.detector)
    combos = [dict(zip(GRID, v)) for v in itertools.product(*GRID.values())]
    with tempfile.TemporaryDirectory(prefix="pedtrack-loso-") as tmp:
        root = Path(tmp)
        for n, values in enumerate(combos):  # every combination on every sequence, once
            c = config(values)
            (root / str(n)).mkdir()
            for seq in seqs:
                r = pt.track_sequence(mc.detection_path(split, seq, args.detector),
                                      mc.seqinfo(split, seq), c)
                pt.write_results(root / str(n) / f"{seq}.txt", r["frame"], r["ids"], r["boxes"],
                                 r["scores"])
        chosen, held = {}, root / "held_out"
        for seq in seqs:
            others = [s for s in seqs if s != seq]
            scores = [evaluate(split, root / str(n), others)[COMBINED]["HOTA"]
                      for n in range(len(combos))]
            best = max(range(len(combos)), key=lambda n: scores[n])
            chosen[seq] = combos[best]
            held.mkdir(exist_ok=True)
            (held / f"{seq}.txt").write_bytes((root / str(best) / f"{seq}.txt").read_bytes())
            print(f"{seq:16s} chose {combos[best]} (HOTA on the other {len(others)}: "
                  f"{scores[best]:.2f})", flush=True)
        c = evaluate(split, held, seqs)[COMBINED]
        default = evaluate(split, root / str(combos.index(
            {k: pt.TrackerConfig.image_plane().get(k) for k in GRID})), seqs)[COMBINED]
    line = {m: round(c[m], 2) for m in mc.HEADLINE}
    print(f"held out (LOSO): {line}\nthe default's values on all: "
          f"{ {m: round(default[m], 2) for m in mc.HEADLINE} }")
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "loso_default.json").write_text(json.dumps(
        {"detector": args.detector, "grid": GRID, "chosen": chosen, "held_out": line,
         "default_in_sample": {m: default[m] for m in mc.HEADLINE}}, indent=2) + "\n")
    (args.out / "loso_default.md").write_text(
        f"# Leave-one-sequence-out check of the default ({args.detector})\n\n"
        "Command: `PYTHONPATH=python PEDTRACK_DATA=... python benchmarks/loso_default.py`\n\n"
        "| | " + " | ".join(mc.HEADLINE) + " |\n| --- |" + " --- |" * len(mc.HEADLINE) + "\n"
        "| held out (each sequence tracked with the values chosen on the other 10) | " +
        " | ".join(f"{line[m]:g}" for m in mc.HEADLINE) + " |\n"
        "| the default's values on all sequences | " +
        " | ".join(f"{default[m]:.2f}" for m in mc.HEADLINE) + " |\n\n" +
        "\n".join(f"- {s}: {v}" for s, v in chosen.items()) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
