"""Trackers and Python threads: one Tracker shared by threads (its lock serialises the calls, so
the results are those of some serial order), one Tracker per thread (the same results as a serial
run), and MultiTracker (N streams stepped on C++ threads) against N separate Trackers.

The serial references are plain loops over separate Trackers fed the same frames; the shared-
tracker test recovers the order the lock chose from each result's frame counter and replays it."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import pedtrack_cpp as pt
from pedtrack_cpp.synthetic import SceneConfig, make_scene

METHODS = [pt.Method.jipda, pt.Method.gnn]


def scene_frames(seed: int, frames: int = 60,
                 walkers: int = 12) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per-frame (boxes x1, y1, x2, y2; scores) of a synthetic scene."""
    det = make_scene(SceneConfig(frames=frames, walkers=walkers, seed=seed)).detections
    out = []
    for k in range(1, frames + 1):
        d = det[det[:, 0] == k]
        boxes = np.column_stack([d[:, 2], d[:, 3], d[:, 2] + d[:, 4], d[:, 3] + d[:, 5]])
        out.append((np.ascontiguousarray(boxes.reshape(-1, 4)), np.ascontiguousarray(d[:, 6])))
    return out


def config(method) -> pt.TrackerConfig:
    c = pt.TrackerConfig()
    c.method = method
    return c


def as_tuple(r: pt.FrameResult) -> tuple:
    """Every field of a FrameResult, arrays as bytes (NaN existence compares equal as bytes)."""
    return (r.frame, r.timestamp, r.ids.tobytes(), r.boxes.tobytes(), r.velocities.tobytes(),
            r.existence.tobytes(), r.hits.tobytes(), r.misses.tobytes(), r.confirmed.tobytes(),
            r.detection.tobytes(), r.births.tobytes(), r.deaths.tobytes(),
            r.cluster_sizes.tobytes(), r.approximated_clusters, r.hypothesis_nodes,
            r.used_detections)


def serial(method, frames) -> list[tuple]:
    t = pt.Tracker(config(method))
    return [as_tuple(t.step(b, s)) for b, s in frames]


