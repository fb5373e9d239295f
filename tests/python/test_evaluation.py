"""pedtrack_cpp.evaluation: TrackEval on MOTChallenge folders.

Oracles: hand-made sequences whose metrics follow from the definitions (a perfect tracker, an
empty one, a tracker box on a distractor), TrackEval's own output files shipped with the data
(reference/MOT15-CEM/trackeval_*), and the MATLAB devkit's published numbers.
"""

from __future__ import annotations

import csv
import json
import warnings
from pathlib import Path

import pytest

from pedtrack_cpp.evaluation import COMBINED, METRIC_NAMES, evaluate, format_table, write_report

SEQINFO = (
    "[Sequence]\nname={name}\nimDir=img1\nframeRate=10\nseqLength={length}\nimWidth=640\n"
    "imHeight=480\nimExt=.jpg\n"
)


def make_sequence(split: Path, name: str, gt_rows: list[str], length: int) -> None:
    (split / name / "gt").mkdir(parents=True)
    (split / name / "seqinfo.ini").write_text(SEQINFO.format(name=name, length=length))
    (split / name / "gt" / "gt.txt").write_text("".join(r + "\n" for r in gt_rows))


def two_walkers(frames: int) -> list[str]:
    """MOT15 gt: two people walking right, one box each per frame."""
    rows = []
    for f in range(1, frames + 1):
        rows.append(f"{f},1,{10 + 5 * f},100,40,80,1,-1,-1,-1")
        rows.append(f"{f},2,{300 + 5 * f},120,40,80,1,-1,-1,-1")
    return rows


@pytest.fixture
def toy(tmp_path: Path) -> tuple[Path, Path]:
    split, results = tmp_path / "gt", tmp_path / "results"
    make_sequence(split, "Walk", two_walkers(10), 10)
    results.mkdir()
    return split, results


def test_a_perfect_tracker_scores_100(toy: tuple[Path, Path]) -> None:
    split, results = toy
    rows = [r.rsplit(",", 4)[0] + ",1,-1,-1,-1" for r in two_walkers(10)]
    (results / "Walk.txt").write_text("\n".join(rows) + "\n")
    report = evaluate(split, results)
    assert list(report) == ["Walk", COMBINED]
    m = report[COMBINED]
    assert list(m)[: len(METRIC_NAMES)] == list(METRIC_NAMES)
    for name in ("HOTA", "DetA", "AssA", "MOTA", "MOTP", "IDF1", "IDP", "IDR", "Rcll", "Prcn"):
        assert m[name] == pytest.approx(100.0), name
    assert (m["FP"], m["FN"], m["IDSW"], m["MT"], m["ML"], m["Frag"]) == (0, 0, 0, 2, 0, 0)
    assert (m["GT_Dets"], m["Dets"], m["GT_IDs"], m["IDs"]) == (20, 20, 2, 2)
    assert isinstance(m["FP"], int) and isinstance(m["MOTA"], float)


def test_an_empty_tracker_misses_everything(toy: tuple[Path, Path]) -> None:
    split, results = toy
    (results / "Walk.txt").write_text("")
    m = evaluate(split, results)[COMBINED]
    assert (m["FN"], m["FP"], m["ML"]) == (20, 0, 2)
    assert m["MOTA"] == pytest.approx(0.0) and m["HOTA"] == pytest.approx(0.0)


def test_swapped_identities_count_one_switch_each(toy: tuple[Path, Path]) -> None:
    split, results = toy
    # Tracker ids 1 and 2 follow the walkers until frame 5, then swap: MOTA = 1 - 2/20.
    rows = []
    for r in two_walkers(10):
        f, i, rest = r.split(",", 2)
        tid = int(i) if int(f) <= 5 else 3 - int(i)
        rows.append(f"{f},{tid},{rest.rsplit(',', 4)[0]},1,-1,-1,-1")
    (results / "Walk.txt").write_text("\n".join(rows) + "\n")
    m = evaluate(split, results, metrics=["CLEAR"])[COMBINED]
    assert m["IDSW"] == 2
    assert m["MOTA"] == pytest.approx(90.0)
    assert "HOTA" not in m and "IDF1" not in m


