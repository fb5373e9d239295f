"""Synthetic detections of real trajectories in real cameras: a multi-camera benchmark scene.

PETS2009 S2L1's ground-truth trajectories (world x, y [m] on the ground plane z = 0, the
3DMOT2015 annotation of MOT15 PETS09-S2L1) are seen through the seven calibrated PETS2009 S2L1
cameras (OpenCV K, dist, R, t; ``pedtrack_cpp.read_calibration``), and a synthetic detector
(``DetectorProfile``) turns each camera's view into a MOTChallenge detection file. Everything
random is drawn from ``numpy.random.Generator`` streams keyed by (seed, view, frame), so a scene
is a pure function of its seed, and a scene with fewer frames or views holds exactly the rows of
the larger one for those frames and views.

Person model. Person ``i`` is a vertical segment from its foot G = (x, y, 0) to its head
(x, y, H_i), with H_i ~ N(1.72, 0.07^2) m clipped to [1.55, 1.90] (one height per person and
seed). Its box in a camera: the foot pixel p_f = pi(G) and head pixel p_h = pi(G + H_i e_z)
through the full camera model pi (below); box height h = v_f - v_h, width
w = 0.4 min(h, 2 f_y H_i / Z_mid) with Z_mid the camera depth of the body's middle: 0.4 h for
everyone in view (there h is at most 1.36 times the fronto-parallel height f_y H_i / Z_mid, the
excess from lens distortion), while a person close below a camera, out of view but occluding,
has a projected height stretched by perspective and distortion up to 1e9 times, not its width.
Bottom centre at p_f: (u_f - w / 2, v_f - h, w, h).

Camera model (OpenCV, as ``pedtrack/geometry/ground_plane.hpp``): X_c = R X + t; x' = X_c / Z_c,
y' = Y_c / Z_c, r^2 = x'^2 + y'^2;
    x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)
    y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'
    (u, v, 1)^T = K (x'', y'', 1)^T.
The radial factor r (1 + k1 r^2 + k2 r^4 + k3 r^6) is increasing only up to the first positive
root r_max of its derivative 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6; beyond it the model folds back
and can put a point far outside the field of view into the image (View_004's k2 = -1.5 gives
r_max = 0.6, its image corners are at r = 0.15). A point is projected only with Z_c > 0 and
r < r_max; a person is in a camera's scene when both its foot and head are.

In view, occlusion. A person is *in view* when its foot pixel lies in the image
[0, W) x [0, H) (a foot outside the image puts no usable ground position in a detection; such a
person is neither detected nor in the view's gt, but still occludes). Depth is the distance
from the camera centre C = -R^T t to the body's middle G + (H_i / 2) e_z. The visible fraction
of person i is
    v_i = |B_i cap I  minus  U_{j : d_j < d_i} B_j| / |B_i|,
the share of its box B_i that lies in the image I and behind no nearer person's box (exact
rectangle areas, by cutting the plane at every box edge). A person is detected with
probability
    P_D(v) = (1 - miss) * clip((v - v_lo) / (v_hi - v_lo), 0, 1),
zero below ``occluded_below`` = v_lo (hidden), the base rate 1 - miss above ``visible_above``
= v_hi, and linear between (partial occlusion raises the miss probability).

Box noise. Each edge of a detected box (left, top, right, bottom) moves by an independent
N(0, (s h)^2) with s = ``box_noise`` (s = ``box_noise`` * 4 for the share ``box_outliers`` of
boxes: a badly localised detection); the box is then clipped to the image. The foot point
((left + right) / 2, bottom) so has standard deviations (s h / sqrt 2, s h).

Clutter. Each frame and view has N ~ Poisson(``clutter_rate``) false boxes, their foot points
uniform over the image's columns and rows [m, H) (m = 8 px, so that a box has height); wherever
the image sees the sky some feet land above the horizon. With probability
``clutter_person_like`` a false box whose foot sees the ground has the size of a 1.72 m person
standing there times exp(N(0, 0.15^2)), at least 16 px (its aspect 0.4 times U(0.7, 1.4)); every
other false box has a height log-uniform in [16 px, 0.6 H] and that aspect.

Scores. A true box scores lo + (hi - lo) Beta(a_t, b_t), a false one lo + (hi - lo)
Beta(a_f, b_f), with (lo, hi) = ``score_range`` (an ACF-like detector's scores are not in
[0, 1]).

Files (``make_multiview_scene``). A scene folder ``<out>/<scene>/`` with a ``seqinfo.ini`` (the
scene), ``gt/gt.txt`` (every PETS09-S2L1 gt row with its world x, y in columns 8-9 and flag 1:
the synthetic detector sees every annotated person, so every one is scored; PETS' own flag is
0 on 174 rows of persons 11, 12 and 16), ``scene.json`` (profile, seed, views, per-view counts)
and one MOTChallenge sequence per camera, named as in the calibration: ``<view>/seqinfo.ini``,
``<view>/det/det.txt`` (frame, -1, left, top, width, height, score, -1, -1, -1) and
``<view>/gt/gt.txt`` (the persons in view: frame, id, true box, 1, x, y, 0).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ._core import read_calibration, read_ground_truth, read_seqinfo

__all__ = [
    "DetectorProfile",
    "PROFILES",
    "SOURCE_SEQUENCE",
    "calibration_cameras",
    "camera_projection",
    "detection_probability",
    "make_multiview_scene",
    "person_boxes",
    "scene_name",
    "visible_fractions",
]

Pathish = str | os.PathLike[str]

#: The MOT15 sequence whose gt trajectories the scenes replay.
SOURCE_SEQUENCE = "PETS09-S2L1"
#: Box width / height of a person (the MOTChallenge pedestrian aspect).
ASPECT = 0.4
#: Box width is ASPECT times at most WIDTH_CAP fronto-parallel heights (module docstring).
WIDTH_CAP = 2.0
#: Person heights [m]: N(mean, sd^2) clipped to [low, high], one per person and seed.
HEIGHT_MEAN, HEIGHT_SD, HEIGHT_RANGE = 1.72, 0.07, (1.55, 1.90)
#: Edge noise multiplier of a badly localised box (DetectorProfile.box_outliers).
OUTLIER_SCALE = 4.0
#: Clutter boxes: smallest foot row [px], log-uniform height range [px, share of image height],
#: log-sd of a person-like false box's size, aspect jitter range.
CLUTTER_TOP_MARGIN = 8.0
CLUTTER_HEIGHT = (16.0, 0.6)
CLUTTER_SIZE_LOG_SD = 0.15
CLUTTER_ASPECT_JITTER = (0.7, 1.4)


@dataclass(frozen=True)
class DetectorProfile:
    """A synthetic detector (the model in the module docstring).

    miss: P(miss) of a fully visible person; occluded_below (v_lo), visible_above (v_hi): the
    visible fractions where P_D(v) starts to rise from 0 and where it reaches 1 - miss;
    box_noise: per-edge standard deviation as a fraction of the box height, box_outliers: the
    share of true boxes with OUTLIER_SCALE times that; clutter_rate: mean false boxes per frame
    and view (Poisson); clutter_person_like: share of false boxes sized as a person at their
    foot; true_score, false_score: Beta (a, b) of true and false boxes' scores, mapped
    linearly onto score_range.
    """

    name: str
    miss: float
    occluded_below: float
    visible_above: float
    box_noise: float
    box_outliers: float
    clutter_rate: float
    clutter_person_like: float
    true_score: tuple[float, float]
    false_score: tuple[float, float]
    score_range: tuple[float, float] = (0.0, 1.0)

    def __post_init__(self) -> None:
        def prob(key: str, closed_top: bool = False) -> None:
            value = getattr(self, key)
            if not (0.0 <= value < 1.0 or (closed_top and value == 1.0)):
                raise ValueError(f"DetectorProfile '{self.name}': {key} must be in [0, "
                                 f"{'1]' if closed_top else '1)'}, got {value}")

        prob("miss", closed_top=True)
        prob("box_outliers", closed_top=True)
        prob("clutter_person_like", closed_top=True)
        if not 0.0 <= self.occluded_below < self.visible_above <= 1.0:
            raise ValueError(f"DetectorProfile '{self.name}': need 0 <= occluded_below < "
                             f"visible_above <= 1, got {self.occluded_below} and "
                             f"{self.visible_above}")  # fmt: skip
        for key in ("box_noise", "clutter_rate"):
            value = getattr(self, key)
            if not (value >= 0.0 and math.isfinite(value)):
                raise ValueError(f"DetectorProfile '{self.name}': {key} must be finite and "
                                 f">= 0, got {value}")  # fmt: skip
        for key in ("true_score", "false_score"):
            a, b = getattr(self, key)
            if not (a > 0 and b > 0 and math.isfinite(a) and math.isfinite(b)):
                raise ValueError(f"DetectorProfile '{self.name}': {key} must be Beta "
                                 f"parameters (a, b) > 0, got {(a, b)}")  # fmt: skip
        lo, hi = self.score_range
        if not (lo < hi and math.isfinite(lo) and math.isfinite(hi)):
            raise ValueError(f"DetectorProfile '{self.name}': score_range must be finite "
                             f"(lo, hi) with lo < hi, got {(lo, hi)}")  # fmt: skip


#: Two detectors that differ in every part of the model. Chosen by hand to resemble what the
#: public detections of MOT15 PETS09-S2L1 look like (not fitted, not tuned on any tracker
#: result): "frcnn-like" a modern CNN (few misses, tight boxes, little clutter, scores near 1
#: for people); "acf-like" an ACF-style sliding-window detector (more misses, losing people
#: earlier behind others, looser boxes with more outliers, 5 times the clutter, scores on ACF's
#: open scale with true and false boxes overlapping).
PROFILES: dict[str, DetectorProfile] = {
    "frcnn-like": DetectorProfile(
        name="frcnn-like", miss=0.05, occluded_below=0.35, visible_above=0.75,
        box_noise=0.02, box_outliers=0.02, clutter_rate=0.3, clutter_person_like=0.8,
        true_score=(20.0, 2.0), false_score=(4.0, 3.0)),
    "acf-like": DetectorProfile(
        name="acf-like", miss=0.15, occluded_below=0.55, visible_above=0.95,
        box_noise=0.05, box_outliers=0.08, clutter_rate=1.5, clutter_person_like=0.5,
        true_score=(4.0, 2.0), false_score=(2.0, 4.0), score_range=(-1.0, 140.0)),
}  # fmt: skip


# ---- geometry --------------------------------------------------------------------------------


def _radial_limit(dist: np.ndarray) -> float:
    """r_max: the first positive root of 1 + 3 k1 r^2 + 5 k2 r^4 + 7 k3 r^6 (inf if none)."""
    k1, k2, k3 = float(dist[0]), float(dist[1]), float(dist[4]) if len(dist) > 4 else 0.0
    roots = np.roots(np.trim_zeros([7.0 * k3, 5.0 * k2, 3.0 * k1, 1.0], "f"))  # in s = r^2
    s = [r.real for r in np.atleast_1d(roots) if abs(r.imag) <= 1e-12 * abs(r) and r.real > 0]
    return math.sqrt(min(s)) if s else math.inf


def camera_projection(camera: Any, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels (N, 2) of world points (N, 3) [m] through a PinholeCamera (the module
    docstring's model) and a mask (N,) of the points it may project: Z_c > 0 and r < r_max.
    Masked-out rows are NaN."""
    x = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    k, dist = np.asarray(camera.K), np.asarray(camera.distortion).ravel()
    xc = x @ np.asarray(camera.R).T + np.asarray(camera.t).ravel()
    ok = xc[:, 2] > 0.0
    z = np.where(ok, xc[:, 2], 1.0)
    xn, yn = xc[:, 0] / z, xc[:, 1] / z
    r2 = xn * xn + yn * yn
    ok &= r2 < _radial_limit(dist) ** 2
    k1, k2, p1, p2 = dist[:4]
    k3 = dist[4] if len(dist) > 4 else 0.0
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = xn * radial + 2.0 * p1 * xn * yn + p2 * (r2 + 2.0 * xn * xn)
    yd = yn * radial + p1 * (r2 + 2.0 * yn * yn) + 2.0 * p2 * xn * yn
    pix = np.column_stack([k[0, 0] * xd + k[0, 1] * yd + k[0, 2], k[1, 1] * yd + k[1, 2]])
    pix[~ok] = np.nan
    return pix, ok