@pytest.mark.parametrize("method", METHODS)
def test_shared_tracker_two_threads_equal_a_serial_order(method):
    # Two threads step one Tracker with frames from two different scenes, interleaved however the
    # scheduler likes. Before the lock this crashed (SIGSEGV/SIGABRT) or gave NaN. Now each call
    # holds the tracker alone: result.frame says where it fell in the serial order, and replaying
    # the inputs in that order on a fresh tracker must give the same results, field by field.
    # Crowded frames (150 walkers) keep each step long enough for the two threads to overlap.
    scenes = [scene_frames(1, frames=60, walkers=150), scene_frames(2, frames=60, walkers=150)]
    tracker = pt.Tracker(config(method))
    raw: list[list] = [[], []]
    start = threading.Barrier(2)

    def hammer(i: int) -> None:
        start.wait()
        for k, (b, s) in enumerate(scenes[i]):
            raw[i].append(((i, k), tracker.step(b, s)))
            tracker.num_tracks  # noqa: B018 (reads race the steps too)

    threads = [threading.Thread(target=hammer, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    got = [[(key, as_tuple(r)) for key, r in calls] for calls in raw]
    calls = sorted(got[0] + got[1], key=lambda c: c[1][0])  # by the frame counter
    assert [c[1][0] for c in calls] == list(range(120))  # every call got its own slot
    replay = pt.Tracker(config(method))
    for (i, k), result in calls:
        b, s = scenes[i][k]
        assert as_tuple(replay.step(b, s)) == result, f"call {i}:{k}"
    assert tracker.frame == 120


@pytest.mark.parametrize("method", METHODS)
def test_four_threads_on_four_trackers_equal_serial(method):
    scenes = [scene_frames(10 + i) for i in range(4)]
    expected = [serial(method, f) for f in scenes]
    got: list[list[tuple]] = [[] for _ in scenes]
    start = threading.Barrier(4)

    def run(i: int) -> None:
        t = pt.Tracker(config(method))
        start.wait()
        got[i] = [as_tuple(t.step(b, s)) for b, s in scenes[i]]

    threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert got == expected


@pytest.mark.parametrize("threads", [1, 3])
def test_multitracker_equals_separate_trackers(threads):
    # Mixed methods and one stream with embeddings and timestamps: each stream's results must be
    # exactly those of its own Tracker stepped alone.
    methods = [pt.Method.jipda, pt.Method.gnn, pt.Method.jipda, pt.Method.gnn, pt.Method.jipda]
    scenes = [scene_frames(20 + i, frames=50) for i in range(len(methods))]
    rng = np.random.default_rng(0)
    emb = [rng.normal(size=(len(s), 8)) for _, s in scenes[0]]
    multi = pt.MultiTracker([config(m) for m in methods], threads=threads)
    assert len(multi) == len(methods)
    assert multi.threads == threads
    separate = [pt.Tracker(config(m)) for m in methods]
    for k in range(50):
        boxes = [scenes[i][k][0] for i in range(len(methods))]
        scores = [scenes[i][k][1] for i in range(len(methods))]
        embeddings = [emb[k]] + [None] * (len(methods) - 1)
        timestamps = [k * 0.04, None, None, k * 0.1, None]
        results = multi.step(boxes, scores, embeddings=embeddings, timestamps=timestamps)
        for i, t in enumerate(separate):
            kw = {"embeddings": embeddings[i], "timestamp": timestamps[i]}
            assert as_tuple(results[i]) == as_tuple(t.step(boxes[i], scores[i], **kw)), (i, k)
    assert multi.frames == [50] * len(methods)
    assert multi.num_tracks == [t.num_tracks for t in separate]


def test_multitracker_rejects_bad_frames_naming_the_stream_and_changes_nothing():
    multi = pt.MultiTracker([config(pt.Method.jipda), config(pt.Method.gnn)])
    good = np.array([[0.0, 0.0, 10.0, 30.0]])
    multi.step([good, good], [np.ones(1), np.ones(1)])
    bad = np.array([[0.0, 0.0, np.nan, 30.0]])
    with pytest.raises(ValueError, match=r"stream 1: boxes\[0\] must be finite"):
        multi.step([good, bad], [np.ones(1), np.ones(1)])
    with pytest.raises(ValueError, match=r"one entry per stream \(2\), got 1 and 1"):
        multi.step([good], [np.ones(1)])
    with pytest.raises(ValueError, match=r"stream 0: scores must have shape"):
        multi.step([good, good], [np.ones((1, 1)), np.ones(1)])
    with pytest.raises(ValueError, match=r"stream 1: boxes must be a float64 array, got str"):
        multi.step([good, "box"], [np.ones(1), np.ones(1)])
    with pytest.raises(ValueError, match=r"stream 0: timestamp must be a number or None"):
        multi.step([good, good], [np.ones(1), np.ones(1)], timestamps=["now", None])
    with pytest.raises(ValueError, match=r"stream 1: position_covariances must have shape "
                                         r"\(N, 2, 2\)"):
        multi.step([good, good], [np.ones(1), np.ones(1)], positions=[None, np.ones((1, 2))],
                   position_covariances=[None, np.ones((1, 4))])
    with pytest.raises(ValueError, match=r"position_covariances must have one entry per stream"):
        multi.step([good, good], [np.ones(1), np.ones(1)], position_covariances=[None])
    assert multi.frames == [1, 1]  # the rejected calls stepped no stream
    with pytest.raises(ValueError, match=r"configs\[1\]: "):
        bad_config = config(pt.Method.jipda)
        bad_config.jipda.p_detect = 1.5
        pt.MultiTracker([config(pt.Method.jipda), bad_config])
    with pytest.raises(ValueError, match="at least one stream"):
        pt.MultiTracker([])


def test_shared_sequence_runner_gives_the_whole_sequence_run(data):
    # Two threads step one SequenceRunner (each step takes the next frame, whoever calls it) and a
    # third reads its results meanwhile: the lock makes the final rows those of track_sequence.
    seq = data / "MOT15" / "train" / "PETS09-S2L1"
    det, info = seq / "det" / "frcnn.txt", seq / "seqinfo.ini"
    config = pt.TrackerConfig.image_plane()
    whole = pt.track_sequence(det, info, config)
    runner = pt.SequenceRunner(det, info, config)
    stop = threading.Event()
    errors: list[BaseException] = []

    def stepper() -> None:
        try:
            while True:
                runner.step()
        except ValueError as e:
            if "has been stepped already" not in str(e):
                errors.append(e)

    def reader() -> None:
        while not stop.is_set():
            runner.results()
            runner.frames_done  # noqa: B018

    threads = [threading.Thread(target=stepper) for _ in range(2)]
    watcher = threading.Thread(target=reader)
    watcher.start()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    stop.set()
    watcher.join()
    assert not errors
    got = runner.results()
    for key in ("frame", "ids", "boxes", "scores"):
        np.testing.assert_array_equal(got[key], whole[key])
    assert got["stats"] == whole["stats"]
