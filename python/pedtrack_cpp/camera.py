"""Camera motion compensation (CMC): estimate the image motion between consecutive frames and
carry the tracks along with it (``Tracker.apply_camera_motion``) before each ``step()``.

The paper notes that kinematic JIPDA "is not appropriate for moving camera with unknown
motion"; this module makes the motion known. The motion of the static background between the
previous frame and the current one is modelled as a 4-degree-of-freedom similarity
``p' = A p + t`` (rotation, uniform zoom, translation; OpenCV's *partial affine*), returned as the
2 x 3 float64 matrix ``[A | t]`` in full-resolution pixels, the convention of
``cv2.warpAffine`` and of ``Tracker.apply_camera_motion``.

Methods (``method=``):

``"orb"``  ORB key points (Rublee et al., ICCV 2011) matched by Hamming distance with Lowe's
           ratio test, then a RANSAC similarity (``cv2.estimateAffinePartial2D``). Robust to
           large motion; the default.
``"flow"`` Shi-Tomasi corners tracked by pyramidal Lucas-Kanade optical flow, then the same
           RANSAC similarity. Fast, for small inter-frame motion.
``"ecc"``  Direct alignment of the intensities by the enhanced correlation coefficient
           (Evangelidis and Psarakis, PAMI 2008; ``cv2.findTransformECC``) with a full affine
           model, coarse to fine. Precise, slowest; needs moderate motion.

People move, the background does not: pass ``mask`` / ``current_mask`` (uint8 or bool, (H, W),
nonzero where pixels may be used) to exclude them; ``background_mask`` builds one from
detection boxes. Images larger than ``max_size`` on their longer side are downscaled before
estimation (the result is converted back to full resolution).

Failure mode: when too few features or matches support a motion (fewer than ``min_inliers``
RANSAC inliers; ECC not converging), or the estimate is implausible (zoom outside [0.5, 2]),
the result is the identity with ``ok = False`` -- the tracker then runs as with a static camera
for that frame, which is the best guess without evidence.

OpenCV (``cv2``) is imported lazily: it ships in the ``models`` extra
(``pip install 'pedtrack-cpp[models]'``, or ``pip install opencv-python-headless``).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, NamedTuple

import numpy as np

from ._optional import MODELS_HINT, optional_import
from ._core import SequenceRunner, TrackerConfig, read_seqinfo, write_camera_motion

__all__ = [
    "METHODS",
    "CameraMotion",
    "background_mask",
    "estimate_camera_motion",
    "track_sequence_with_images",
]

#: The estimation methods of ``estimate_camera_motion``.
METHODS = ("orb", "ecc", "flow")

# Defaults of the estimators, in one place. None was tuned on held-out data: each is a usual
# choice of the method's authors or OpenCV's documentation ("convention"), or a plausibility bound.
#: Plausible per-frame zoom: sqrt|det A| outside [MIN_SCALE, MAX_SCALE] is a failed estimate
#: (plausibility bound: a camera does not halve or double its focal length between two frames).
MIN_SCALE, MAX_SCALE = 0.5, 2.0
#: Longer image side at which the motion is estimated (convention: enough texture, fast).
MAX_SIZE = 960
#: Fewest RANSAC inliers accepted (convention: a similarity has 4 degrees of freedom).
MIN_INLIERS = 15
#: RANSAC reprojection threshold in full-resolution pixels (OpenCV's default is 3).
RANSAC_THRESHOLD = 3.0
#: RANSAC iterations and confidence, refinement iterations (OpenCV's defaults: 2000, 0.99, 10;
#: confidence raised to 0.999 as for video).
RANSAC_MAX_ITERS, RANSAC_CONFIDENCE, RANSAC_REFINE_ITERS = 2000, 0.999, 10
#: ORB features per image and FAST threshold (convention for HD frames).
ORB_FEATURES, ORB_FAST_THRESHOLD = 3000, 10
#: Lowe's ratio test (Lowe, IJCV 2004, sec. 7.1: 0.8; the stricter 0.75 is the usual choice).
LOWE_RATIO = 0.75
#: Shi-Tomasi corners: count, quality level, minimum distance, block size (OpenCV's examples).
FLOW_CORNERS, FLOW_QUALITY, FLOW_MIN_DISTANCE, FLOW_BLOCK = 1500, 0.01, 7, 7
#: Pyramidal Lucas-Kanade window and pyramid levels (OpenCV's examples use 21 x 21 / 3).
FLOW_WINDOW, FLOW_LEVELS = (21, 21), 4
#: Lucas-Kanade iterations and epsilon per level (OpenCV's default criteria).
FLOW_ITERATIONS, FLOW_EPS = 30, 0.01
#: ECC: pyramid down to this shorter side, at most this many levels; iterations and epsilon.
ECC_MIN_SIDE, ECC_MAX_LEVELS, ECC_ITERATIONS, ECC_EPS = 160, 4, 100, 1e-6
#: Detection boxes are enlarged by this fraction of their size on every side when masked out
#: (convention: covers limbs outside the box).
MASK_MARGIN = 0.1


def _cv2() -> Any:
    return optional_import("cv2", MODELS_HINT, "pedtrack_cpp.camera")


class CameraMotion(NamedTuple):
    """The estimated camera motion from the previous frame to the current one."""

    #: (2, 3) float64 ``[A | t]``: a background point at ``p`` (pixels, previous frame) is at
    #: ``A p + t`` in the current frame. The identity when ``ok`` is False.
    affine: np.ndarray
    #: False when the estimate failed (too few features or inliers, no convergence, implausible
    #: zoom); ``affine`` is then the identity.
    ok: bool
    #: RANSAC inliers supporting the estimate (orb, flow); 0 for ecc.
    inliers: int
    #: orb, flow: inlier fraction of the matches; ecc: the final correlation coefficient.
    quality: float


def _identity() -> np.ndarray:
    return np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def _failed() -> CameraMotion:
    return CameraMotion(_identity(), False, 0, 0.0)


def background_mask(
    shape: tuple[int, ...], boxes: Any, *, margin: float = MASK_MARGIN
) -> np.ndarray:
    """A uint8 (H, W) mask, 255 on the background and 0 inside the boxes.

    ``shape``: the image shape (H, W[, C]); ``boxes``: (N, 4) float (x1, y1, x2, y2) pixels,
    each enlarged by ``margin`` times its width and height on every side before masking.
    """
    if len(shape) < 2:
        raise ValueError(f"shape must be (H, W) or (H, W, C), got {tuple(shape)}")
    h, w = int(shape[0]), int(shape[1])
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    if not np.isfinite(b).all():
        raise ValueError("boxes must be finite")
    mask = np.full((h, w), 255, np.uint8)
    size = b[:, 2:] - b[:, :2]
    lo = np.floor(b[:, :2] - margin * size).astype(np.int64)
    hi = np.ceil(b[:, 2:] + margin * size).astype(np.int64)
    lo = np.clip(lo, 0, [w, h])
    hi = np.clip(hi, 0, [w, h])
    for (x1, y1), (x2, y2) in zip(lo, hi):
        mask[y1:y2, x1:x2] = 0
    return mask


def _grey(image: Any, name: str, cv2: Any) -> np.ndarray:
    a = np.asarray(image)
    if a.dtype != np.uint8:
        raise ValueError(f"{name} must be a uint8 image, got dtype {a.dtype}")
    if a.ndim == 3 and a.shape[2] == 3:
        return cv2.cvtColor(a, cv2.COLOR_BGR2GRAY)
    if a.ndim == 3 and a.shape[2] == 1:
        return a[:, :, 0]
    if a.ndim != 2:
        raise ValueError(f"{name} must have shape (H, W) or (H, W, 3), got {a.shape}")
    return a


def _mask(mask: Any, shape: tuple[int, int], name: str) -> np.ndarray | None:
    if mask is None:
        return None
    m = np.asarray(mask)
    if m.shape != shape:
        raise ValueError(f"{name} must have the image shape {shape}, got {m.shape}")
    return np.where(m != 0, 255, 0).astype(np.uint8)


def _resize(image: np.ndarray, scale: float, cv2: Any, nearest: bool = False) -> np.ndarray:
    if scale == 1.0:
        return image
    h, w = image.shape[:2]
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    return cv2.resize(image, size, interpolation=cv2.INTER_NEAREST if nearest else cv2.INTER_AREA)


def _ransac_similarity(
    src: np.ndarray, dst: np.ndarray, threshold: float, min_inliers: int, cv2: Any
) -> tuple[np.ndarray | None, int, float]:
    if len(src) < max(min_inliers, 2):
        return None, 0, 0.0
    affine, inliers = cv2.estimateAffinePartial2D(
        src.reshape(-1, 1, 2).astype(np.float32),
        dst.reshape(-1, 1, 2).astype(np.float32),
        method=cv2.RANSAC,
        ransacReprojThreshold=threshold,
        maxIters=RANSAC_MAX_ITERS,
        confidence=RANSAC_CONFIDENCE,
        refineIters=RANSAC_REFINE_ITERS,
    )
    if affine is None or inliers is None:
        return None, 0, 0.0
    count = int(inliers.sum())
    if count < min_inliers:
        return None, count, count / len(src)
    return affine.astype(np.float64), count, count / len(src)


def _orb(prev, cur, mask, cur_mask, threshold, min_inliers, cv2):
    orb = cv2.ORB_create(nfeatures=ORB_FEATURES, fastThreshold=ORB_FAST_THRESHOLD)
    kp1, d1 = orb.detectAndCompute(prev, mask)
    kp2, d2 = orb.detectAndCompute(cur, cur_mask)
    if d1 is None or d2 is None or len(kp1) < 2 or len(kp2) < 2:
        return None, 0, 0.0
    matcher = cv2.BFMatcher(cv2.NORM_HAMMING)
    pairs = matcher.knnMatch(d1, d2, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < LOWE_RATIO * p[1].distance]
    if not good:
        return None, 0, 0.0
    src = np.array([kp1[m.queryIdx].pt for m in good])
    dst = np.array([kp2[m.trainIdx].pt for m in good])
    return _ransac_similarity(src, dst, threshold, min_inliers, cv2)


def _flow(prev, cur, mask, cur_mask, threshold, min_inliers, cv2):
    pts = cv2.goodFeaturesToTrack(prev, maxCorners=FLOW_CORNERS, qualityLevel=FLOW_QUALITY,
                                  minDistance=FLOW_MIN_DISTANCE, mask=mask, blockSize=FLOW_BLOCK)
    if pts is None:
        return None, 0, 0.0
    nxt, status, _ = cv2.calcOpticalFlowPyrLK(
        prev, cur, pts, None, winSize=FLOW_WINDOW, maxLevel=FLOW_LEVELS,
        criteria=(cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, FLOW_ITERATIONS, FLOW_EPS),
    )
    keep = status.reshape(-1) == 1
    src, dst = pts.reshape(-1, 2)[keep], nxt.reshape(-1, 2)[keep]
    if cur_mask is not None and len(dst):
        h, w = cur_mask.shape
        xy = np.round(dst).astype(np.int64)
        inside = (xy[:, 0] >= 0) & (xy[:, 0] < w) & (xy[:, 1] >= 0) & (xy[:, 1] < h)
        ok = np.zeros(len(dst), bool)
        ok[inside] = cur_mask[xy[inside, 1], xy[inside, 0]] != 0
        src, dst = src[ok], dst[ok]
    return _ransac_similarity(src, dst, threshold, min_inliers, cv2)


def _ecc(prev, cur, cur_mask, cv2):
    # Coarse to fine: ECC converges only from a nearby start.
    levels = [(prev, cur, cur_mask)]
    while min(levels[-1][0].shape) > ECC_MIN_SIDE and len(levels) < ECC_MAX_LEVELS:
        p, c, m = levels[-1]
        levels.append((cv2.pyrDown(p), cv2.pyrDown(c),
                       None if m is None else _resize(m, 0.5, cv2, nearest=True)))
    warp = np.eye(2, 3, dtype=np.float32)
    rho = 0.0
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, ECC_ITERATIONS, ECC_EPS)
    for index in range(len(levels) - 1, -1, -1):
        p, c, m = levels[index]
        if index < len(levels) - 1:
            prev_shape = levels[index + 1][0].shape
            warp[0, 2] *= p.shape[1] / prev_shape[1]
            warp[1, 2] *= p.shape[0] / prev_shape[0]
        try:
            rho, warp = cv2.findTransformECC(p, c, warp, cv2.MOTION_AFFINE, criteria, m, 5)
        except cv2.error:
            return None, 0.0
    return warp.astype(np.float64), float(rho)


def estimate_camera_motion(
    previous: Any,
    current: Any,
    *,
    mask: Any = None,
    current_mask: Any = None,
    method: str = "orb",
    max_size: int = MAX_SIZE,
    min_inliers: int = MIN_INLIERS,
    ransac_threshold: float = RANSAC_THRESHOLD,
) -> CameraMotion:
    """Estimate the background motion from ``previous`` to ``current``.

    Parameters
    ----------
    previous, current:
        uint8 images of the same shape, (H, W) grey or (H, W, 3) BGR (``cv2.imread``).
    mask, current_mask:
        optional (H, W) uint8 / bool masks of the previous and the current image, nonzero where
        pixels may be used (e.g. ``background_mask(image.shape, detection_boxes)``). ``ecc``
        uses only ``current_mask`` (OpenCV's ECC masks the input image).
    method:
        ``"orb"`` (default), ``"flow"`` or ``"ecc"`` (see the module docstring).
    max_size:
        images whose longer side exceeds this are downscaled to it before estimation.
    min_inliers:
        fewest RANSAC inliers accepted (orb, flow).
    ransac_threshold:
        RANSAC reprojection threshold in full-resolution pixels (orb, flow).

    Returns
    -------
    CameraMotion(affine, ok, inliers, quality): ``affine`` (2, 3) float64 ``[A | t]`` with
    ``p' = A p + t`` from previous-frame to current-frame pixels (full resolution); the identity
    with ``ok = False`` when the estimate failed. Raises ``ValueError`` on bad arguments.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(map(repr, METHODS))}, got {method!r}")
    if not (isinstance(max_size, (int, np.integer)) and max_size >= 32):
        raise ValueError(f"max_size must be an integer >= 32, got {max_size!r}")
    if not (isinstance(min_inliers, (int, np.integer)) and min_inliers >= 3):
        raise ValueError(f"min_inliers must be an integer >= 3, got {min_inliers!r}")
    if not (np.isfinite(ransac_threshold) and ransac_threshold > 0):
        raise ValueError(f"ransac_threshold must be positive, got {ransac_threshold!r}")
    cv2 = _cv2()
    prev = _grey(previous, "previous", cv2)
    cur = _grey(current, "current", cv2)
    if prev.shape != cur.shape:
        raise ValueError(
            f"previous and current must have the same shape, got {prev.shape} and {cur.shape}"
        )
    m_prev = _mask(mask, prev.shape, "mask")
    m_cur = _mask(current_mask, prev.shape, "current_mask")
    scale = min(1.0, max_size / max(prev.shape))
    prev_s, cur_s = _resize(prev, scale, cv2), _resize(cur, scale, cv2)
    m_prev_s = None if m_prev is None else _resize(m_prev, scale, cv2, nearest=True)
    m_cur_s = None if m_cur is None else _resize(m_cur, scale, cv2, nearest=True)
    # Actual per-axis scale after rounding the size, so the conversion back is exact.
    sx = prev_s.shape[1] / prev.shape[1]
    sy = prev_s.shape[0] / prev.shape[0]
    inliers, quality = 0, 0.0
    if method == "ecc":
        affine, quality = _ecc(prev_s, cur_s, m_cur_s, cv2)
    else:
        estimator = _orb if method == "orb" else _flow
        affine, inliers, quality = estimator(
            prev_s, cur_s, m_prev_s, m_cur_s, ransac_threshold * scale, min_inliers, cv2
        )
    if affine is None:
        return CameraMotion(_identity(), False, inliers, quality)
    # Back to full resolution: p_s = D p with D = diag(sx, sy); p' = D^-1 (A_s D p + t_s).
    d = np.array([sx, sy])
    full = np.empty((2, 3))
    full[:, :2] = affine[:, :2] * d[np.newaxis, :] / d[:, np.newaxis]
    full[:, 2] = affine[:, 2] / d
    zoom = np.sqrt(abs(np.linalg.det(full[:, :2])))
    if not (np.isfinite(full).all() and MIN_SCALE <= zoom <= MAX_SCALE):
        return CameraMotion(_identity(), False, inliers, quality)
    return CameraMotion(full, True, inliers, quality)


