"""Many calibrated cameras, one ground plane: ``pedtrack track SCENE --calibration CAL --fuse``.

A scene folder holds one MOTChallenge sequence per camera (``<SCENE>/<camera>/seqinfo.ini`` and
``det/det.txt``), each named as a camera of the calibration file. The cameras are synchronised
by frame number when their frame rates agree, else by time stamp ((frame - 1) / frameRate): each
fused step takes the cameras that have a frame at that time, and a camera without one is no
evidence (pedtrack/runtime/fusion.hpp). The engine is ``FusedTracker`` (C++): one JIPDA tracker on the
ground, each camera's foot points measurements with that camera's covariances, P_D (field of
view, occlusion by nearer tracks in that view, learned base rate) and clutter density.

Outputs: ``<out>/<SCENE>.txt``, the world tracks (MOTChallenge rows, world x, y in columns 8-9;
the box columns hold the box of a camera that detected the track in that frame, else of one that
sees it), scored by ``pedtrack eval --ground-plane`` against ``<SCENE>/gt/gt.txt``; and
``<out>/<SCENE>/<camera>.txt``, each camera's boxes of the same tracks with the same ids.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["camera_footprint", "camera_footprints", "find_scenes", "read_scene", "scene_cameras",
           "track_scene", "write_scene_results"]

Pathish = str | os.PathLike[str]


def _camera_dirs(folder: Path, calibration: Pathish, units: str) -> list[tuple[str, Path, Any]]:
    """(name, sequence folder, Calibration) of each sub-folder of `folder` that is a sequence
    (has seqinfo.ini); each must name a camera of the calibration."""
    from ._core import read_calibration

    return [(name, seq, read_calibration(calibration, name, units))
            for name, seq in scene_cameras(folder)]


def scene_cameras(scene_dir: Pathish) -> list[tuple[str, Path]]:
    """(name, folder) of each camera sequence of a scene folder, sorted by name."""
    return [(p.name, p) for p in sorted(Path(scene_dir).iterdir()) if _is_sequence(p)]


def _is_sequence(folder: Path) -> bool:
    """A MOTChallenge sequence folder: seqinfo.ini and no sequence folders inside (a scene
    folder may have its own seqinfo.ini, beside its camera folders)."""
    return (folder.is_dir() and (folder / "seqinfo.ini").is_file()
            and not any((q / "seqinfo.ini").is_file() for q in folder.iterdir() if q.is_dir()))


def find_scenes(root: Pathish, calibration: Pathish, units: str = "mm") -> list[Path]:
    """The scene folders under `root`: `root` itself when its sub-folders are camera sequences,
    else each sub-folder that holds camera sequences. Raises ValueError when there is none, or
    when a sequence folder names no camera of the calibration."""
    root = Path(root)
    if not root.is_dir():
        raise FileNotFoundError(f"--fuse: scene folder '{root}' does not exist")
    if any(_is_sequence(p) for p in root.iterdir()):
        return [root]
    scenes = sorted(p for p in root.iterdir()
                    if p.is_dir() and any(_is_sequence(q) for q in p.iterdir()))
    if not scenes:
        raise ValueError(f"--fuse: '{root}' holds no scene: a scene is a folder with one "
                         "MOTChallenge sequence (seqinfo.ini, det/) per camera, named as in "
                         f"the calibration '{calibration}'")
    return scenes


def read_scene(scene_dir: Pathish, calibration: Pathish, *, det: str = "det.txt",
               units: str = "mm") -> dict:
    """The cameras of a scene folder: ``cameras`` (FusedCamera list, sorted by name),
    ``detections`` ({name: read_detections table}) and ``seqinfo`` ({name: dict})."""
    from . import read_detections
    from ._core import FusedCamera, read_seqinfo

    scene_dir = Path(scene_dir)
    dirs = _camera_dirs(scene_dir, calibration, units)
    if not dirs:
        raise ValueError(f"--fuse: scene '{scene_dir}' has no camera folder (a sub-folder with "
                         "seqinfo.ini named as a camera of the calibration)")
    cameras, detections, infos = [], {}, {}
    for name, seq, cal in dirs:
        info = read_seqinfo(seq / "seqinfo.ini")
        path = seq / "det" / det
        if not path.is_file():
            raise FileNotFoundError(f"scene '{scene_dir.name}', camera '{name}': '{path}' does "
                                    "not exist")
        cameras.append(FusedCamera(name, cal.plane, float(info["im_width"]),
                                   float(info["im_height"])))
        detections[name] = read_detections(path)
        infos[name] = info
    return {"cameras": cameras, "detections": detections, "seqinfo": infos}


def _timeline(infos: dict[str, dict], detections: dict[str, dict]) -> list[tuple[int, float,
                                                                                  list[str]]]:
    """(output frame, time [s], cameras with a frame then) of each fused step. One frame rate:
    frame numbers 1..max seqLength (every camera at each). Several: the union of the cameras'
    frame times (frame - 1) / rate, numbered 1.. in time order."""
    rates = {name: float(info["frame_rate"]) for name, info in infos.items()}
    lengths = {}
    for name, info in infos.items():
        last = int(detections[name]["frame"].max()) if len(detections[name]["frame"]) else 0
        lengths[name] = max(int(info["seq_length"] or 0), last)
    if len(set(rates.values())) == 1:
        rate = next(iter(rates.values()))
        n = max(lengths.values())
        return [(f, (f - 1) / rate,
                 [c for c in infos if f <= lengths[c]]) for f in range(1, n + 1)]
    times: dict[float, list[str]] = {}
    for name in infos:
        for f in range(1, lengths[name] + 1):
            t = round((f - 1) / rates[name], 9)
            times.setdefault(t, []).append(name)
    return [(k + 1, t, sorted(times[t])) for k, t in enumerate(sorted(times))]


def track_scene(scene_dir: Pathish, calibration: Pathish, config: Any = None, *,
                det: str = "det.txt", units: str = "mm", noise: Any = None) -> dict:
    """Track one scene with FusedTracker. `config`: a TrackerConfig (default: preset
    'ground'); its default_dt becomes 1 / the first camera's frame rate. Returns ``world``
    (frame, ids, boxes (N, 4) left, top, width, height, scores, world (N, 2)), ``cameras``
    ({name: frame, ids, boxes, scores} of each camera's view of the reported tracks) and
    ``stats`` (frames, detections, used_detections, births, off_ground per camera)."""
    from ._core import FootPointNoise, FusedTracker, frame_ranges, preset_config

    scene = read_scene(scene_dir, calibration, det=det, units=units)
    names = [c.name for c in scene["cameras"]]
    if config is None:
        config = preset_config("ground")
    config.default_dt = 1.0 / float(scene["seqinfo"][names[0]]["frame_rate"])
    config.validate()
    tracker = FusedTracker(config, scene["cameras"], noise if noise is not None
                           else FootPointNoise())
    order, ranges = {}, {}  # per camera: rows in frame order, and each frame's [begin, end)
    for name in names:
        frame = scene["detections"][name]["frame"]
        order[name] = np.argsort(frame, kind="stable")
        ranges[name] = frame_ranges(frame[order[name]])
    world = {k: [] for k in ("frame", "ids", "boxes", "scores", "world")}
    views = {n: {k: [] for k in ("frame", "ids", "boxes", "scores")} for n in names}
    stats = {"frames": 0, "detections": 0, "used_detections": 0, "births": 0,
             "off_ground": dict.fromkeys(names, 0)}
    rates = {n: float(scene["seqinfo"][n]["frame_rate"]) for n in names}
    empty_boxes, empty_scores = np.zeros((0, 4)), np.zeros(0)
    for out_frame, t, present in _timeline(scene["seqinfo"], scene["detections"]):
        frames = {}
        for name in present:
            cam_frame = int(round(t * rates[name])) + 1
            if cam_frame > len(ranges[name]) or ranges[name][cam_frame - 1, 0] == \
                    ranges[name][cam_frame - 1, 1]:
                frames[name] = (empty_boxes, empty_scores)
                continue
            begin, end = ranges[name][cam_frame - 1]
            rows = order[name][begin:end]
            d = scene["detections"][name]
            b = d["boxes"][rows]
            frames[name] = (np.c_[b[:, :2], b[:, :2] + b[:, 2:]], d["scores"][rows])
            stats["detections"] += len(rows)
        res = tracker.step(frames, t)
        stats["frames"] += 1
        stats["used_detections"] += res.used_detections
        stats["births"] += len(res.births)
        keep = np.asarray(res.reported, dtype=bool)
        ids, pos, conf = np.asarray(res.ids)[keep], res.positions[keep], res.existence[keep]
        cams = res.cameras
        box = np.full((len(ids), 4), np.nan)
        for c, name in enumerate(names):  # a detecting camera's box first, then a seeing one's
            stats["off_ground"][name] += cams[c].off_ground
            det_rows = np.asarray(cams[c].detection)[keep]
            b = cams[c].boxes[keep]
            fill = np.isnan(box[:, 0]) & (det_rows >= 0)
            box[fill] = b[fill]
            seen = np.isfinite(b[:, 0])
            if seen.any():
                v = views[name]
                v["frame"].append(np.full(int(seen.sum()), out_frame))
                v["ids"].append(ids[seen])
                v["boxes"].append(np.c_[b[seen, :2], b[seen, 2:] - b[seen, :2]])
                v["scores"].append(conf[seen])
        for c in range(len(names)):
            b = cams[c].boxes[keep]
            fill = np.isnan(box[:, 0]) & np.isfinite(b[:, 0])
            box[fill] = b[fill]
        ltwh = np.c_[box[:, :2], box[:, 2:] - box[:, :2]]
        ltwh[np.isnan(box[:, 0])] = (-1.0, -1.0, -1.0, -1.0)  # seen by no camera: no box
        world["frame"].append(np.full(len(ids), out_frame))
        world["ids"].append(ids)
        world["boxes"].append(ltwh)
        world["scores"].append(conf)
        world["world"].append(pos)

    def cat(parts: list, shape: tuple, dtype: Any = float) -> np.ndarray:
        return np.concatenate(parts).astype(dtype) if parts else np.zeros(shape, dtype)

    out_world = {"frame": cat(world["frame"], (0,), np.int64),
                 "ids": cat(world["ids"], (0,), np.int64),
                 "boxes": cat(world["boxes"], (0, 4)), "scores": cat(world["scores"], (0,)),
                 "world": cat(world["world"], (0, 2))}
    out_views = {n: {"frame": cat(v["frame"], (0,), np.int64), "ids": cat(v["ids"], (0,), np.int64),
                     "boxes": cat(v["boxes"], (0, 4)), "scores": cat(v["scores"], (0,))}
                 for n, v in views.items()}
    stats["cameras"] = names
    stats["areas"] = dict(zip(names, tracker.camera_areas))
    return {"world": out_world, "cameras": out_views, "stats": stats}


def write_scene_results(out: Pathish, scene: str, result: dict) -> list[Path]:
    """Write ``<out>/<scene>.txt`` (world tracks) and ``<out>/<scene>/<camera>.txt`` (each
    camera's boxes); returns the paths, the world file first."""
    from .mot import write_sequence_results

    w = result["world"]
    paths = [write_sequence_results(out, scene, w["frame"], w["ids"], w["boxes"], w["scores"],
                                    w["world"])]
    for name, v in result["cameras"].items():
        paths.append(write_sequence_results(Path(out) / scene, name, v["frame"], v["ids"],
                                            v["boxes"], v["scores"]))
    return paths


def camera_footprint(plane: Any, width: float, height: float, *, max_range: float | None = None,
                     samples: int = 64) -> np.ndarray:
    """(K, 2) ground polygon [m] of what a camera sees, for plots: the image border's pixels
    that see the ground, mapped to it, each at most `max_range` from the camera's ground point
    (the ground near the horizon is unbounded; default: twice the distance of the ground seen
    at the image centre, at least 40 m). Empty when no border pixel sees the ground."""
    t = np.linspace(0.0, 1.0, samples, endpoint=False)
    border = np.vstack([np.c_[t * width, np.zeros_like(t)],
                        np.c_[np.full_like(t, width), t * height],
                        np.c_[width - t * width, np.full_like(t, height)],
                        np.c_[np.zeros_like(t), height - t * height]])
    # the part of the image below the horizon: pull sky pixels down their column to the
    # first row that sees the ground
    rows = []
    for u, v in border:
        for vv in np.linspace(v, height, 48):
            if plane.sees_ground(np.array([[u, vv]]))[0]:
                rows.append((u, vv))
                break
    if not rows:
        return np.zeros((0, 2))
    ground = plane.to_ground(np.array(rows))
    if plane.has_camera:
        centre = np.asarray(plane.camera.centre)[:2]
    else:
        centre = ground.mean(axis=0)
    if max_range is None:
        max_range = 40.0
        middle = np.array([[0.5 * width, 0.5 * height]])
        if plane.sees_ground(middle)[0]:
            max_range = max(max_range, 2.0 * float(np.linalg.norm(plane.to_ground(middle)[0] -
                                                                  centre)))
    d = ground - centre
    r = np.linalg.norm(d, axis=1, keepdims=True)
    return centre + d * np.minimum(1.0, max_range / np.maximum(r, 1e-9))


def camera_footprints(scene_dir: Pathish, calibration: Pathish,
                      units: str = "mm") -> dict[str, np.ndarray]:
    """{camera: camera_footprint} of every camera of a scene folder."""
    from ._core import read_seqinfo

    out = {}
    for name, seq, cal in _camera_dirs(Path(scene_dir), calibration, units):
        info = read_seqinfo(seq / "seqinfo.ini")
        out[name] = camera_footprint(cal.plane, float(info["im_width"]), float(info["im_height"]))
    return out
