"""Drop-in trackers for detection pipelines: supervision and BoxMOT-style arrays.

Both wrap :class:`pedtrack_cpp.Tracker` with the configuration ``pedtrack track`` uses (the
first preset, ``image``, unless a :class:`~pedtrack_cpp.TrackerConfig` is given; the
surveillance area from the image size and the frame interval from the frame rate, as
``config_for_sequence`` sets them from a seqinfo.ini) and report the tracks ``pedtrack track``
writes (``IdLinker.keep``: ``report.only_confirmed``, ``report.max_misses``,
``report.min_existence``; under the ids it writes, ``IdLinker.ids``) **that a detection updated in
this frame**: each output row belongs to
one input detection, as in the trackers they replace. A track that coasts through a frame (at
most ``report.max_misses`` misses, 2 in the ``image`` preset) is in ``pedtrack track``'s file
but not here, since no detection row stands for it.

* :class:`SupervisionTracker` replaces ``supervision``'s ``sv.ByteTrack``:
  ``update_with_detections(detections) -> sv.Detections``, the input rows of the reported tracks
  with ``tracker_id`` set (their class ids, confidences, masks and ``data`` carried by
  ``sv.Detections`` indexing, plus ``data["existence"]``, the JIPDA existence probability). By
  default a row per track with the track's filtered box as ``xyxy`` (JIPDA may name one
  detection as the most likely of two tracks: that detection's row then comes twice, once per
  track); ``boxes="detection"`` keeps the detection's box and returns each detection at most
  once (for the track that more likely exists), as ``sv.ByteTrack`` does.
* :class:`ArrayTracker` follows BoxMOT's array convention: ``update(dets, img=None)`` with
  ``dets`` (N, 6) ``x1, y1, x2, y2, conf, cls`` returns (M, 8) ``x1, y1, x2, y2, id, conf, cls,
  det_ind`` (the tracker's box, the detection's confidence and class, the input row).

Classes: by default one tracker for every class (class-agnostic association, as ``sv.ByteTrack``
and BoxMOT's default), and each output row carries the class of the detection that updated its
track this frame. With ``per_class=True`` each class has its own tracker, started at the first
frame with that class (a detection is only ever associated with tracks of its class; each
tracker has the whole surveillance area), and ids are unique across classes: they are numbered
in the order tracks are first reported. Class ids must be integers.

Time: frame k (0-based, counted from construction or ``reset()``) has time stamp
k / frame_rate unless ``timestamp`` is passed (seconds, non-decreasing), so dropped frames can
be stepped over with their real time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ._core import (
    IdLinker,
    Tracker,
    TrackerConfig,
    config_keys,
    preset_config,
    preset_names,
)

__all__ = ["ArrayTracker", "SupervisionTracker", "tracking_config"]


def tracking_config(frame_rate: float = 30.0, image_size: Sequence[int] | None = None,
                    config: TrackerConfig | None = None) -> TrackerConfig:
    """A copy of ``config`` (default: the ``image`` preset, ``pedtrack track``'s default) with
    ``default_dt = 1 / frame_rate`` and, when ``image_size = (width, height)`` [px] is given,
    ``surveillance_area = width * height``: what ``config_for_sequence`` sets from a
    seqinfo.ini. Without an image size the config's own area is kept (1920 x 1080 in the
    presets). Validated (ValueError naming the field)."""
    try:
        rate = float(frame_rate)
    except (TypeError, ValueError):
        rate = math.nan
    if isinstance(frame_rate, bool) or not (math.isfinite(rate) and rate > 0):
        raise ValueError(f"frame_rate must be a positive finite number, got {frame_rate!r}")
    if config is None:
        out = preset_config(preset_names()[0])
    elif isinstance(config, TrackerConfig):
        out = TrackerConfig()
        for key in config_keys():
            value = config.get(key)
            out.set(key, value.name if hasattr(value, "name") else value)
    else:
        raise TypeError(f"config must be a pedtrack_cpp.TrackerConfig, got {type(config).__name__}")
    if image_size is not None:
        size = tuple(image_size)
        if len(size) != 2 or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool)
                                     and v > 0 for v in size):
            raise ValueError(f"image_size must be (width, height) in pixels, two positive "
                             f"integers, got {image_size!r}")
        out.surveillance_area = float(size[0]) * float(size[1])
    out.default_dt = 1.0 / rate
    out.validate()
    return out


class _Engine:
    """The tracker (or one per class) behind both drop-ins, stepped once per frame."""

    def __init__(self, frame_rate: float, image_size: Sequence[int] | None,
                 config: TrackerConfig | None, per_class: bool) -> None:
        self.frame_rate = float(frame_rate)
        self.config = tracking_config(frame_rate, image_size, config)
        self.per_class = bool(per_class)
        self.reset()

    def reset(self) -> None:
        self._trackers: dict[int, Tracker] = {}
        self._linkers: dict[int, IdLinker] = {}
        self._global_ids: dict[tuple[int, int], int] = {}
        self._frames = 0
        self._last_time = -math.inf

    def _time(self, timestamp: float | None) -> float:
        t = self._frames / self.frame_rate if timestamp is None else float(timestamp)
        if not math.isfinite(t) or t < self._last_time:
            raise ValueError(f"timestamp must be finite and non-decreasing, got {t!r} after "
                             f"{self._last_time!r}")
        return t

    def _tracker(self, key: int) -> Tracker:
        tracker = self._trackers.get(key)
        if tracker is None:
            tracker = self._trackers[key] = Tracker(self.config)
            self._linkers[key] = IdLinker(self.config)
        return tracker

    def step(self, boxes: np.ndarray, scores: np.ndarray, classes: np.ndarray | None,
             timestamp: float | None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Step one frame: ``boxes`` (N, 4) float64 x1, y1, x2, y2; ``scores`` (N,);
        ``classes`` (N,) int64 or None. Returns (boxes (M, 4) the tracks' boxes, ids (M,),
        detection (M,) input rows, existence (M,)) of the reported tracks a detection updated."""
        t = self._time(timestamp)
        parts = []
        if not self.per_class or classes is None:
            parts.append((0, self._tracker(0), np.arange(len(scores))))
        else:
            for key in sorted(set(self._trackers) | set(np.unique(classes).tolist())):
                parts.append((key, self._tracker(key), np.flatnonzero(classes == key)))
        out = []
        for key, tracker, rows in parts:
            # Every tracker steps every frame (empty frames too), so tracks age and die.
            result = tracker.step(boxes[rows], scores[rows], timestamp=t)
            linker = self._linkers[key]
            written = linker.ids(result)  # takes the frame: the ids of pedtrack track's rows
            keep = linker.keep & (result.detection >= 0)
            ids = written[keep]
            if self.per_class:
                ids = np.array([self._global_id(key, i) for i in ids.tolist()], np.int64)
            out.append((result.boxes[keep], ids, rows[result.detection[keep]],
                        result.existence[keep]))
        self._frames += 1
        self._last_time = t
        if len(out) == 1:
            return out[0]
        if not out:
            return np.empty((0, 4)), np.empty(0, np.int64), np.empty(0, np.int64), np.empty(0)
        return tuple(np.concatenate(columns) for columns in zip(*out))  # type: ignore[return-value]

    def _global_id(self, key: int, local_id: int) -> int:
        return self._global_ids.setdefault((key, local_id), len(self._global_ids) + 1)