def test_mot17_layout_drops_tracker_boxes_on_distractors(tmp_path: Path) -> None:
    split, results = tmp_path / "gt", tmp_path / "results"
    # Class 1 pedestrian and class 7 static person (a distractor) in each of 3 frames.
    gt = []
    for f in range(1, 4):
        gt.append(f"{f},1,100,100,40,80,1,1,1")
        gt.append(f"{f},2,300,100,40,80,0,7,1")
    make_sequence(split, "Crowd", gt, 3)
    results.mkdir()
    (results / "Crowd.txt").write_text(
        "".join(
            f"{f},1,100,100,40,80,1,-1,-1,-1\n{f},2,300,100,40,80,1,-1,-1,-1\n" for f in range(1, 4)
        )
    )
    m = evaluate(split, results)[COMBINED]  # benchmark detected as MOT17
    assert (m["FP"], m["FN"], m["GT_Dets"]) == (0, 0, 3)
    m15 = evaluate(split, results, benchmark="MOT15")[COMBINED]  # no distractor removal
    assert m15["FP"] == 3


def test_malformed_or_missing_inputs(toy: tuple[Path, Path]) -> None:
    split, results = toy
    bad = results / "Walk.txt"
    bad.write_text("1,1,10,100,40,80,1,-1,-1,-1\n2,1,10,100,-40,80,1,-1,-1,-1\n")
    with pytest.raises(ValueError) as info:
        evaluate(split, results)
    assert str(info.value) == f"{bad}:2: field 5 (width) must be a finite number >= 0, got '-40'"
    bad.write_text("11,1,10,100,40,80,1,-1,-1,-1\n")
    late = r"field 1 \(frame\) must be an integer in \[1, 10\], got '11'"
    with pytest.raises(ValueError, match=late):
        evaluate(split, results)
    bad.unlink()
    with pytest.raises(FileNotFoundError, match="no results for sequence 'Walk'"):
        evaluate(split, results)
    with pytest.raises(FileNotFoundError, match="sequence 'Nope'"):
        evaluate(split, results, sequences=["Nope"])
    with pytest.raises(NotADirectoryError):
        evaluate(split / "missing", results)
    with pytest.raises(ValueError, match="metrics must be a non-empty subset"):
        evaluate(split, results, metrics=["MOTA"])
    with pytest.raises(ValueError, match="benchmark must be one of"):
        evaluate(split, results, benchmark="KITTI")
    with pytest.raises(ValueError, match="sequences must be unique"):
        evaluate(split, results, sequences=["Walk", "Walk"])


def test_evaluation_leaves_warning_filters_and_stdout_alone(
    toy: tuple[Path, Path], capsys: pytest.CaptureFixture[str]
) -> None:
    split, results = toy
    (results / "Walk.txt").write_text("1,1,10,100,40,80,1,-1,-1,-1\n")
    before = list(warnings.filters)
    evaluate(split, results)
    assert list(warnings.filters) == before
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


def test_write_report_csv_and_json(tmp_path: Path) -> None:
    report = {"A": {"MOTA": 12.5, "FP": 3}, COMBINED: {"MOTA": 1.0 / 3.0, "FP": 4}}
    csv_path, json_path = write_report(report, tmp_path / "out")
    assert json.loads(json_path.read_text()) == report
    with csv_path.open() as f:
        rows = list(csv.reader(f))
    assert rows == [
        ["sequence", "MOTA", "FP"], ["A", "12.5", "3"], [COMBINED, repr(1.0 / 3.0), "4"]
    ]
    table = format_table(report).splitlines()
    assert table[0].split() == ["Sequence", "MOTA", "FP"]
    assert table[2].split() == [COMBINED, "0.333", "4"]


# ---- the devkit's CEM example on MOT15 train ----------------------------------------------------


def reference_summary(cem: Path) -> dict[str, float]:
    text = (cem / "trackeval_pedestrian_summary.txt").read_text()
    names, values = text.split("\n")[:2]
    return dict(zip(names.split(), map(float, values.split())))


def reference_detailed(cem: Path) -> dict[str, dict[str, float]]:
    with (cem / "trackeval_pedestrian_detailed.csv").open() as f:
        rows = list(csv.DictReader(f))
    return {r["seq"]: {k: float(v) for k, v in r.items() if k != "seq"} for r in rows}


@pytest.fixture(scope="module")
def cem(data: Path) -> Path:
    """The devkit's CEM example: results, TrackEval's output files."""
    return data / "reference/MOT15-CEM"


@pytest.fixture(scope="module")
def cem_report(
    data: Path, cem: Path, tmp_path_factory: pytest.TempPathFactory
) -> tuple[dict, Path]:
    out = tmp_path_factory.mktemp("cem")
    report = evaluate(
        data / "MOT15/train",
        cem / "results",
        out_dir=out,
    )
    return report, out