def person_boxes(camera: Any, ground: np.ndarray, heights: np.ndarray) -> dict[str, np.ndarray]:
    """Boxes of persons standing at ground (N, 2) [m] with heights (N,) [m] (module docstring):
    boxes (N, 4) left, top, width, height [px] (NaN where ``ok`` is False), foot (N, 2) [px],
    depth (N,) distance [m] from the camera centre to the body's middle, ok (N,) foot and head
    projectable with the head above the foot."""
    g = np.asarray(ground, dtype=np.float64).reshape(-1, 2)
    hm = np.asarray(heights, dtype=np.float64).reshape(-1)
    zeros = np.zeros(len(g))
    foot, ok_f = camera_projection(camera, np.column_stack([g, zeros]))
    head, ok_h = camera_projection(camera, np.column_stack([g, hm]))
    mid = np.column_stack([g, 0.5 * hm])
    centre = np.asarray(camera.centre).ravel()
    depth = np.linalg.norm(mid - centre, axis=1)
    z_mid = mid @ np.asarray(camera.R)[2] + float(np.asarray(camera.t).ravel()[2])
    with np.errstate(invalid="ignore"):
        h = foot[:, 1] - head[:, 1]
        ok = ok_f & ok_h & (h > 0) & (z_mid > 0)
        h = np.where(ok, h, np.nan)
        front_h = np.asarray(camera.K)[1, 1] * hm / np.where(ok, z_mid, 1.0)
        w = ASPECT * np.minimum(h, WIDTH_CAP * front_h)
    boxes = np.column_stack([foot[:, 0] - 0.5 * w, foot[:, 1] - h, w, h])
    boxes[~ok] = np.nan
    return {"boxes": boxes, "foot": foot, "depth": depth, "ok": ok}