def _frame_path(seq_dir: Path, info: dict, frame: int) -> Path:
    return seq_dir / info["im_dir"] / f"{frame:06d}{info['im_ext']}"


def _read_image(path: Path, cv2: Any, flags: int) -> np.ndarray:
    image = cv2.imread(os.fspath(path), flags)
    if image is None:
        raise FileNotFoundError(f"cannot read frame image '{path}'")
    return image


def track_sequence_with_images(
    seq_dir: str | os.PathLike[str],
    det_path: str | os.PathLike[str],
    config: TrackerConfig,
    cmc: bool = True,
    *,
    method: str = "flow",
    max_size: int = MAX_SIZE,
    mask_margin: float = MASK_MARGIN,
    area_from_seqinfo: bool = True,
    max_frames: int | None = None,
    progress: bool = False,
    embedder: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
    camera_motion_out: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Track a MOTChallenge sequence like ``pedtrack_cpp.track_sequence``, optionally with camera
    motion compensation estimated from the frames and embeddings computed from them.

    The C++ sequence runner (``pedtrack_cpp.SequenceRunner``) does the tracking, the input
    checks, the report filtering and the statistics; this function only reads frames and feeds
    it, per frame, what it computed from them.

    ``seq_dir``: the sequence folder (``seqinfo.ini``, frames in ``<imDir>/<frame:06d><imExt>``);
    ``det_path``: a MOTChallenge detection file; ``config``: the TrackerConfig (its ``report``
    chooses the written tracks, as in ``track_sequence``). With ``cmc``, the motion from frame
    k - 1 to frame k is estimated by ``estimate_camera_motion(method=method, max_size=max_size)``
    (default ``"flow"``: on consecutive frames faster and more precise than ORB)
    with the detections at or above the score threshold masked out (boxes enlarged by
    ``mask_margin``), and applied to the tracks before frame k is stepped. Without ``cmc`` and
    ``embedder`` no image is read and the result equals ``track_sequence``'s exactly.
    ``max_frames`` stops after that many frames (default: seqLength). ``embedder``, when given,
    is called once per frame as ``embedder(frame_bgr (H, W, 3) uint8, boxes (N, 4) x1, y1, x2,
    y2)`` and returns (N, D) appearance embeddings of all the frame's detections, passed to the
    tracker (GNN appearance association, or appearance inside JIPDA): e.g. the
    correspondence embedding, ``lambda f, b: embed_boxes(net, f, b, bgr=True)``.
    ``camera_motion_out``, when given, is the camera-motion file written after the run
    (``write_camera_motion``): one line per frame that was given a motion (with ``cmc``, every
    frame from 2 on, a failed estimate as the identity it applied; without, none), so
    ``pedtrack-mot --camera-motion FILE`` or ``SequenceRunner.step`` with
    ``read_camera_motion(FILE, ...)`` replays the run without the frames.

    Returns ``track_sequence``'s dict (frame, ids, boxes (R, 4) left, top, width, height,
    scores, stats); with ``cmc`` also ``camera_motion``: ``{"affines": (F, 2, 3) float64,
    "ok": (F,) bool}``, row k the motion applied before frame k + 1 (row 0: the identity).
    """
    if max_frames is not None and not (isinstance(max_frames, (int, np.integer))
                                       and max_frames >= 0):
        raise ValueError(f"max_frames must be a non-negative integer, got {max_frames!r}")
    seq_dir = Path(seq_dir)
    seqinfo = seq_dir / "seqinfo.ini"
    runner = SequenceRunner(Path(det_path), seqinfo, config, area_from_seqinfo)
    info = read_seqinfo(seqinfo)
    frames = runner.num_frames if max_frames is None else min(max_frames, runner.num_frames)
    cv2 = _cv2() if cmc or embedder is not None else None
    threshold = runner.config.detection.score_threshold
    affine_rows: list[np.ndarray] = []  # grown per frame: nothing allocated per seqLength
    ok_rows: list[bool] = []
    previous = previous_mask = None
    iterator: Any = range(frames)
    if progress:
        from tqdm import tqdm

        iterator = tqdm(iterator, desc=seq_dir.name, unit="frame")
    for k in iterator:
        boxes, scores = runner.next_detections()
        affine_rows.append(_identity())
        ok_rows.append(True)
        embeddings = motion = None
        colour = None
        if embedder is not None:
            colour = _read_image(_frame_path(seq_dir, info, k + 1), cv2, cv2.IMREAD_COLOR)
            embeddings = np.asarray(embedder(colour, boxes), dtype=np.float64)
            if embeddings.ndim != 2 or embeddings.shape[0] != len(boxes):
                raise ValueError(f"embedder must return an (N, D) array for N = {len(boxes)} "
                                 f"boxes, got shape {embeddings.shape}")
        if cmc:
            image = (cv2.cvtColor(colour, cv2.COLOR_BGR2GRAY) if colour is not None
                     else _read_image(_frame_path(seq_dir, info, k + 1), cv2,
                                      cv2.IMREAD_GRAYSCALE))
            image_mask = background_mask(image.shape, boxes[scores >= threshold],
                                         margin=mask_margin)
            if previous is not None:
                estimate = estimate_camera_motion(
                    previous, image, mask=previous_mask, current_mask=image_mask,
                    method=method, max_size=max_size,
                )
                affine_rows[k], ok_rows[k] = estimate.affine, estimate.ok
                motion = estimate.affine
            previous, previous_mask = image, image_mask
        runner.step(camera_motion=motion, embeddings=embeddings)
    affines = np.stack(affine_rows) if affine_rows else np.zeros((0, 2, 3))
    oks = np.array(ok_rows, bool)
    if camera_motion_out is not None:
        applied = np.zeros(frames, bool)
        applied[1:] = cmc
        write_camera_motion(Path(camera_motion_out), affines, applied)
    result: dict[str, Any] = runner.results()
    if cmc:
        result["camera_motion"] = {"affines": affines, "ok": oks}
    return result
