"""The single default configuration against the peers on both MOT15 detection sets.

One configuration for every detector: ``TrackerConfig.image_plane()`` (what ``pedtrack track``
and ``pedtrack-mot`` use with no flags): every detection kept, the score's rank as evidence, P_D,
clutter and birth rates learned from the stream. It runs unchanged on

* ``frcnn``: det/frcnn.txt, all 11 MOT15 train sequences (Faster R-CNN, probabilities >= 0.5);
* ``det``: det/det.txt, the 8 sequences that have it (ACF, scores about -1 .. 140);

against the ``trackers`` package's SORT, ByteTrack and OC-SORT at their defaults (fed every
detection, as a user would), and, for context, the kinematic GNN of the same default and the
presets tuned in-sample on each detection set (``mot15-frcnn``, ``mot15-acf``).

What is held out. The default's kinematic values (noise, anchor, size, existence thresholds) were
tuned on frcnn (benchmarks/tune_mot15.py, leave-one-sequence-out numbers in
results/tune_mot15.md); its two other chosen values (jipda.p_gate, report.max_misses) were
chosen on frcnn and the synthetic demo. Nothing was chosen on ACF: the ``det`` table is the
leave-one-detector-out result. The tuned presets' rows are in-sample.

Usage: PYTHONPATH=python PEDTRACK_DATA=/path/to/shared/data python benchmarks/default_vs_peers.py
Writes results/default_vs_peers.md and .json (``--out``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any, Callable

sys.path.insert(0, str(Path(__file__).resolve().parent))
import mot15  # noqa: E402
import mot15_common as mc  # noqa: E402

import pedtrack_cpp as pt  # noqa: E402
from pedtrack_cpp.evaluation import COMBINED, evaluate  # noqa: E402

HELD_OUT = {"frcnn": "kinematics tuned on frcnn (in-sample)", "det": "held out (nothing chosen on ACF)"}


def pedtrack_runners(detector: str) -> dict[str, tuple[Callable[[dict], Any], str]]:
    default = pt.TrackerConfig.image_plane()
    gnn = pt.TrackerConfig.image_plane()
    gnn.method = pt.Method.gnn
    tuned_name = "mot15-acf" if detector == "det" else "mot15-frcnn"
    tuned = pt.preset_config(tuned_name)
    return {
        "pedtrack default (JIPDA)": (lambda d, c=default: mot15.run_pedtrack_cpp(d, c),
                                     HELD_OUT[detector]),
        "pedtrack default, method gnn": (lambda d, c=gnn: mot15.run_pedtrack_cpp(d, c),
                                         HELD_OUT[detector]),
        f"pedtrack --preset {tuned_name}": (lambda d, c=tuned: mot15.run_pedtrack_cpp(d, c),
                                            "in-sample (tuned on these sequences)"),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--detectors", nargs="+", default=list(mc.DETECTORS), choices=mc.DETECTORS)
    ap.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results")
    args = ap.parse_args(argv)
    command = "PYTHONPATH=python PEDTRACK_DATA=... python benchmarks/default_vs_peers.py " + \
        shlex.join(argv if argv is not None else sys.argv[1:])
    print(command, flush=True)
    warnings.filterwarnings("ignore")  # the peers' deprecation notices
    import trackers

    split = mc.data_root()
    result: dict[str, Any] = {"command": command, "detectors": {}}
    md = ["# One default on every detector: MOT15 train against the peers\n",
          f"Command: `{command}`\n",
          "TrackEval (MOT15 rules) via `pedtrack_cpp.evaluation.evaluate`. The default is "
          "`TrackerConfig.image_plane()` with no flag; peers at their defaults on every "
          "detection. See the module docstring for what is held out.\n"]
    for detector in args.detectors:
        seqs = mc.sequences(split, detector)
        datas = [mot15.load_sequence(split, s, detector) for s in seqs]
        runners = pedtrack_runners(detector)
        for name, cls in (("SORT", trackers.SORTTracker),
                          ("ByteTrack", trackers.ByteTrackTracker),
                          ("OC-SORT", trackers.OCSORTTracker)):
            runners[f"{name} (defaults)"] = (mot15.peer_runner(cls, None), "peer")
        combined: dict[str, dict[str, Any]] = {}
        for name, (run, label) in runners.items():
            with tempfile.TemporaryDirectory(prefix="pedtrack-default-") as tmp:
                for d in datas:
                    f, i, b, s = run(d)
                    pt.write_results(Path(tmp) / f"{d['seq']}.txt", f, i, b, s)
                c = evaluate(split, tmp, seqs)[COMBINED]
            combined[name] = {**{m: c[m] for m in mc.HEADLINE}, "evaluation": label}
            print(f"{detector:5s} {name:32s} HOTA {c['HOTA']:5.1f} MOTA {c['MOTA']:5.1f} "
                  f"IDF1 {c['IDF1']:5.1f}  ({label})", flush=True)
        peers = [n for n, r in runners.items() if r[1] == "peer"]
        best = {m: max(combined[n][m] for n in peers) for m in ("HOTA", "MOTA", "IDF1")}
        ours = combined["pedtrack default (JIPDA)"]
        margin = {m: ours[m] - best[m] for m in best}
        print(f"{detector:5s} default - best peer: " +
              ", ".join(f"{m} {v:+.1f}" for m, v in margin.items()), flush=True)
        keys = (*mc.HEADLINE, "evaluation")
        md += [f"## {detector}: {len(seqs)} sequences\n",
               mot15.md_table(combined, keys, "tracker") + "\n",
               "Default minus the best peer: " +
               ", ".join(f"{m} {v:+.1f}" for m, v in margin.items()) + "\n"]
        result["detectors"][detector] = {"sequences": seqs, "combined": combined,
                                         "best_peer": best, "margin": margin}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "default_vs_peers.json").write_text(json.dumps(result, indent=2) + "\n")
    (args.out / "default_vs_peers.md").write_text("\n".join(md))
    print(f"\nwrote {args.out / 'default_vs_peers.md'} and {args.out / 'default_vs_peers.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