def _uncovered_area(box: np.ndarray, covers: np.ndarray) -> float:
    """Area of the rectangle box (x0, y0, x1, y1) outside the union of covers (K, 4) of the same
    form: the plane cut at every edge inside box into cells, each wholly in or out of a cover;
    the area of the cells whose centre no cover holds (exact)."""
    x0, y0, x1, y1 = box
    if not (x1 > x0 and y1 > y0):
        return 0.0
    if len(covers) == 0:
        return float((x1 - x0) * (y1 - y0))
    xs = np.unique(np.clip(np.concatenate([[x0, x1], covers[:, 0], covers[:, 2]]), x0, x1))
    ys = np.unique(np.clip(np.concatenate([[y0, y1], covers[:, 1], covers[:, 3]]), y0, y1))
    cx, cy = 0.5 * (xs[1:] + xs[:-1]), 0.5 * (ys[1:] + ys[:-1])
    inside = ((covers[:, 0, None, None] <= cx[None, :, None])
              & (cx[None, :, None] < covers[:, 2, None, None])
              & (covers[:, 1, None, None] <= cy[None, None, :])
              & (cy[None, None, :] < covers[:, 3, None, None])).any(axis=0)  # fmt: skip
    cell = np.diff(xs)[:, None] * np.diff(ys)[None, :]
    return float(cell[~inside].sum())