def _class_ids(values: Any, n: int, what: str) -> np.ndarray:
    classes = np.asarray(values, dtype=np.float64).reshape(-1)
    if classes.shape[0] != n:
        raise ValueError(f"{what} must have one class id per detection ({n}), got "
                         f"{classes.shape[0]}")
    bad = np.flatnonzero(~np.isfinite(classes) | (classes != np.round(classes)))
    if bad.size:
        raise ValueError(f"{what} must be integers, got {float(classes[bad[0]])!r} in row {bad[0]}")
    return classes.astype(np.int64)


class SupervisionTracker:
    """pedtrack in place of ``sv.ByteTrack`` (supervision) in a detection pipeline.

    ``tracker = SupervisionTracker(frame_rate=30, image_size=(1920, 1080))``, then per frame
    ``tracked = tracker.update_with_detections(detections)``: the ``sv.Detections`` rows of the
    reported tracks that a detection updated this frame, with ``tracker_id`` (int) set, as
    ``sv.ByteTrack`` returns the detections of its active tracks. Everything ``sv.Detections``
    indexing carries comes along (``class_id``, ``confidence``, ``mask``, ``data``), and
    ``data["existence"]`` holds each track's JIPDA existence probability (NaN for GNN).

    Args:
        frame_rate: frames per second (the time between calls is 1 / frame_rate).
        image_size: (width, height) of the frames in pixels: the surveillance area of the
            clutter density; None keeps the config's (1920 x 1080).
        config: a TrackerConfig (copied); default the ``image`` preset.
        per_class: one tracker per class id (see the module docstring); default one for all.
        boxes: ``"track"`` (default): a row per track, its ``xyxy`` the track's filtered box,
            as ``pedtrack track`` writes it; ``"detection"``: a row per detection, with its own
            box, as ``sv.ByteTrack`` returns it (every other field is the detection's either
            way). The
            filtered boxes score higher: HOTA 53.7 against 50.1 on MOT15 TUD-Campus frcnn
            (49.0 against 47.2 on KITTI-17; docs/guides/integrations.md).
    """

    def __init__(self, frame_rate: float = 30.0, image_size: Sequence[int] | None = None,
                 config: TrackerConfig | None = None, *, per_class: bool = False,
                 boxes: str = "track") -> None:
        if boxes not in ("detection", "track"):
            raise ValueError(f"boxes must be 'detection' or 'track', got {boxes!r}")
        self._engine = _Engine(frame_rate, image_size, config, per_class)
        self.boxes = boxes

    @property
    def config(self) -> TrackerConfig:
        """The configuration the tracker runs with (after frame rate and image size)."""
        return self._engine.config

    def reset(self) -> None:
        """Forget all tracks; ids restart at 1 (a new video)."""
        self._engine.reset()

    def update_with_detections(self, detections: Any, timestamp: float | None = None) -> Any:
        """Track one frame's ``sv.Detections`` (xyxy pixels; ``confidence`` None counts as 1).
        Returns the rows of the reported tracks that a detection updated, with ``tracker_id``;
        call it for every frame, also with ``sv.Detections.empty()``."""
        xyxy = getattr(detections, "xyxy", None)
        if xyxy is None:
            raise TypeError("update_with_detections expects a supervision.Detections, got "
                            f"{type(detections).__name__}")
        boxes = np.asarray(xyxy, dtype=np.float64).reshape(-1, 4)
        n = boxes.shape[0]
        scores = (np.ones(n) if detections.confidence is None
                  else np.asarray(detections.confidence, dtype=np.float64).reshape(-1))
        classes = (None if detections.class_id is None
                   else _class_ids(detections.class_id, n, "class_id"))
        track_boxes, ids, rows, existence = self._engine.step(boxes, scores, classes, timestamp)
        if self.boxes == "track":  # a row per track (and its detection), as pedtrack track
            first = np.arange(len(rows))
        else:
            # JIPDA's most likely detection of two tracks can be the same row: the returned
            # detections are distinct rows, the row going to the track that more likely exists.
            order = np.lexsort((-existence, rows))
            first = np.sort(order[np.r_[True, rows[order][1:] != rows[order][:-1]]]
                            if rows.size else order)
        tracked = detections[rows[first]]
        tracked.tracker_id = ids[first].astype(int)
        tracked.data["existence"] = existence[first]
        if self.boxes == "track":
            tracked.xyxy = np.ascontiguousarray(track_boxes[first], dtype=np.float64)
        return tracked


