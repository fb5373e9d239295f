"""Tune the image-plane preset on MOT15 train, leave one sequence out.

Protocol (every number below is reproducible with the command printed at the top of the output):

* Start point ``START``: the untuned image-plane values (the paper's metre values divided by a
  1.7 m pedestrian: sigma_q = 0.836 / 1.7, sigma_r = 0.141 / 1.7 box heights, foot point, P_D
  0.99, clutter 15, birth 0.7, w_init / w_confirm / w_delete 0.65 / 0.85 / 0.003, birth velocity
  1.5 heights/s, size 0.2 / 0.05, report only confirmed tracks in detected frames), on top of
  ``TrackerConfig()`` (the paper's values, which never change), so a rerun after the preset in
  config.hpp has been changed starts from the same place.
* Search: coordinate descent over fixed grids (``GRIDS``, chosen before looking at any result):
  for each parameter in turn, try every grid value with the others fixed and keep the best
  (ties keep the current value); repeat for ``--sweeps`` sweeps or until a sweep changes nothing.
* Objective: IDF1 + MOTA of the training sequences combined (TrackEval's CLEAR and Identity
  metrics, computed in-process by ``mot15_common.FastEvaluator``, identical to
  ``pedtrack_cpp.evaluation.evaluate``); HOTA is computed only for the reported numbers.
* Leave one sequence out: for every sequence S, tune on the other sequences, then track S with
  the configuration tuned without it; the held-out table combines these 11 (or 8) runs. The
  preset that goes into config.hpp is tuned on all sequences ("ALL"), with ``--final-sweeps``.
* Stages, each with its own folds:
  1. ``jipda-frcnn``: every JIPDA and shared parameter, on det/frcnn.txt (11 sequences).
  2. ``gnn-frcnn``: the GNN fields only (gate, confirmation, deletion), from stage 1's result
     of the same fold (the kinematic and size models are shared with JIPDA).
  3. ``jipda-det``: the detector-dependent fields (score threshold, P_D, clutter, birth, w_init,
     w_confirm) on det/det.txt (8 sequences), from stage 1's result of the same fold.
  4. ``gnn-det``: not tuned: stage 3's detector fields with stage 2's GNN fields, same fold.
* Wider grids (sigma_q up to 5, P_D down to 0.3, clutter 0.25, birth 0.99, GNN gate 0.9999999)
  and a tuned GNN stage on det.txt were tried once: they picked edge values and did worse on
  the held-out sequences (JIPDA HOTA 36.6 instead of 37.1 on frcnn, 32.1 instead of 36.2 on
  det), so the grids stay as they are.

Usage: PYTHONPATH=python PEDTRACK_DATA=/work/shared/data python benchmarks/tune_mot15.py
Writes benchmarks/results/tune_mot15.json and tune_mot15.md (``--out``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402

#: The untuned image-plane values (see the module docstring); keys are TrackerConfig fields.
START: dict[str, Any] = {
    "measurement.noise_scale": "box_height",
    "measurement.anchor": "foot",
    "measurement.noise_x_ratio": 1.0,
    "kinematic.sigma_q": 0.836 / 1.7,
    "kinematic.sigma_r": 0.141 / 1.7,
    "detection.score_threshold": -1e9,  # keep every detection until tuned
    "jipda.p_detect": 0.99,
    "jipda.clutter_count": 15.0,
    "jipda.birth_threshold": 0.7,
    "existence.w_init": 0.65,
    "existence.w_confirm": 0.85,
    "existence.w_delete": 0.003,
    "existence.p_survival": 0.999,
    "birth.velocity_sigma": 1.5,
    "size.sigma_q": 0.2,
    "size.sigma_r": 0.05,
    "report.max_misses": 0,
    "report.min_existence": 0.0,
    "gnn.p_gate": 0.99,
    "gnn.confirm_hits": 3,
    "gnn.max_misses": 30,
    "gnn.tentative_max_misses": 1,
}

#: Stage 1 grids, in the order coordinate descent visits them (the most influential first).
JIPDA_GRID: dict[str, list[Any]] = {
    "detection.score_threshold": [-1e9, 0.6, 0.7, 0.8, 0.9],
    "measurement.noise_x_ratio": [0.35, 0.5, 0.7, 1.0],
    "kinematic.sigma_r": [0.03, 0.05, 0.083, 0.12, 0.17],
    "kinematic.sigma_q": [0.15, 0.3, 0.49, 0.8, 1.3],
    "jipda.p_detect": [0.5, 0.7, 0.85, 0.99],
    "jipda.clutter_count": [1.0, 4.0, 15.0, 50.0],
    "jipda.birth_threshold": [0.5, 0.7, 0.9, 0.97],
    "existence.w_init": [0.3, 0.5, 0.65, 0.8],
    "existence.w_confirm": [0.7, 0.85, 0.95, 0.99],
    "existence.w_delete": [0.001, 0.003, 0.01, 0.03],
    "birth.velocity_sigma": [0.3, 0.7, 1.5, 3.0],
    "size.sigma_q": [0.05, 0.1, 0.2, 0.4],
    "measurement.anchor": ["foot", "centre"],
    "report.min_existence": [0.0, 0.5, 0.8, 0.95],
    "report.max_misses": [0, 1, 3],
}
#: Stage 2 grids (GNN fields; kinematic GNN always gates at gnn.p_gate).
GNN_GRID: dict[str, list[Any]] = {
    "gnn.p_gate": [0.9, 0.99, 0.999, 0.99999],
    "gnn.confirm_hits": [1, 2, 3, 5],
    "gnn.max_misses": [3, 10, 30, 60],
    "gnn.tentative_max_misses": [1, 2, 3],
}
#: Stage 3 grids: the fields that depend on the detector (ACF scores are not probabilities).
DET_GRID: dict[str, list[Any]] = {
    "detection.score_threshold": [-1e9, 0.0, 5.0, 10.0, 20.0, 30.0, 40.0],
    "jipda.p_detect": [0.5, 0.7, 0.85, 0.99],
    "jipda.clutter_count": [1.0, 4.0, 15.0, 50.0],
    "jipda.birth_threshold": [0.5, 0.7, 0.9, 0.97],
    "existence.w_init": [0.3, 0.5, 0.65, 0.8],
    "existence.w_confirm": [0.7, 0.85, 0.95, 0.99],
}

_ENUM_TYPES = {"measurement.noise_scale": pt.NoiseScale, "measurement.anchor": pt.Anchor}


def build_config(method: str, params: dict[str, Any]) -> Any:
    """TrackerConfig() (the paper's values) with the given fields set."""
    c = pt.TrackerConfig()
    c.method = pt.Method.__members__[method]
    for key, value in params.items():
        if key in _ENUM_TYPES:
            value = _ENUM_TYPES[key].__members__[value]
        mc.set_param(c, key, value)
    c.validate()
    return c


class Runner:
    """Tracks and evaluates configurations, caching per-sequence TrackEval results."""

    def __init__(self, split: Path, detector: str) -> None:
        self.split, self.detector = split, detector
        self.seqs = mc.sequences(split, detector)
        self.fast = mc.FastEvaluator(split, self.seqs, ("CLEAR", "Identity"))
        self.full = mc.FastEvaluator(split, self.seqs, ("HOTA", "CLEAR", "Identity"))
        self.cache: dict[tuple, dict[str, dict]] = {}
        self.evaluations = 0

    def _track(self, method: str, params: dict[str, Any], seq: str) -> dict:
        c = build_config(method, params)
        return pt.track_sequence(mc.detection_path(self.split, seq, self.detector),
                                 mc.seqinfo(self.split, seq), c)

    def per_sequence(self, method: str, params: dict[str, Any]) -> dict[str, dict]:
        key = (method, tuple(sorted((k, repr(v)) for k, v in params.items())))
        if key not in self.cache:
            self.evaluations += 1
            out = {}
            for seq in self.seqs:
                r = self._track(method, params, seq)
                out[seq] = self.fast.sequence(seq, r["frame"], r["ids"], r["boxes"])
            self.cache[key] = out
        return self.cache[key]

    def objective(self, method: str, params: dict[str, Any], train: list[str]) -> float:
        per = self.per_sequence(method, params)
        s = mc.summary(self.fast.combine({q: per[q] for q in train}))
        return float(s["IDF1"] + s["MOTA"])

    def with_hota(self, method: str, params: dict[str, Any], seq: str) -> dict:
        r = self._track(method, params, seq)
        return self.full.sequence(seq, r["frame"], r["ids"], r["boxes"])


def coordinate_descent(runner: Runner, method: str, start: dict[str, Any],
                       grid: dict[str, list[Any]], train: list[str], sweeps: int,
                       log: Any) -> tuple[dict[str, Any], float]:
    current = dict(start)
    best = runner.objective(method, current, train)
    for sweep in range(sweeps):
        changed = False
        for key, values in grid.items():
            for value in values:
                if value == current.get(key):
                    continue
                trial = {**current, key: value}
                score = runner.objective(method, trial, train)
                if score > best + 1e-9:
                    best, current, changed = score, trial, True
            log(f"    sweep {sweep + 1} {key} = {current[key]!r}  objective {best:.3f}")
        if not changed:
            break
    return current, best


def _fmt(v: Any) -> str:
    return f"{v:.3f}" if isinstance(v, float) else str(v)


def table(rows: dict[str, dict[str, Any]]) -> str:
    head = "| sequence | " + " | ".join(mc.HEADLINE) + " |"
    lines = [head, "|" + " --- |" * (len(mc.HEADLINE) + 1)]
    for name, m in rows.items():
        lines.append(f"| {name} | " + " | ".join(_fmt(m[k]) for k in mc.HEADLINE) + " |")
    return "\n".join(lines)


def clean(summary: dict[str, Any]) -> dict[str, Any]:
    return {k: (float(v) if isinstance(v, (float, np.floating)) else int(v))
            for k, v in summary.items()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweeps", type=int, default=1, help="coordinate-descent sweeps per fold")
    ap.add_argument("--final-sweeps", type=int, default=2, help="sweeps for the ALL preset")
    ap.add_argument("--no-loso", action="store_true", help="tune only the ALL preset")
    ap.add_argument("--out", type=Path,
                    default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    split = mc.data_root()
    command = "PYTHONPATH=python PEDTRACK_DATA=... python benchmarks/tune_mot15.py " + \
        shlex.join(argv if argv is not None else sys.argv[1:])
    t0 = time.time()

    def log(msg: str) -> None:
        print(f"[{time.time() - t0:7.1f}s] {msg}", flush=True)

    log(command)
    frcnn, det = Runner(split, "frcnn"), Runner(split, "det")
    report: dict[str, Any] = {"command": command, "start": START, "grids": {
        "jipda-frcnn": JIPDA_GRID, "gnn-frcnn": GNN_GRID, "jipda-det": DET_GRID},
        "objective": "IDF1 + MOTA of the training sequences combined", "stages": {}}
    folds = ([] if args.no_loso else list(frcnn.seqs)) + ["ALL"]
    chosen: dict[str, dict[str, dict[str, Any]]] = {
        "jipda-frcnn": {}, "gnn-frcnn": {}, "jipda-det": {}, "gnn-det": {}}

    def tune(stage: str, runner: Runner, method: str, grid: dict, base_of: Any,
             fold_list: list[str]) -> None:
        for fold in fold_list:
            train = [s for s in runner.seqs if s != fold]
            sweeps = args.final_sweeps if fold == "ALL" else args.sweeps
            log(f"{stage} fold {fold}: tuning on {len(train)} sequences")
            params, score = coordinate_descent(runner, method, base_of(fold), grid, train,
                                               sweeps, log)
            chosen[stage][fold] = params
            log(f"{stage} fold {fold}: objective {score:.3f}, {runner.evaluations} evaluations")

    tune("jipda-frcnn", frcnn, "jipda", JIPDA_GRID, lambda f: dict(START), folds)
    tune("gnn-frcnn", frcnn, "gnn", GNN_GRID, lambda f: dict(chosen["jipda-frcnn"][f]), folds)
    det_folds = [f for f in folds if f == "ALL" or f in det.seqs]
    tune("jipda-det", det, "jipda", DET_GRID, lambda f: dict(chosen["jipda-frcnn"][f]),
         det_folds)
    for f in det_folds:
        gnn_fields = {k: v for k, v in chosen["gnn-frcnn"][f].items() if k.startswith("gnn.")}
        chosen["gnn-det"][f] = {**chosen["jipda-det"][f], **gnn_fields}

    md = [f"# MOT15 train: leave-one-sequence-out tuning\n\nCommand: `{command}`\n",
          "Objective: IDF1 + MOTA of the training sequences (TrackEval CLEAR + Identity). "
          "Held-out: each sequence tracked with the configuration tuned on the other "
          "sequences; COMBINED combines those runs. In-sample: the ALL preset on every "
          "sequence (what config.hpp holds).\n"]
    for stage, runner, method in (("jipda-frcnn", frcnn, "jipda"), ("gnn-frcnn", frcnn, "gnn"),
                                  ("jipda-det", det, "jipda"), ("gnn-det", det, "gnn")):
        entry: dict[str, Any] = {"params": chosen[stage]}
        if not args.no_loso:
            held = {s: runner.with_hota(method, chosen[stage][s], s) for s in runner.seqs}
            rows = {s: clean(mc.summary(r)) for s, r in held.items()}
            rows["COMBINED"] = clean(mc.summary(runner.full.combine(held)))
            entry["held_out"] = rows
        full = {s: runner.with_hota(method, chosen[stage]["ALL"], s) for s in runner.seqs}
        ins = {s: clean(mc.summary(r)) for s, r in full.items()}
        ins["COMBINED"] = clean(mc.summary(runner.full.combine(full)))
        entry["in_sample"] = ins
        report["stages"][stage] = entry
        md.append(f"## {stage}\n")
        if "held_out" in entry:
            md.append("Held-out (leave one sequence out):\n\n" + table(entry["held_out"]) + "\n")
        md.append("In-sample (ALL preset):\n\n" + table(ins) + "\n")
        md.append("ALL preset: `" + json.dumps(chosen[stage]["ALL"]) + "`\n")
        log(f"{stage}: held-out {entry.get('held_out', {}).get('COMBINED')} "
            f"in-sample {ins['COMBINED']}")
    report["seconds"] = time.time() - t0
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "tune_mot15.json").write_text(json.dumps(report, indent=2) + "\n")
    (args.out / "tune_mot15.md").write_text("\n".join(md))
    log(f"wrote {args.out / 'tune_mot15.json'} and tune_mot15.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