def visible_fractions(boxes: np.ndarray, depth: np.ndarray, width: float,
                      height: float) -> np.ndarray:
    """v_i (N,): the share of box i (N, 4: left, top, width, height) that lies in the image
    [0, width) x [0, height) and outside every box of smaller depth (module docstring). Boxes
    with a NaN are neither seen nor occlude (v = 0)."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    d = np.asarray(depth, dtype=np.float64).reshape(-1)
    ok = np.isfinite(b).all(axis=1)
    xyxy = np.column_stack([b[:, 0], b[:, 1], b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]])
    clipped = np.column_stack([np.clip(xyxy[:, 0], 0, width), np.clip(xyxy[:, 1], 0, height),
                               np.clip(xyxy[:, 2], 0, width), np.clip(xyxy[:, 3], 0, height)])
    out = np.zeros(len(b))
    for i in np.flatnonzero(ok):
        area = b[i, 2] * b[i, 3]
        if not area > 0:
            continue
        c = clipped[i]
        near = ok & (d < d[i])
        near &= (clipped[:, 0] < c[2]) & (clipped[:, 2] > c[0])
        near &= (clipped[:, 1] < c[3]) & (clipped[:, 3] > c[1])
        out[i] = _uncovered_area(c, clipped[near]) / area
    return out


def detection_probability(profile: DetectorProfile, visible: np.ndarray) -> np.ndarray:
    """P_D(v) = (1 - miss) clip((v - v_lo) / (v_hi - v_lo), 0, 1) (module docstring)."""
    v = np.asarray(visible, dtype=np.float64)
    ramp = (v - profile.occluded_below) / (profile.visible_above - profile.occluded_below)
    return (1.0 - profile.miss) * np.clip(ramp, 0.0, 1.0)


# ---- the detector ----------------------------------------------------------------------------


def _scores(rng: np.random.Generator, ab: tuple[float, float], lohi: tuple[float, float],
            n: int) -> np.ndarray:
    lo, hi = lohi
    return lo + (hi - lo) * rng.beta(ab[0], ab[1], n)


def _clip_ltrb(ltrb: np.ndarray, width: float, height: float) -> np.ndarray:
    return np.column_stack([np.clip(ltrb[:, 0], 0, width), np.clip(ltrb[:, 1], 0, height),
                            np.clip(ltrb[:, 2], 0, width), np.clip(ltrb[:, 3], 0, height)])


def _true_detections(rng: np.random.Generator, profile: DetectorProfile, boxes: np.ndarray,
                     p_detect: np.ndarray, width: float, height: float) -> np.ndarray:
    """(M, 5) left, top, width, height, score of the detected persons' noisy, clipped boxes."""
    hit = rng.random(len(boxes)) < p_detect
    b = boxes[hit]
    s = np.where(rng.random(len(b)) < profile.box_outliers, OUTLIER_SCALE, 1.0)
    noise = rng.normal(size=(len(b), 4)) * (profile.box_noise * s * b[:, 3])[:, None]
    ltrb = np.column_stack([b[:, 0], b[:, 1], b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]]) + noise
    ltrb = _clip_ltrb(np.column_stack([np.minimum(ltrb[:, 0], ltrb[:, 2]),
                                       np.minimum(ltrb[:, 1], ltrb[:, 3]),
                                       np.maximum(ltrb[:, 0], ltrb[:, 2]),
                                       np.maximum(ltrb[:, 1], ltrb[:, 3])]), width, height)
    scores = _scores(rng, profile.true_score, profile.score_range, len(b))
    keep = (ltrb[:, 2] - ltrb[:, 0] >= 1.0) & (ltrb[:, 3] - ltrb[:, 1] >= 1.0)  # a box at all
    ltrb, scores = ltrb[keep], scores[keep]
    return np.column_stack([ltrb[:, :2], ltrb[:, 2:] - ltrb[:, :2], scores])


