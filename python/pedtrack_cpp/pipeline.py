"""From frames to tracks: the paper's whole system (detector, masked embeddings, JIPDA/GNN).

``track_source(source, config, out_dir, ...)`` runs, frame by frame,

    read (sources.py) -> detect (Mask R-CNN, batched over frames; or a detection file)
      -> embed (correspondence embedding of the detections, masked by the instance masks;
         batched over the boxes) -> [camera motion] -> track (the C++ SequenceRunner, open)
      -> write (results appended and flushed per frame; the overlay video frame)

The tracking is the C++ ``SequenceRunner`` opened without a table
(``SequenceRunner.open(fps, config)``): each frame's detections are stepped as they arrive,
converted and time-stamped as the rows of a detection file are, so a video fed the rows of
``det.txt`` reports exactly the rows of ``pedtrack track <seq>`` (tests/python/test_pipeline.py).

Results are written incrementally *and* atomically: the rows of each frame are appended to
``<out>/<name>.txt.part`` and flushed as soon as the frame is tracked (a live source's tracks
can be followed with ``tail -f``), with the text ``write_results`` would write
(``format_results``); when the source ends the part file is renamed over ``<out>/<name>.txt``.
So ``<name>.txt`` only ever holds a complete run. A run that fails (a truncated video, an
unreadable frame, Ctrl-C on a camera) keeps the rows of the frames before the failure in the
part file, named in the error, and leaves an earlier ``<name>.txt`` as it was.

Detections and embeddings are cached (``cache.FrameCache``) when the input and the model have
an identity (a file source; weights from a file or torchvision's cache); a hit skips the
networks, and, when neither the overlay nor camera motion needs pixels, the reading of frames.

Masks: the embedding net masks its feature map with the detector's 28 x 28 instance masks
(paper Sec. II-B). The masks are rounded to float16 (what the cache stores) before embedding in
every run, so a cache hit and a fresh run embed identical inputs. Detections from a file have no
masks: the box is the mask (an all-ones mask, i.e. no masking).
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._core import SequenceRunner, TrackerConfig, format_results, frame_ranges, read_detections
from .cache import FrameCache, cache_key, file_digest, join_frames, split_frames
from .models.defaults import DETECTOR_MIN_SIZE
from .sources import Source, SourceError

__all__ = ["STAGES", "DetectorSpec", "EmbedderSpec", "FrameDetections", "RunFailed",
           "ResultsWriter", "evaluate_sequences", "format_timing", "track_source"]

#: The stages of the timing report, in pipeline order.
STAGES = ("read", "detect", "embed", "track", "write")
#: Frames per detector forward pass for file and folder sources (live sources: 1, each frame as
#: it arrives). From pedtrack_cpp.models.defaults.DETECT_BATCH_SIZE when the models load.
DETECT_BATCH_FALLBACK = 4


class RunFailed(ValueError):
    """A run stopped by bad input after some frames were written (the message names where)."""


@dataclass
class FrameDetections:
    """One frame's detections: boxes (n, 4) float64 left, top, width, height [px], scores (n,),
    masks (n, 28, 28) float32 over each box, or None (file detections: the box is the mask)."""

    boxes: np.ndarray
    scores: np.ndarray
    masks: np.ndarray | None = None

    def xyxy(self) -> np.ndarray:
        return np.column_stack([self.boxes[:, :2], self.boxes[:, :2] + self.boxes[:, 2:]])


# ---- models --------------------------------------------------------------------------------


def _architecture_error(what: str, source: Any, err: Exception) -> ValueError:
    text = " ".join(str(err).split())
    if len(text) > 300:
        text = text[:300] + " ..."
    return ValueError(f"{what} weights '{source}' do not fit the architecture (Mask R-CNN "
                      f"ResNet-50 FPN for the detector, the correspondence net for the "
                      f"embedding): {text}")


@dataclass
class DetectorSpec:
    """The detector of a run: Mask R-CNN ResNet-50 FPN, two classes (models.detector).

    ``weights``: "coco" (torchvision's COCO weights, sliced to person), a path to a state dict /
    checkpoint, or None (random initialisation: plumbing tests only; never cached).
    ``min_size``/``max_size``: the network's input size (shorter / longer side; torchvision's
    defaults 800 / 1333). ``score_threshold``: detections kept (default the models' ``detect``
    default, ``DetectionConfig().score_threshold``). The detections of a file or cached input
    are cached only when the weights are a file (or torchvision's cached COCO file)."""

    weights: Any = "coco"
    download: bool = False
    device: Any = None
    score_threshold: float | None = None
    min_size: int = DETECTOR_MIN_SIZE
    max_size: int = 1333
    batch_size: int = DETECT_BATCH_FALLBACK
    #: most detections per frame (torchvision's box_detections_per_img, default 100)
    max_detections: int = 100
    model: Any = field(default=None, repr=False)

    def build(self) -> None:
        from .models.detector import build_detector, default_score_threshold, resolve_device

        if self.score_threshold is None:
            self.score_threshold = default_score_threshold()
        self.device = resolve_device(self.device)
        try:
            self.model = build_detector(weights=self.weights, allow_download=self.download,
                                        min_size=self.min_size, max_size=self.max_size,
                                        box_detections_per_img=self.max_detections)
        except FileNotFoundError as err:
            if self.weights == "coco":
                from torchvision.models.detection import MaskRCNN_ResNet50_FPN_Weights

                from .models.weights import hub_cache_path

                enum = MaskRCNN_ResNet50_FPN_Weights.COCO_V1
                raise FileNotFoundError(
                    f"no detector weights: torchvision's COCO Mask R-CNN is not at "
                    f"{hub_cache_path(enum)}; rerun with --download to fetch it ({enum.url}), "
                    "or pass --weights PATH (a state dict or pedtrack checkpoint)") from err
            raise
        except (RuntimeError, KeyError, ValueError) as err:  # strict loading, head slicing
            raise _architecture_error("detector", self.weights, err) from err
        self.model.eval().to(self.device)

    def identity(self) -> dict[str, Any] | None:
        """What the detections depend on (None for random weights: not cacheable)."""
        if self.weights is None:
            return None
        if self.weights == "coco":
            from torchvision.models.detection import MaskRCNN_ResNet50_FPN_Weights

            from .models.weights import hub_cache_path

            path = hub_cache_path(MaskRCNN_ResNet50_FPN_Weights.COCO_V1)
            if not path.is_file():
                return None  # not there yet (build() says how to get it, or downloads it)
            weights = {"torchvision": "MaskRCNN_ResNet50_FPN_Weights.COCO_V1",
                       "sha256": file_digest(path)}
        else:
            if not Path(self.weights).is_file():
                return None  # build() names the missing file
            weights = {"sha256": file_digest(self.weights)}
        from .models.detector import default_score_threshold

        threshold = (default_score_threshold() if self.score_threshold is None
                     else self.score_threshold)
        return {"detector": "maskrcnn_resnet50_fpn/2-class", "weights": weights,
                "score_threshold": float(threshold), "min_size": self.min_size,
                "max_size": self.max_size, "max_detections": self.max_detections}

    def detect(self, frames: list[np.ndarray]) -> list[FrameDetections]:
        from .models.detector import detect

        out = []
        for d in detect(self.model, frames, score_threshold=self.score_threshold, bgr=True,
                        device=self.device, batch_size=self.batch_size):
            out.append(_from_detector(d.boxes, d.scores, d.masks))
        return out


def _from_detector(xyxy: np.ndarray, scores: np.ndarray, masks: np.ndarray) -> FrameDetections:
    b = np.asarray(xyxy, np.float64).reshape(-1, 4)
    ltwh = np.column_stack([b[:, :2], b[:, 2:] - b[:, :2]])
    keep = (ltwh[:, 2] > 0) & (ltwh[:, 3] > 0)  # degenerate boxes cannot be tracked
    m = np.asarray(masks, np.float16).astype(np.float32)  # as cached (module docstring)
    return FrameDetections(ltwh[keep], np.asarray(scores, np.float64)[keep], m[keep])


@dataclass
class EmbedderSpec:
    """The correspondence embedding of a run, from a ``train-embedding`` checkpoint (or a net)."""

    checkpoint: Any = None
    device: Any = None
    net: Any = field(default=None, repr=False)

    def build(self) -> None:
        from .models.detector import resolve_device
        from .models.embedding import embedding_from_checkpoint

        self.device = resolve_device(self.device)
        if self.net is None:
            try:
                self.net = embedding_from_checkpoint(self.checkpoint)
            except (RuntimeError, KeyError, ValueError) as err:
                raise _architecture_error("embedding", self.checkpoint, err) from err
        self.net.eval().to(self.device)

    def identity(self) -> dict[str, Any] | None:
        if self.checkpoint is None:
            return None
        return {"embedding": "correspondence", "sha256": file_digest(self.checkpoint)}

    def embed(self, frame: np.ndarray, det: FrameDetections) -> np.ndarray:
        from .models.embedding import embed_boxes

        return embed_boxes(self.net, frame, det.xyxy(), det.masks, bgr=True, device=self.device)


# ---- detections from a file ----------------------------------------------------------------


class FileDetections:
    """A MOTChallenge detection file aligned to the frames: rows of frame k for frame k."""

    def __init__(self, path: str | os.PathLike[str], length: int | None) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise FileNotFoundError(f"detection file '{self.path}' does not exist")
        table = read_detections(self.path)
        frames = table["frame"]
        if length is not None and len(frames) and frames[-1] > length:
            raise ValueError(f"{self.path}:{table['line'][-1]}: frame {frames[-1]} is beyond the "
                             f"source's {length} frames")
        self.boxes, self.scores = table["boxes"], table["scores"]
        self.lines = table["line"]
        self.ranges = frame_ranges(frames, int(frames[-1]) if len(frames) else 0)
        bad = np.flatnonzero(~((self.boxes[:, 2] > 0) & (self.boxes[:, 3] > 0)))
        if len(bad):
            r = bad[0]
            raise ValueError(f"{self.path}:{self.lines[r]}: box width and height must be > 0 "
                             f"to be tracked, got {self.boxes[r, 2]} x {self.boxes[r, 3]}")

    def identity(self) -> dict[str, Any]:
        st = self.path.stat()
        return {"detections": str(self.path.resolve()), "size": st.st_size,
                "mtime_ns": st.st_mtime_ns}

    def frame(self, k: int) -> FrameDetections:
        if k > len(self.ranges):
            return FrameDetections(np.zeros((0, 4)), np.zeros(0))
        a, b = self.ranges[k - 1]
        return FrameDetections(self.boxes[a:b], self.scores[a:b])


# ---- writing --------------------------------------------------------------------------------


class ResultsWriter:
    """``<out>/<name>.txt`` written frame by frame: rows appended to ``<name>.txt.part`` and
    flushed per frame, renamed over ``<name>.txt`` by ``commit()`` (see the module docstring)."""

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        self.part = self.path.with_name(self.path.name + ".part")
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.part, "w", encoding="ascii", newline="\n")

    def append(self, rows: dict[str, Any]) -> None:
        if len(rows["frame"]):
            self._file.write(format_results(rows["frame"], rows["ids"], rows["boxes"],
                                            rows["scores"]))
        self._file.flush()

    def commit(self) -> Path:
        self._file.close()
        os.replace(self.part, self.path)
        return self.path

    def abandon(self) -> Path:
        self._file.close()
        return self.part