@pytest.mark.data
@pytest.mark.slow
def test_cem_all_sequences_match_trackeval_reference(
    cem: Path, cem_report: tuple[dict, Path]
) -> None:
    report, _ = cem_report
    assert len(report) == 12
    ref = reference_summary(cem)
    m = report[COMBINED]
    for name, key in [("HOTA", "HOTA"), ("DetA", "DetA"), ("AssA", "AssA"), ("MOTA", "MOTA"),
                      ("MOTP", "MOTP"), ("IDF1", "IDF1"), ("IDP", "IDP"), ("IDR", "IDR"),
                      ("Rcll", "CLR_Re"), ("Prcn", "CLR_Pr")]:  # fmt: skip
        assert m[name] == pytest.approx(ref[key], abs=0.01), name
    for name, key in [("IDSW", "IDSW"), ("FP", "CLR_FP"), ("FN", "CLR_FN"), ("MT", "MT"),
                      ("ML", "ML"), ("Frag", "Frag"), ("GT_Dets", "GT_Dets")]:  # fmt: skip
        assert m[name] == ref[key], name
    # Per sequence, against TrackEval's detailed file (fractions there, percentages here).
    for seq, row in reference_detailed(cem).items():
        ours = report[seq]
        assert ours["HOTA"] == pytest.approx(100 * row["HOTA___AUC"], abs=1e-9), seq
        assert ours["MOTA"] == pytest.approx(100 * row["MOTA"], abs=1e-9), seq
        assert ours["IDF1"] == pytest.approx(100 * row["IDF1"], abs=1e-9), seq
        counts = (ours["IDSW"], ours["FP"], ours["FN"])
        assert counts == (row["IDSW"], row["CLR_FP"], row["CLR_FN"]), seq


@pytest.mark.data
@pytest.mark.slow
def test_cem_all_sequences_against_the_matlab_devkit(cem_report: tuple[dict, Path]) -> None:
    # The devkit's numbers (data README): IDF1 41.2, MOTA 26.849, FP 7129, FN 21842, IDs 220,
    # Rcll 45.265, Prcn 71.701. TrackEval counts 222 identity switches, hence MOTA 26.844: the
    # devkit's MOTA follows from the same FP and FN with its 220 switches.
    m = cem_report[0][COMBINED]
    assert (m["FP"], m["FN"]) == (7129, 21842)
    assert m["MOTA"] == pytest.approx(26.849, abs=0.01)
    assert m["IDF1"] == pytest.approx(41.2, abs=0.05)
    assert m["Rcll"] == pytest.approx(45.265, abs=0.001)
    assert m["Prcn"] == pytest.approx(71.701, abs=0.001)
    assert m["IDSW"] - 220 == 2
    devkit_mota = 100 * (1 - (m["FN"] + m["FP"] + 220) / m["GT_Dets"])
    assert devkit_mota == pytest.approx(26.849, abs=0.0005)
    assert m["MOTA"] == pytest.approx(devkit_mota - 100 * 2 / m["GT_Dets"], abs=1e-9)
    # TUD-Campus MOTA 52.6, IDF1 55.8; TUD-Stadtmitte MOTA 56.4, IDF1 64.5.
    assert cem_report[0]["TUD-Campus"]["MOTA"] == pytest.approx(52.6, abs=0.05)
    assert cem_report[0]["TUD-Campus"]["IDF1"] == pytest.approx(55.8, abs=0.05)
    assert cem_report[0]["TUD-Stadtmitte"]["MOTA"] == pytest.approx(56.4, abs=0.05)
    assert cem_report[0]["TUD-Stadtmitte"]["IDF1"] == pytest.approx(64.5, abs=0.05)


@pytest.mark.data
@pytest.mark.slow
def test_cem_report_files(cem_report: tuple[dict, Path]) -> None:
    report, out = cem_report
    assert json.loads((out / "metrics.json").read_text()) == report
    with (out / "metrics.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert [r["sequence"] for r in rows] == list(report)
    assert float(rows[-1]["HOTA"]) == report[COMBINED]["HOTA"]


@pytest.mark.data
def test_cem_tud_pair_matches_trackeval(data: Path, cem: Path) -> None:
    # TrackEval on TUD-Campus + TUD-Stadtmitte only (data README).
    m = evaluate(
        data / "MOT15/train",
        cem / "results",
        sequences=["TUD-Stadtmitte", "TUD-Campus"],
    )
    assert list(m) == ["TUD-Campus", "TUD-Stadtmitte", COMBINED]
    c = m[COMBINED]
    assert c["HOTA"] == pytest.approx(39.996, abs=0.01)
    assert c["IDF1"] == pytest.approx(62.43, abs=0.01)
    assert c["MOTA"] == pytest.approx(55.512, abs=0.01)
    assert c["IDSW"] == 14
