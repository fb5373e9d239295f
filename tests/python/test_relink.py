"""Re-linking of written ids (ReportConfig.link_*, cpp/include/pedtrack/runtime/relink.hpp): the
engine's ids against benchmarks/loso_relink.py's independent implementation of the rule on MOT15
runs, and that implementation on hand-built frame records, where the link the rule asks for is
worked out by hand."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks"))
import loso_relink as lr  # noqa: E402

FPS = 10.0
H = 100.0  # box height [px]


def rows_of(track: int, frames: range, x0: float, vx: float, misses_from: int | None = None):
    """Rows (frame, id, x1, y1, x2, y2, misses, vx, vy) of a 40 x 100 px box moving at vx px/s;
    from frame misses_from on the track coasts (misses 1, 2, ...)."""
    out = []
    for k, f in enumerate(frames):
        x = x0 + vx * k / FPS
        misses = 0 if misses_from is None or f < misses_from else f - misses_from + 1
        out.append([f, track, x, 200.0, x + 40.0, 200.0 + H, misses, vx, 0.0])
    return out


def record(rows: list[list[float]]) -> dict:
    rows_a = np.array(rows, dtype=float)
    reported = rows_a[rows_a[:, 6] == 0]  # every detected row is written
    result = {"frame": reported[:, 0].astype(int), "ids": reported[:, 1].astype(np.int64),
              "boxes": reported[:, 2:6]}
    return {"rows": rows_a, "result": result, "fps": FPS}


def test_a_new_track_where_the_lost_one_was_carried_takes_its_id() -> None:
    # Track 1: detected on frames 1-10 at 50 px/s, coasts on 11-12, then deleted.
    rows = rows_of(1, range(1, 13), 100.0, 50.0, misses_from=11)
    # Track 2 is born on frame 20, 1 s after track 1's last detection. Track 1 carried forward
    # has its left edge at 100 + 50 * 9 / 10 + 50 * 1.0 = 195 px. Track 2 is born 10 px to the
    # right of that: d = 10 / 100 = 0.1 box heights, inside tau + growth dt = 0.15 + 0.25.
    rows += rows_of(2, range(20, 30), 205.0, 50.0)
    # Track 3 is born on frame 21 far away (d = 5 box heights).
    rows += rows_of(3, range(21, 30), 700.0, 0.0)
    # The final frame, so that track 2 and track 3 are still alive at the end.
    rows += [[30, 9, 0.0, 0.0, 10.0, 10.0, 0, 0.0, 0.0]]
    rec = record(rows)
    ids = lr.relink(rec, max_gap=2.0, tau=0.15)
    by_old = dict(zip(rec["result"]["ids"].tolist(), ids.tolist()))
    assert by_old[2] == 1
    assert by_old[3] == 3
    assert by_old[1] == 1


def test_the_gap_the_distance_and_the_size_each_refuse_a_link() -> None:
    base = rows_of(1, range(1, 13), 100.0, 50.0, misses_from=11)
    end = [[60, 9, 0.0, 0.0, 10.0, 10.0, 0, 0.0, 0.0]]
    # Born 3 s after the last detection (frame 40): refused with max_gap 2 s, linked with 4 s
    # (carried left edge 100 + 45 + 150 = 295; born at 300, d = 0.05).
    late = base + rows_of(2, range(40, 50), 300.0, 50.0) + end
    assert lr.relink(record(late), max_gap=2.0, tau=0.15).tolist().count(1) == 10
    assert lr.relink(record(late), max_gap=4.0, tau=0.15).tolist().count(1) == 20
    # Born 1 s later, 60 px off: d = 0.6 > 0.15 + 0.25 = 0.4 (refused).
    far = base + rows_of(2, range(20, 30), 255.0, 50.0) + end
    assert 2 in lr.relink(record(far), max_gap=2.0, tau=0.15).tolist()
    # Born at the right place with a box twice as tall: refused by the size factor.
    tall = base + [[r[0], 2, r[2], r[3] - H, r[4], r[5], r[6], r[7], r[8]]
                   for r in rows_of(2, range(20, 30), 195.0, 50.0)] + end
    assert 2 in lr.relink(record(tall), max_gap=2.0, tau=0.15).tolist()


def test_a_lost_track_is_taken_once_and_only_after_it_is_gone() -> None:
    base = rows_of(1, range(1, 13), 100.0, 50.0, misses_from=11)
    end = [[60, 9, 0.0, 0.0, 10.0, 10.0, 0, 0.0, 0.0]]
    # Two new tracks at the carried place: the first one reported takes id 1, the other keeps its own.
    two = base + rows_of(2, range(20, 30), 195.0, 50.0) + rows_of(3, range(21, 30), 197.0, 50.0)
    ids = lr.relink(record(two + end), max_gap=2.0, tau=0.15).tolist()
    assert ids.count(1) == 20 and ids.count(3) == 9
    # A track born while track 1 is still alive (frame 12) is never linked to it.
    early = base + rows_of(2, range(12, 30), 195.0, 50.0)
    assert 2 in lr.relink(record(early + end), max_gap=2.0, tau=0.15).tolist()


@pytest.mark.parametrize("seq", ["TUD-Campus", "PETS09-S2L1", "ADL-Rundle-6", "ETH-Bahnhof"])
def test_the_engine_links_as_the_independent_implementation(data, seq):
    """The default's written ids (re-linking on) equal the script's rule applied to the same run
    with re-linking off; the rows themselves are the same."""
    split = data / "MOT15" / "train"
    det, seqinfo = split / seq / "det" / "frcnn.txt", split / seq / "seqinfo.ini"
    config = pt.TrackerConfig.image_plane()
    assert config.report.link_gap > 0.0, "the default links"
    linked = pt.track_sequence(det, seqinfo, config)
    rec = lr.record(det, seqinfo)  # re-linking off
    expected = lr.relink(rec, config.report.link_gap, config.report.link_distance)
    np.testing.assert_array_equal(linked["frame"], rec["result"]["frame"])
    np.testing.assert_array_equal(linked["boxes"], rec["result"]["boxes"])
    assert (expected != rec["result"]["ids"]).any(), "the rule links something on this sequence"
    np.testing.assert_array_equal(linked["ids"], expected)

