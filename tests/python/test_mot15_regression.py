"""Regression guard: tracking quality of the tuned image-plane presets on real MOT15 data.

TUD-Campus with the public ACF detections (det/det.txt), TrackerConfig.mot15_acf(), run by
track_sequence and scored by pedtrack_cpp.evaluation.evaluate (TrackEval). The floors are the
numbers benchmarks/mot15.py measured for the committed presets (benchmarks/results/mot15.md)
minus a 1-point margin: a change that makes the trackers worse on real data fails here.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import pedtrack_cpp as pt
from pedtrack_cpp.evaluation import evaluate

pytestmark = pytest.mark.data
SEQ = "TUD-Campus"
MARGIN = 1.0
#: Measured by benchmarks/mot15.py (pedtrack-jipda / pedtrack-gnn, det, TUD-Campus).
MEASURED = {
    "jipda": {"MOTA": 42.3, "IDF1": 52.9},
    "gnn": {"MOTA": 44.8, "IDF1": 47.7},
}


@pytest.mark.parametrize("method", ["jipda", "gnn"])
def test_tud_campus_acf_scores_at_least_the_measured_numbers(method, data: Path, tmp_path):
    split = data / "MOT15" / "train"
    config = pt.TrackerConfig.mot15_acf()
    config.method = pt.Method.__members__[method]
    r = pt.track_sequence(split / SEQ / "det" / "det.txt", split / SEQ / "seqinfo.ini", config)
    pt.write_results(tmp_path / f"{SEQ}.txt", r["frame"], r["ids"], r["boxes"], r["scores"])
    got = evaluate(split, tmp_path, [SEQ], metrics=("CLEAR", "Identity"))[SEQ]
    for metric, measured in MEASURED[method].items():
        assert got[metric] >= measured - MARGIN, f"{method} {metric} {got[metric]:.2f}"