class ArrayTracker:
    """pedtrack with BoxMOT's array convention.

    ``tracker = ArrayTracker(frame_rate=30, image_size=(1920, 1080))``, then per frame
    ``tracks = tracker.update(dets, img)`` with ``dets`` (N, 6) float ``x1, y1, x2, y2, conf,
    cls`` [px]; returns (M, 8) float64 ``x1, y1, x2, y2, id, conf, cls, det_ind``: one row per
    reported track that a detection updated this frame, with the track's filtered box, the
    confidence and class of that detection and its row ``det_ind`` in ``dets``. Call it for
    every frame, also with ``np.empty((0, 6))``.

    Args:
        frame_rate, config, per_class: as :class:`SupervisionTracker`'s.
        image_size: (width, height) [px]; None: taken from the first ``img`` passed to
            update() (``img.shape[1], img.shape[0]``), else the config's area (1920 x 1080).
    """

    def __init__(self, frame_rate: float = 30.0, image_size: Sequence[int] | None = None,
                 config: TrackerConfig | None = None, *, per_class: bool = False) -> None:
        self._args = (frame_rate, config, per_class)
        self._engine = _Engine(frame_rate, image_size, config, per_class)
        self._sized = image_size is not None

    @property
    def config(self) -> TrackerConfig:
        """The configuration the tracker runs with (after frame rate and image size)."""
        return self._engine.config

    def reset(self) -> None:
        """Forget all tracks; ids restart at 1 (a new video)."""
        self._engine.reset()

    def update(self, dets: Any, img: np.ndarray | None = None,
               timestamp: float | None = None) -> np.ndarray:
        """Track one frame; see the class docstring. ``img`` (H, W[, C]) only sets the image
        size on the first call when none was given; ``timestamp``: seconds, or None for
        frames / frame_rate."""
        if not self._sized and img is not None and self._engine._frames == 0:
            height, width = np.shape(img)[:2]
            frame_rate, config, per_class = self._args
            self._engine = _Engine(frame_rate, (int(width), int(height)), config, per_class)
            self._sized = True
        d = np.asarray(dets, dtype=np.float64)
        if d.size == 0:
            d = d.reshape(0, 6)
        if d.ndim != 2 or d.shape[1] != 6:
            raise ValueError(f"dets must have shape (N, 6) x1, y1, x2, y2, conf, cls, got "
                             f"{d.shape}")
        classes = _class_ids(d[:, 5], d.shape[0], "dets[:, 5] (cls)")
        boxes, ids, rows, _ = self._engine.step(np.ascontiguousarray(d[:, :4]),
                                                np.ascontiguousarray(d[:, 4]), classes,
                                                timestamp)
        out = np.empty((ids.shape[0], 8))
        out[:, :4] = boxes
        out[:, 4] = ids
        out[:, 5] = d[rows, 4]
        out[:, 6] = classes[rows]
        out[:, 7] = rows
        return out