def _clutter(rng: np.random.Generator, profile: DetectorProfile, plane: Any, width: float,
             height: float) -> np.ndarray:
    """(N, 5) left, top, width, height, score of one frame's false boxes (module docstring)."""
    n = int(rng.poisson(profile.clutter_rate))
    foot = np.column_stack([rng.uniform(0.0, width, n),
                            rng.uniform(CLUTTER_TOP_MARGIN, height, n)])
    person_like = rng.random(n) < profile.clutter_person_like
    lo, hi_share = CLUTTER_HEIGHT
    h = np.exp(rng.uniform(math.log(lo), math.log(hi_share * height), n))
    jitter = np.exp(rng.normal(0.0, CLUTTER_SIZE_LOG_SD, n))
    aspect = ASPECT * rng.uniform(*CLUTTER_ASPECT_JITTER, n)
    scores = _scores(rng, profile.false_score, profile.score_range, n)
    if n:
        ground_seen = plane.sees_ground(foot)
        sized = person_like & ground_seen
        if sized.any():
            g = plane.to_ground(foot[sized])
            p = person_boxes(plane.camera, g, np.full(len(g), HEIGHT_MEAN))
            ph = p["boxes"][:, 3] * jitter[sized]
            h[sized] = np.where(np.isfinite(ph), np.maximum(ph, lo), h[sized])
    w = aspect * h
    ltrb = _clip_ltrb(np.column_stack([foot[:, 0] - 0.5 * w, foot[:, 1] - h,
                                       foot[:, 0] + 0.5 * w, foot[:, 1]]), width, height)
    return np.column_stack([ltrb[:, :2], ltrb[:, 2:] - ltrb[:, :2], scores])


