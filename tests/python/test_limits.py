"""Limits and guarantees (README "Limits and guarantees"): a time gap ends tracks instead of
poisoning the state, a frame's work is bounded (a crowded frame is refused, a pile-up is
approximated within a budget), Ctrl-C cancels a long step, integer settings out of range are
errors, and a failed sequence in a split is named in a summary."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import cli
from pedtrack_cpp.demo import write_scene
from pedtrack_cpp.synthetic import SceneConfig, make_scene

from test_jipda import brute_force  # the independent enumeration of the joint events

TWO = np.array([[100.0, 100.0, 140.0, 200.0], [600.0, 300.0, 640.0, 400.0]])


# ---- time gaps ---------------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["gnn", "jipda"])
def test_a_timestamp_jump_ends_tracks_and_the_tracker_goes_on(method: str) -> None:
    # The hostile probe's repro: a first frame without time stamp, then UNIX times.
    config = pt.TrackerConfig.image_plane()
    config.set("method", method)
    tracker = pt.Tracker(config)
    tracker.step(TWO, np.ones(2))
    for k in range(1, 6):
        tracker.step(TWO, np.ones(2), timestamp=k / 30)
    old = set(tracker.step(TWO, np.ones(2), timestamp=6 / 30).ids)
    assert len(old) == 2
    unix = 1.7e9
    jumped = tracker.step(TWO, np.ones(2), timestamp=unix)
    assert old <= set(jumped.deaths)  # ended and reported
    assert not old & set(jumped.ids)
    for k in range(1, 31):  # no exception, and no giant track
        result = tracker.step(TWO, np.ones(2), timestamp=unix + k / 30)
        assert np.all(np.abs(result.boxes) < 1000.0)
        assert np.all(np.isfinite(result.velocities))
    assert len(result.ids) == 2
    if method == "jipda":
        assert np.all(np.asarray(result.confirmed) == 1)


def test_a_non_finite_time_step_is_refused_and_changes_nothing() -> None:
    tracker = pt.Tracker(pt.TrackerConfig.image_plane())
    tracker.step(TWO, np.ones(2), timestamp=-1e308)
    with pytest.raises(ValueError, match=r"^the time step since the previous frame must be "
                       r"finite and >= 0, got inf$"):  # fmt: skip
        tracker.step(TWO, np.ones(2), timestamp=1e308)
    assert tracker.frame == 1
    assert tracker.step(TWO, np.ones(2), timestamp=-1e308 + 1e292).frame == 1  # goes on


def test_the_gap_rule_is_a_configuration_field() -> None:
    config = pt.TrackerConfig.image_plane()
    assert config.kinematic.max_position_sigma == 1.0
    config.set("method", "gnn")  # matches whatever the gate's size (JIPDA's existence would fall)
    # 10 s: a 100 px pedestrian's position std is then about 1.3 * 100 * 10^2 / 2 = 6500 px,
    # beyond sqrt(1920 x 1080) = 1440 px: ended by default, kept with the rule disabled.
    for sigma, ended in (("1", True), ("inf", False)):
        config.set("kinematic.max_position_sigma", sigma)
        config.validate()
        tracker = pt.Tracker(config)
        born = set(tracker.step(TWO, np.ones(2), timestamp=0.0).ids)
        deaths = set(np.asarray(tracker.step(TWO, np.ones(2), timestamp=10.0).deaths).tolist())
        assert (born <= deaths) == ended and (born & deaths == set()) == (not ended)
    config.set("kinematic.max_position_sigma", "0")
    with pytest.raises(ValueError, match="kinematic.max_position_sigma must be positive"):
        config.validate()


# ---- a bounded frame ---------------------------------------------------------------------------


def pile_up(rng: np.random.Generator, n: int, x: float = 500.0, y: float = 500.0) -> np.ndarray:
    xy = np.array([x, y]) + rng.normal(0.0, 2.0, (n, 2))
    return np.c_[xy - [20.0, 50.0], xy + [20.0, 50.0]]


def test_a_crowded_frame_is_refused_before_any_work() -> None:
    config = pt.TrackerConfig.image_plane()
    config.jipda.duplicate_test = 0.0  # the pile-up's tracks stay (the rule would end most)
    assert config.detection.max_detections == 2048
    config.set("detection.max_detections", "100")
    tracker = pt.Tracker(config)
    rng = np.random.default_rng(0)
    tracker.step(pile_up(rng, 100), np.ones(100))
    ids = list(tracker.step(pile_up(rng, 100), np.ones(100)).ids)
    with pytest.raises(ValueError, match=r"^the frame has 101 detections at or above "
                       r"detection\.score_threshold, more than detection\.max_detections = 100 "):
        tracker.step(pile_up(rng, 101), np.ones(101))
    assert tracker.frame == 2  # unchanged
    assert list(tracker.step(pile_up(rng, 100), np.ones(100)).ids)[: len(ids)] == ids[: len(ids)]


def test_a_crowded_frame_in_a_file_is_named_by_line(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    split = tmp_path / "split"
    write_scene(make_scene(SceneConfig(frames=5, walkers=2, seed=1)), split, "walk")
    det = split / "walk" / "det" / "det.txt"
    first = len(det.read_text().splitlines()) + 1
    rows = "".join(f"5,-1,{10 + i % 50},{10 + i // 50},30,80,0.9,-1,-1,-1\n" for i in range(2049))
    det.write_text(det.read_text() + rows)
    assert cli.main(["track", str(split / "walk"), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"pedtrack track: error: {det}:")
    assert "frame 5: the frame has" in err and "detection.max_detections = 2048" in err
    assert int(err.split(f"{det}:")[1].split(":")[0]) <= first  # the frame's first line


def test_a_pile_up_frame_returns_valid_probabilities() -> None:
    # 300 detections at one spot, frame after frame: one dense cluster, approximated within the
    # budget (the tracker's own existence probabilities stay probabilities).
    config = pt.TrackerConfig.image_plane()
    config.jipda.duplicate_test = 0.0  # the pile-up's tracks stay (the rule would end most)
    tracker = pt.Tracker(config)
    rng = np.random.default_rng(1)
    for k in range(4):
        result = tracker.step(pile_up(rng, 300), rng.uniform(0.5, 1.0, 300))
        assert np.all((result.existence >= 0.0) & (result.existence <= 1.0))
    assert result.approximated_clusters >= 1
    assert result.cluster_sizes[0] > 100


def test_a_dense_association_has_normalised_rows() -> None:
    rng = np.random.default_rng(2)
    g = rng.uniform(0.2, 5.0, (300, 300)) * 1e-3
    a = pt.jipda_association(g, np.full(300, 0.6), 0.7, 0.99, 4e-6)
    assert a.approximated_clusters == 1
    np.testing.assert_allclose(a.beta.sum(axis=1), 1.0, rtol=0.0, atol=1e-12)
    assert np.all((a.beta >= 0.0) & (a.beta <= 1.0))
    assert np.all((a.existence >= 0.0) & (a.existence <= 1.0))


def test_the_frame_budget_approximates_the_clusters_past_it_in_order() -> None:
    # Three separate clusters of 4 x 4 (all gated) and a lone track; per-cluster exact values
    # from the brute-force enumeration. A budget of the first tree's nodes leaves clusters 1 and
    # 2 to belief propagation; the lone track (no tree) stays exact.
    rng = np.random.default_rng(7)
    g = np.zeros((13, 13))
    for c in range(3):
        g[4 * c:4 * c + 4, 4 * c:4 * c + 4] = rng.uniform(0.2, 3.0, (4, 4))
    g[12, 12] = 1.5
    r = rng.uniform(0.3, 0.9, 13)
    exact = pt.jipda_association(g, r, 0.9, 0.99, 0.7)
    assert exact.approximated_clusters == 0
    # every tree approximated (max_exact_nodes 2 keeps only the lone track's closed form)
    approximated = pt.jipda_association(g, r, 0.9, 0.99, 0.7, max_exact_nodes=2)
    assert approximated.approximated_clusters == 3
    first = pt.jipda_association(g[:4, :4], r[:4], 0.9, 0.99, 0.7).hypothesis_nodes
    cut = pt.jipda_association(g, r, 0.9, 0.99, 0.7, max_frame_nodes=first)
    assert cut.approximated_clusters == 2
    assert cut.hypothesis_nodes == first + 2  # the lone track's closed form counts 2
    for c in range(3):
        rows = slice(4 * c, 4 * c + 4)
        beta, existence, _ = brute_force(g[rows, rows], r[rows], 0.9, 0.99, 0.7)
        np.testing.assert_allclose(exact.existence[rows], existence, rtol=0.0, atol=1e-10)
        if c == 0:
            np.testing.assert_array_equal(cut.beta[rows], exact.beta[rows])
        else:  # approximated: belief propagation's values, which are not the exact ones
            np.testing.assert_array_equal(cut.beta[rows], approximated.beta[rows])
            assert np.abs(cut.existence[rows] - existence).max() > 1e-9
            np.testing.assert_allclose(cut.beta[rows].sum(axis=1), 1.0, rtol=0.0, atol=1e-12)
    np.testing.assert_array_equal(cut.beta[12], exact.beta[12])
    with pytest.raises(ValueError, match=r"^max_frame_nodes must be at least 1, got 0$"):
        pt.jipda_association(g, r, 0.9, 0.99, 0.7, max_frame_nodes=0)


def test_the_frame_budget_is_a_configuration_field_the_tracker_uses() -> None:
    # Pairs of pedestrians 30 px apart, pairs 1000 px apart: clusters of two tracks. With
    # jipda.max_frame_nodes 1 every such cluster is approximated, with the default none is.
    config = pt.TrackerConfig.image_plane()
    assert config.jipda.max_frame_nodes == pt.JipdaConfig().max_frame_nodes
    tight = pt.TrackerConfig.image_plane()
    tight.set("jipda.max_frame_nodes", "1")
    assert tight.jipda.max_frame_nodes == 1
    rng = np.random.default_rng(0)
    default_t, tight_t = pt.Tracker(config), pt.Tracker(tight)
    shared = 0  # clusters of two or more tracks, over all frames
    for k in range(12):
        x = np.repeat(np.arange(5) * 1000.0, 2) + np.tile([0.0, 12.0], 5) + 2.0 * k
        x += rng.normal(0.0, 3.0, 10)
        boxes = np.column_stack([x - 20, np.full(10, 100.0), x + 20, np.full(10, 200.0)])
        a = default_t.step(boxes, np.ones(10), timestamp=k / 25)
        b = tight_t.step(boxes, np.ones(10), timestamp=k / 25)
        assert a.approximated_clusters == 0
        assert b.approximated_clusters == int(np.sum(np.asarray(b.cluster_sizes) >= 2))
        shared += b.approximated_clusters
    assert shared >= 5
    with pytest.raises(ValueError, match=r"max_frame_nodes must be at least 1, got 0"):
        tight.set("jipda.max_frame_nodes", "0")
        pt.Tracker(tight)


def test_a_small_dense_cluster_is_still_exact() -> None:
    # Below the bound the up-front decision keeps the exact tree: equal to the enumeration.
    rng = np.random.default_rng(3)
    g = rng.uniform(0.2, 3.0, (5, 6))
    r = rng.uniform(0.2, 0.9, 5)
    a = pt.jipda_association(g, r, 0.9, 0.99, 0.7)
    assert a.approximated_clusters == 0
    beta, existence, joint = brute_force(g, r, 0.9, 0.99, 0.7)
    np.testing.assert_allclose(a.beta, beta, rtol=0.0, atol=1e-10)
    np.testing.assert_allclose(a.existence, existence, rtol=0.0, atol=1e-10)


_SLOW_STEP = textwrap.dedent("""
    import sys, numpy as np, pedtrack_cpp as pt
    # 136 clusters of 15 tracks x 15 detections, all gated: each is solved exactly with a tree of
    # 245761 nodes, just under jipda.max_exact_nodes (0.1 to 0.3 s each): seconds a frame.
    rng = np.random.default_rng(0)
    spots = [(2000.0 * (k % 16), 2000.0 * (k // 16)) for k in range(136)]
    def frame():
        xy = np.concatenate([np.array(s) + rng.normal(0, 1.0, (15, 2)) for s in spots])
        return np.c_[xy - [20, 50], xy + [20, 50]]
    c = pt.TrackerConfig.image_plane()
    c.surveillance_area = 3.2e4 ** 2
    c.jipda.max_frame_nodes = 2 ** 62  # no frame budget: every cluster's tree is built
    t = pt.Tracker(c)
    t.step(frame(), np.ones(2040))  # births only: fast
    print("ready", flush=True)
    try:
        t.step(frame(), np.ones(2040))  # seconds
    except KeyboardInterrupt:
        unchanged = t.frame == 1  # the full state is compared in tests/cpp/test_limits.cpp
        print("interrupted, tracker unchanged:", unchanged, flush=True)
        raise
    print("finished before the signal", flush=True)
""")


def _interrupted(args: list[str], wait: float) -> tuple[subprocess.Popen, str, str]:
    """Run `python -c ARGS...`, send SIGINT `wait` s after it prints "ready"; (child, out, err).
    The child installs Python's own SIGINT handler first: a child of a shell's background job
    inherits SIGINT ignored, and Python then keeps it ignored (Ctrl-C would do nothing)."""
    code = "import signal; signal.signal(signal.SIGINT, signal.default_int_handler)\n" + args[0]
    child = subprocess.Popen([sys.executable, "-c", code, *args[1:]], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    try:
        assert child.stdout.readline().strip() == "ready"
        time.sleep(wait)  # inside the long call by now
        child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=20)  # a failure bound only, not a timing claim
    finally:
        if child.poll() is None:
            child.kill()
            child.communicate()
    return child, out, err


def test_ctrl_c_cancels_a_long_step() -> None:
    child, out, err = _interrupted([_SLOW_STEP], 1.0)
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err
    assert "interrupted, tracker unchanged: True" in out, out


# ---- integer settings out of range -------------------------------------------------------------


HUGE = "99999999999999999999999"


def test_an_integer_setting_out_of_range_is_an_error() -> None:
    config = pt.TrackerConfig.image_plane()
    with pytest.raises(ValueError, match=rf"^jipda\.max_exact_nodes must be an integer in "
                       rf"\[0, 18446744073709551615\], got '{HUGE}'$"):  # fmt: skip
        config.set("jipda.max_exact_nodes", HUGE)
    assert config.jipda.max_exact_nodes == pt.JipdaConfig().max_exact_nodes  # unchanged
    with pytest.raises(ValueError, match=r"^gnn\.max_misses must be an integer in "):
        config.set("gnn.max_misses", "3000000000")


def test_the_cli_set_names_the_option_and_value(tmp_path: Path,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    split = tmp_path / "split"
    write_scene(make_scene(SceneConfig(frames=5, walkers=2, seed=1)), split, "walk")
    assert cli.main(["track", str(split / "walk"), "--out", str(tmp_path / "out"),
                     "--set", f"jipda.max_exact_nodes={HUGE}"]) == 2  # fmt: skip
    err = capsys.readouterr().err
    assert "jipda.max_exact_nodes must be an integer in" in err and HUGE in err
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def mot_exe() -> Path:
    exe = os.environ.get("PEDTRACK_MOT_EXE")
    if not exe:
        pytest.skip("PEDTRACK_MOT_EXE is not set")
    return Path(exe)


@pytest.mark.parametrize("args", [
    ["--jipda.max-exact-nodes", HUGE],
    ["--gnn.max-misses", "3000000000"],
    ["--jipda.max-exact-nodes", "12abc"],
    ["--kinematic.sigma-q", "1e999"],
])
def test_pedtrack_mot_names_the_option_and_value(mot_exe: Path, args: list[str]) -> None:
    run = subprocess.run([str(mot_exe), *args, "--print-config"], capture_output=True,
                         text=True, check=False)
    assert run.returncode == 2, run.stdout
    line = run.stderr.strip()
    assert len(line.splitlines()) == 1
    assert args[0] in line and args[1] in line, line


# ---- a split with failed sequences -------------------------------------------------------------


def test_a_failed_sequence_is_named_in_a_summary(tmp_path: Path,
                                                 capsys: pytest.CaptureFixture[str]) -> None:
    split = tmp_path / "split"
    for name, seed in (("a-good", 1), ("b-bad", 2), ("c-bad", 3), ("d-good", 4)):
        write_scene(make_scene(SceneConfig(frames=10, walkers=2, seed=seed)), split, name)
    for name in ("b-bad", "c-bad"):
        det = split / name / "det" / "det.txt"
        det.write_text(det.read_text() + "3,-1,1,2,3,nan,0.9,-1,-1,-1\n")
    out = tmp_path / "results"
    out.mkdir()
    (out / "c-bad.txt").write_text("an earlier result\n")
    assert cli.main(["track", str(split), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    err = captured.err.splitlines()
    assert err[0] == ("pedtrack track: error: 2 of 4 sequences failed (the others were tracked "
                      "and written):")  # fmt: skip
    assert err[1].startswith(f"  b-bad: {split / 'b-bad/det/det.txt'}:")
    assert err[1].endswith("; no result file")
    assert err[2].startswith(f"  c-bad: {split / 'c-bad/det/det.txt'}:")
    assert err[2].endswith(f"; an older result file is left at '{out / 'c-bad.txt'}' (not from "
                           "this run)")  # fmt: skip
    assert len(err) == 3
    assert (out / "c-bad.txt").read_text() == "an earlier result\n"  # never deleted
    assert sorted(p.name for p in out.iterdir()) == ["a-good.txt", "c-bad.txt", "d-good.txt"]


# ---- Ctrl-C in a whole-sequence run ------------------------------------------------------------

_SLOW_SEQUENCE = textwrap.dedent("""
    import sys, numpy as np, pedtrack_cpp as pt
    from pathlib import Path
    mode, folder = sys.argv[1], Path(sys.argv[2])
    # 200 frames of one clump of 15 detections (jitter 1 px): once 15 tracks live there, each
    # frame is one all-gated 15 x 15 cluster solved exactly (a tree just under
    # jipda.max_exact_nodes): a tenth of a second or more a frame, tens of seconds in all.
    rng = np.random.default_rng(0)
    rows = []
    for f in range(1, 201):
        for xy in 500.0 + rng.normal(0.0, 1.0, (15, 2)):
            rows.append(f"{f},-1,{xy[0] - 20:.3f},{xy[1] - 50:.3f},40,100,1")
    (folder / "det.txt").write_text("\\n".join(rows) + "\\n")
    (folder / "seqinfo.ini").write_text("[Sequence]\\nname=clump\\nimDir=img1\\nframeRate=30\\n"
                                        "seqLength=200\\nimWidth=1000\\nimHeight=1000\\n"
                                        "imExt=.jpg\\n")
    out = folder / "out.txt"
    out.write_text("an earlier result\\n")
    config = pt.TrackerConfig.image_plane()
    config.jipda.duplicate_test = 0.0  # the clump's tracks stay (the duplicate rule would end most)
    print("ready", flush=True)
    if mode == "file":
        pt.track_sequence_to_file(folder / "det.txt", folder / "seqinfo.ini", config, out)
    else:
        pt.SequenceRunner(folder / "det.txt", folder / "seqinfo.ini", config).run()
    print("finished before the signal", flush=True)
""")


@pytest.mark.parametrize("mode", ["file", "runner"])
def test_ctrl_c_cancels_a_sequence_run_and_keeps_the_earlier_output(mode: str,
                                                                      tmp_path: Path) -> None:
    child, out, err = _interrupted([_SLOW_SEQUENCE, mode, str(tmp_path)], 2.0)
    assert "finished before the signal" not in out
    assert child.returncode != 0 and "KeyboardInterrupt" in err, err
    assert (tmp_path / "out.txt").read_text() == "an earlier result\n"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".out.txt")]  # no temp file