# ---- the run --------------------------------------------------------------------------------


class _Timer:
    def __init__(self) -> None:
        self.seconds = dict.fromkeys(STAGES, 0.0)
        self.skipped: set[str] = set()

    def add(self, stage: str, since: float) -> float:
        now = time.perf_counter()
        self.seconds[stage] += now - since
        return now


def format_timing(frames: int, seconds: dict[str, float], skipped: set[str] = frozenset(),
                  unused: set[str] = frozenset()) -> str:
    """The per-stage report: seconds and frames/s of each stage, and of the whole run;
    ``skipped`` stages were served by the cache, ``unused`` ones had nothing to do."""
    lines = [f"{'stage':<8}{'seconds':>10}{'frames/s':>12}"]
    for stage in STAGES:
        s = seconds.get(stage, 0.0)
        if stage in skipped or stage in unused:
            why = "not used" if stage in unused else ("cached" if stage != "read" else "not needed")
            lines.append(f"{stage:<8}{'-':>10}{'(' + why + ')':>12}")
            continue
        rate = f"{frames / s:.1f}" if s > 0 else "-"
        lines.append(f"{stage:<8}{s:>10.3f}{rate:>12}")
    total = sum(seconds.values())
    lines.append(f"{'total':<8}{total:>10.3f}{(frames / total if total > 0 else 0):>12.1f}")
    return "\n".join(lines) + "\n"