# ---- scene files -----------------------------------------------------------------------------


def calibration_cameras(path: Pathish) -> list[str]:
    """The camera names of a calibration JSON file (its top-level objects with a "K"), in file
    order. ValueError when there is none."""
    doc = json.loads(Path(path).read_text())
    names = [k for k, v in doc.items() if isinstance(v, dict) and "K" in v] \
        if isinstance(doc, dict) else []  # fmt: skip
    if not names:
        raise ValueError(f"'{path}' names no camera (top-level objects with K, dist, R, t)")
    return names


def scene_name(profile: DetectorProfile, seed: int) -> str:
    """The scene folder's name: ``PETS09-S2L1-<profile>-seed<seed>``."""
    return f"{SOURCE_SEQUENCE}-{profile.name}-seed{seed}"


def _seqinfo_text(name: str, info: dict, frames: int) -> str:
    return (f"[Sequence]\nname={name}\nimDir={info['im_dir']}\n"
            f"frameRate={info['frame_rate']:g}\nseqLength={frames}\n"
            f"imWidth={info['im_width']}\nimHeight={info['im_height']}\n"
            f"imExt={info['im_ext']}\n")  # fmt: skip


def _write_rows(path: Path, lines: list[str]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("".join(lines))


def _person_heights(ids: np.ndarray, seed: int) -> dict[int, float]:
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0,)))
    uniq = np.unique(ids)
    h = np.clip(rng.normal(HEIGHT_MEAN, HEIGHT_SD, len(uniq)), *HEIGHT_RANGE)
    return dict(zip(uniq.tolist(), h.tolist()))


@dataclass
class _ViewCounts:
    in_view: int = 0
    detected: int = 0
    hidden: int = 0  # in view with P_D = 0 (visible fraction below occluded_below)
    clutter: int = 0
    clutter_above_horizon: int = 0
    frames_with_boxes: int = 0


def make_multiview_scene(out_dir: Pathish, *, data_dir: Pathish,
                         profile: DetectorProfile | str, seed: int,
                         views: list[str] | None = None, frames: int | None = None) -> Path:
    """Write the scene ``<out_dir>/<scene_name(profile, seed)>/`` (module docstring) from
    ``<data_dir>/MOT15/train/PETS09-S2L1`` and ``<data_dir>/calibration/PETS09-S2L1/
    calibration.json`` and return its path. ``views``: camera names (default: every camera of
    the calibration, in file order); ``frames``: the first N frames (default: all).
    Deterministic in ``seed``; an existing scene folder is overwritten file by file."""
    if isinstance(profile, str):
        if profile not in PROFILES:
            raise ValueError(f"unknown detector profile '{profile}'; known: "
                             f"{', '.join(PROFILES)}")  # fmt: skip
        profile = PROFILES[profile]
    data = Path(data_dir)
    seq = data / "MOT15" / "train" / SOURCE_SEQUENCE
    cal_path = data / "calibration" / SOURCE_SEQUENCE / "calibration.json"
    for p in (seq / "seqinfo.ini", seq / "gt" / "gt.txt", cal_path):
        if not p.is_file():
            raise FileNotFoundError(f"'{p}' does not exist (data_dir '{data}')")
    info = read_seqinfo(seq / "seqinfo.ini")
    n_frames = info["seq_length"] if frames is None else int(frames)
    if not 1 <= n_frames <= info["seq_length"]:
        raise ValueError(f"frames must be in [1, {info['seq_length']}] ({seq}), got {frames}")
    cameras = calibration_cameras(cal_path)
    views = list(cameras if views is None else views)
    for v in views:
        if v not in cameras:
            raise ValueError(f"camera '{v}' is not in '{cal_path}'; it has "
                             f"{', '.join(cameras)}")  # fmt: skip
    if len(set(views)) != len(views) or not views:
        raise ValueError(f"views must be distinct camera names, at least one, got {views}")
    width, height = float(info["im_width"]), float(info["im_height"])

    gt = read_ground_truth(seq / "gt" / "gt.txt")
    if gt["world"].shape[1] < 2 or np.all(gt["world"][:, :2] == -1.0, axis=1).any():
        raise ValueError(f"'{seq / 'gt' / 'gt.txt'}' must give world x, y on every row")
    heights_by_id = _person_heights(gt["id"], seed)
    keep = gt["frame"] <= n_frames
    frame, ids = gt["frame"][keep], gt["id"][keep]
    world, gt_boxes = gt["world"][keep, :2], gt["boxes"][keep]
    heights = np.array([heights_by_id[i] for i in ids.tolist()])

    scene = Path(out_dir) / scene_name(profile, seed)
    scene.mkdir(parents=True, exist_ok=True)
    (scene / "seqinfo.ini").write_text(_seqinfo_text(scene.name, info, n_frames))
    _write_rows(scene / "gt" / "gt.txt", [
        f"{f},{i},{b[0]:.3f},{b[1]:.3f},{b[2]:.3f},{b[3]:.3f},1,{w[0]:.6f},{w[1]:.6f},0\n"
        for f, i, b, w in zip(frame.tolist(), ids.tolist(), gt_boxes, world)])

    counts: dict[str, dict] = {}
    for view in views:
        k = cameras.index(view)  # the stream key: independent of which other views are made
        plane = read_calibration(cal_path, view).plane
        p = person_boxes(plane.camera, world, heights)
        foot = p["foot"]
        with np.errstate(invalid="ignore"):
            in_view = p["ok"] & (foot[:, 0] >= 0) & (foot[:, 0] < width) & \
                (foot[:, 1] >= 0) & (foot[:, 1] < height)  # fmt: skip
        c = _ViewCounts()
        det_lines, gt_lines = [], []
        for f in range(1, n_frames + 1):
            rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(1, k, f)))
            rows = np.flatnonzero(frame == f)
            vis = visible_fractions(p["boxes"][rows], p["depth"][rows], width, height)
            shown = in_view[rows]
            pd = np.where(shown, detection_probability(profile, vis), 0.0)
            c.in_view += int(shown.sum())
            c.hidden += int((shown & (pd == 0.0)).sum())
            boxes = np.nan_to_num(p["boxes"][rows])  # rows with pd = 0 are never drawn
            true = _true_detections(rng, profile, boxes, pd, width, height)
            false = _clutter(rng, profile, plane, width, height)
            c.detected += len(true)
            c.clutter += len(false)
            if len(false):
                feet = np.column_stack([false[:, 0] + 0.5 * false[:, 2],
                                        false[:, 1] + false[:, 3]])
                c.clutter_above_horizon += int((~plane.sees_ground(feet)).sum())
            both = np.vstack([true, false])
            c.frames_with_boxes += int(len(both) > 0)
            det_lines += [f"{f},-1,{b[0]:.3f},{b[1]:.3f},{b[2]:.3f},{b[3]:.3f},{b[4]:.5f},"
                          "-1,-1,-1\n" for b in both]
            for r in rows[shown]:
                b, w = p["boxes"][r], world[r]
                gt_lines.append(f"{f},{ids[r]},{b[0]:.3f},{b[1]:.3f},{b[2]:.3f},{b[3]:.3f},1,"
                                f"{w[0]:.6f},{w[1]:.6f},0\n")
        vdir = scene / view
        vdir.mkdir(parents=True, exist_ok=True)
        (vdir / "seqinfo.ini").write_text(_seqinfo_text(view, info, n_frames))
        _write_rows(vdir / "det" / "det.txt", det_lines)
        _write_rows(vdir / "gt" / "gt.txt", gt_lines)
        counts[view] = asdict(c)

    meta = {"scene": scene.name, "source": SOURCE_SEQUENCE, "seed": seed, "frames": n_frames,
            "views": views, "profile": asdict(profile), "counts": counts,
            "person_heights_m": {str(i): round(h, 4) for i, h in heights_by_id.items()}}
    (scene / "scene.json").write_text(json.dumps(meta, indent=2) + "\n")
    return scene