def _batches(frames: Iterator[np.ndarray], size: int, timer: _Timer) -> Iterator[list]:
    while True:
        t = time.perf_counter()
        batch = []
        for frame in frames:
            batch.append(frame)
            if len(batch) >= size:
                break
        timer.add("read", t)
        if not batch:
            return
        yield batch
        if len(batch) < size:
            return


def _rows_of(runner: SequenceRunner, first_row: int) -> dict[str, Any]:
    return runner.results(first_row)


def track_source(
    source: Source,
    config: TrackerConfig,
    out_dir: str | os.PathLike[str],
    *,
    detections: FileDetections | None = None,
    detector: DetectorSpec | None = None,
    embedder: EmbedderSpec | None = None,
    cmc: str | None = None,
    video: str | os.PathLike[str] | None = None,
    show_detections: bool = False,
    cache: FrameCache | None = None,
    progress: bool = False,
    area_from_source: bool = True,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Track ``source`` and write ``<out_dir>/<source.name>.txt`` (and the ``video`` overlay).

    Detections come from ``detections`` (a file aligned to the frames) or ``detector`` (built
    here unless built); appearance embeddings from ``embedder`` when given (``config`` must use
    appearance: GNN, or JIPDA with appearance.kappa_same > 0). ``cmc``: None or a
    ``camera.estimate_camera_motion`` method. With ``area_from_source`` the configuration gets
    the image area as surveillance area and 1 / fps as time step (as ``config_for_sequence``).

    Returns ``track_sequence``'s dict plus ``frames``, ``timing`` (seconds per stage),
    ``skipped`` (stages served by the cache), ``unused`` (no detector / embedder), ``path`` (the results file) and ``video``.
    Raises ``RunFailed`` (a ValueError) naming the kept part files when bad input stops the run
    after frames were written; bad input found before is a ValueError / OSError.
    """
    if (detections is None) == (detector is None):
        raise ValueError("pass exactly one of detections (a file) and detector")
    cache = cache or FrameCache(None)
    log = log or (lambda text: print(text, file=sys.stderr))
    # Cache look-ups, before any model is built.
    det_identity = detections.identity() if detections is not None else (
        detector.identity() if detector is not None else None)
    det_key = emb_key = None
    cached_dets = cached_embs = None
    if source.identity is not None and det_identity is not None:
        if detector is not None:
            det_key = cache_key("detections", source.identity, det_identity)
            cached_dets = cache.load("detections", det_key)
        if embedder is not None and embedder.identity() is not None:
            emb_key = cache_key("embeddings", source.identity, det_identity, embedder.identity())
            cached_embs = cache.load("embeddings", emb_key)
    det_list = None if cached_dets is None else [
        FrameDetections(b, s, m) for b, s, m in zip(
            split_frames(cached_dets["counts"], cached_dets["boxes"]),
            split_frames(cached_dets["counts"], cached_dets["scores"]),
            split_frames(cached_dets["counts"], cached_dets["masks"].astype(np.float32)))]
    emb_list = None if cached_embs is None else split_frames(cached_embs["counts"],
                                                             cached_embs["embeddings"])
    need_detector = detector is not None and det_list is None
    need_embedder = embedder is not None and emb_list is None
    # Frames without pixels: every cached (or file) input is there and the count is known
    # (a video is decoded all the same: its container's frame count is only a claim).
    count = len(det_list) if det_list is not None else (
        source.length if detections is not None and source.kind in ("sequence", "images")
        else None)
    need_pixels = (need_detector or need_embedder or video is not None or cmc is not None
                   or count is None)
    if need_detector and detector.model is None:
        detector.build()
    if need_embedder and embedder.net is None:
        embedder.build()
    timer = _Timer()
    if detector is not None and not need_detector:
        timer.skipped.add("detect")
    if embedder is not None and not need_embedder:
        timer.skipped.add("embed")
    if not need_pixels:
        timer.skipped.add("read")

    saved = (config.surveillance_area, config.default_dt)
    try:  # the runner keeps a copy; the caller's config is left as it was
        if area_from_source:
            config.surveillance_area = float(source.width) * float(source.height)
            config.default_dt = 1.0 / source.fps
        config.validate()
        runner = SequenceRunner.open(source.fps, config, source.where or source.name)
    finally:
        config.surveillance_area, config.default_dt = saved
    jipda = runner.config.method.name.lower() == "jipda"
    threshold = runner.config.detection.score_threshold
    writer = ResultsWriter(Path(out_dir) / f"{source.name}.txt")
    overlay = None
    if video is not None:
        from .overlay import OverlayWriter

        try:
            overlay = OverlayWriter(video, source.fps, source.width, source.height, jipda=jipda,
                                    show_detections=show_detections)
        except BaseException:
            writer.abandon().unlink(missing_ok=True)
            raise
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=count if count is not None else source.length,
                   desc=f"pedtrack track {source.name}", unit="frame", disable=None,
                   leave=False)
    new_dets: list[FrameDetections] = []
    new_embs: list[np.ndarray] = []
    previous = previous_mask = None
    frame_no = 0
    batch_size = 1 if source.kind == "live" else (detector.batch_size if detector else 1)
    if need_pixels:
        batches = _batches(source.frames(), max(1, batch_size), timer)
    else:
        batches = ([None] for _ in range(count))  # type: ignore[arg-type]
    interrupted = False
    try:
        for batch in batches:
            t = time.perf_counter()
            if need_detector:
                batch_dets = detector.detect(batch)
                if det_key is not None:  # kept for the cache only (not for live streams)
                    new_dets.extend(batch_dets)
                t = timer.add("detect", t)
            elif det_list is not None:
                if frame_no + len(batch) > len(det_list):
                    raise SourceError(f"{source.where}: more frames than the "
                                      f"{len(det_list)} of the cached detections")
                batch_dets = det_list[frame_no:frame_no + len(batch)]
            else:
                batch_dets = [detections.frame(frame_no + i + 1) for i in range(len(batch))]
            for image, det in zip(batch, batch_dets):
                frame_no += 1
                t = time.perf_counter()
                emb = None
                if embedder is not None:
                    if need_embedder:
                        emb = np.asarray(embedder.embed(image, det), np.float32)
                        if emb_key is not None:
                            new_embs.append(emb)
                        t = timer.add("embed", t)
                    else:
                        emb = emb_list[frame_no - 1]
                motion = None
                if cmc is not None:
                    from .camera import background_mask, estimate_camera_motion

                    grey = _grey(image)
                    mask = background_mask(grey.shape, det.xyxy()[det.scores >= threshold])
                    if previous is not None:
                        motion = estimate_camera_motion(previous, grey, mask=previous_mask,
                                                        current_mask=mask, method=cmc).affine
                    previous, previous_mask = grey, mask
                first = runner.rows
                try:
                    runner.step_detections(det.boxes, det.scores, camera_motion=motion,
                                           embeddings=None if emb is None
                                           else np.asarray(emb, np.float64))
                except ValueError as err:
                    raise ValueError(f"{source.where}: frame {frame_no}: {err}") from err
                rows = _rows_of(runner, first)
                t = timer.add("track", t)
                writer.append(rows)
                if overlay is not None:
                    overlay.write(image, frame_no, rows["ids"], rows["boxes"], rows["scores"],
                                  (det.boxes, det.scores))
                timer.add("write", t)
                if bar is not None:
                    bar.update(1)
        if det_list is not None and frame_no != len(det_list):
            raise SourceError(f"{source.where}: {frame_no} frames, the cached detections have "
                              f"{len(det_list)}")
    except KeyboardInterrupt:
        if source.kind != "live":
            _abandon(bar, overlay, writer)
            raise
        interrupted = True  # a live source stopped by the user: a complete run up to now
    except (ValueError, OSError) as err:
        kept, kept_video = _abandon(bar, overlay, writer)
        also = f" and the overlay's {overlay.frames} frames in '{kept_video}'" if overlay else ""
        raise RunFailed(f"{' '.join(str(err).split())}; the rows of the frames tracked before "
                        f"are kept in '{kept}'{also}") from err
    except BaseException:
        _abandon(bar, overlay, writer)
        raise
    if bar is not None:
        bar.close()
    if interrupted:
        log(f"interrupted after {frame_no} frames")
    kept_video = overlay.close(True) if overlay is not None else None
    path = writer.commit()
    t = time.perf_counter()
    if need_detector and det_key is not None:
        cache.save("detections", det_key, {
            "counts": join_frames([d.boxes for d in new_dets], (4,), np.float64)[0],
            "boxes": join_frames([d.boxes for d in new_dets], (4,), np.float64)[1],
            "scores": join_frames([d.scores for d in new_dets], (), np.float64)[1],
            "masks": join_frames([d.masks for d in new_dets], (28, 28), np.float16)[1]})
    if need_embedder and emb_key is not None and new_embs:
        dim = new_embs[0].shape[1]
        counts, rows = join_frames(new_embs, (dim,), np.float32)
        cache.save("embeddings", emb_key, {"counts": counts, "embeddings": rows})
    timer.add("write", t)
    result: dict[str, Any] = runner.results()
    unused = {stage for stage, spec in (("detect", detector), ("embed", embedder))
              if spec is None}
    result.update(frames=frame_no, timing=timer.seconds, skipped=set(timer.skipped),
                  unused=unused,
                  path=path, video=kept_video, kind=source.kind)
    return result


def _abandon(bar: Any, overlay: Any, writer: ResultsWriter) -> tuple[Path, Path | None]:
    if bar is not None:
        bar.close()
    kept_video = overlay.close(False) if overlay is not None else None
    return writer.abandon(), kept_video


def _grey(image: np.ndarray) -> np.ndarray:
    from .camera import _cv2

    cv2 = _cv2()
    return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)


def evaluate_sequences(seq_dirs: list[Path], results_dir: str | os.PathLike[str]) -> str | None:
    """TrackEval's table (``pedtrack eval``'s code) for the sequences with ``gt/gt.txt``, all in
    one split folder; None when none has ground truth."""
    from .evaluation import evaluate, format_table

    with_gt = [d for d in seq_dirs if (d / "gt" / "gt.txt").is_file()]
    if not with_gt:
        return None
    parents = {d.parent.resolve() for d in with_gt}
    if len(parents) != 1:
        raise ValueError("--eval needs sequences of one split folder")
    report = evaluate(parents.pop(), results_dir, sequences=[d.name for d in with_gt])
    return format_table(report)
