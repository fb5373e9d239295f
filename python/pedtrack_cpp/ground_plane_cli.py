"""The ground-plane parts of the ``pedtrack`` command line (pedtrack_cpp.cli registers them):
``track --calibration FILE [--camera NAME]``, ``eval --ground-plane [--max-dist M] [--plot DIR]``
and ``calibrate --from-gt SEQ_DIR``. The work is in pedtrack_cpp.ground_plane."""

from __future__ import annotations

import argparse
import functools
import sys
from pathlib import Path
from typing import Any

__all__ = ["add_calibrate", "add_ground_eval_flags", "add_ground_track_flags",
           "prepare_ground_track", "run_fused_track", "run_ground_eval"]  # fmt: skip


# ---- pedtrack track --calibration ----------------------------------------------------------


def add_ground_track_flags(parser: argparse.ArgumentParser) -> None:
    group = parser.add_argument_group(
        "ground plane (track in metres; results carry world x, y in columns 8-9)")
    group.add_argument("--calibration", metavar="FILE",
                       help="camera calibration JSON (OpenCV K, dist, R, t per camera, or a "
                       "homography from pedtrack calibrate): foot points are mapped to the "
                       "ground with per-detection covariances, and the default preset becomes "
                       "'ground'")
    group.add_argument("--camera", default="", metavar="NAME",
                       help="camera of the calibration file (default: the first)")
    group.add_argument("--calibration-units", choices=("m", "cm", "mm"), default="mm",
                       help="length unit of the calibration when the file names none "
                       "(default: %(default)s)")
    group.add_argument("--fuse", action="store_true",
                       help="many cameras, one ground plane: SOURCE is a scene folder with one "
                       "MOTChallenge sequence per camera, each named as a camera of "
                       "--calibration (or a folder of such scenes); writes <OUT>/<SCENE>.txt "
                       "(world tracks, one id per person across the cameras) and "
                       "<OUT>/<SCENE>/<camera>.txt (their boxes in each camera)")
    group.add_argument("--plot", metavar="DIR",
                       help="with --fuse: also draw DIR/<SCENE>_birds_eye.png, the tracks and "
                       "each camera's ground footprint from above")


def prepare_ground_track(args: argparse.Namespace) -> None:
    """Read --calibration into ``args.calibration_data`` (None without one) and resolve the
    default preset: 'ground' with a calibration, the first preset otherwise."""
    from ._core import presets, read_calibration

    args.calibration_data = None
    if getattr(args, "calibration", None):
        if args.cmc != "off" or args.embedding:
            raise ValueError("--calibration (ground plane) cannot be combined with --cmc or "
                             "--embedding (image-plane frame loops)")
        args.calibration_data = read_calibration(args.calibration, args.camera,
                                                 args.calibration_units)
    if args.preset is None:
        args.preset = "ground" if args.calibration_data is not None else next(iter(presets()))


# ---- pedtrack track --calibration --fuse -------------------------------------------------------


def _fuse_one(args: argparse.Namespace, scene_dir: Path) -> dict | Exception:
    """One scene's fused tracks (module level, for the process pool and Ray), or its error. The
    configuration is built here, as for single-camera workers (cli._tracking_config)."""
    try:
        from .cli import _tracking_config
        from .fusion import track_scene

        return track_scene(scene_dir, args.calibration, _tracking_config(args), det=args.det,
                           units=args.calibration_units)
    except Exception as err:  # noqa: BLE001 -- re-raised in the driver, in scene order
        return err


def run_fused_track(args: argparse.Namespace) -> int:
    """``pedtrack track SCENE --calibration CAL --fuse``: every scene under SOURCE (fusion.py),
    one unit of work each (--workers, --ray), written in order."""
    from .cli import _check_output_is_no_input, _tracking_config
    from .fusion import camera_footprints, find_scenes, scene_cameras, write_scene_results
    from .mot import results_path
    from .parallel import map_ordered, require_ray

    if not args.calibration:
        raise ValueError("--fuse needs --calibration FILE: the cameras of the scene")
    if args.camera:
        raise ValueError("--fuse tracks every camera of the scene (its sub-folders): "
                         "--camera does not apply")
    if args.cmc != "off" or args.embedding:
        raise ValueError("--fuse cannot be combined with --cmc or --embedding")
    if args.ray is not None:
        if args.workers != 1:
            raise ValueError("--workers and --ray are alternatives: give one of them")
        require_ray()
    _tracking_config(args)  # reject bad settings before any scene is tracked
    scenes = find_scenes(Path(args.input).resolve(), args.calibration, args.calibration_units)
    out = Path(args.out)
    for scene in scenes:  # before anything is written
        inputs = {}
        for name, seq in scene_cameras(scene):
            inputs[f"camera '{name}' detection file"] = seq / "det" / args.det
            inputs[f"camera '{name}' seqinfo.ini"] = seq / "seqinfo.ini"
        for path in [results_path(out, scene.name)] + [
                results_path(out / scene.name, name) for name, _ in scene_cameras(scene)]:
            _check_output_is_no_input(path, inputs)
    worker_args = argparse.Namespace(**{**vars(args), "calibration_data": None})
    outcomes = map_ordered(functools.partial(_fuse_one, worker_args), scenes,
                           workers=args.workers, ray_address=args.ray)
    failed = 0
    reports = []
    for scene in scenes:
        result = next(outcomes)
        if isinstance(result, BaseException):
            if len(scenes) == 1:
                raise result
            print(f"pedtrack track: error: scene '{scene.name}': {result}", file=sys.stderr)
            failed += 1
            continue
        paths = write_scene_results(out, scene.name, result)
        st = result["stats"]
        off = ", ".join(f"{n} {k}" for n, k in st["off_ground"].items())
        print(f"wrote {paths[0]}: {len(result['world']['frame'])} rows, {st['frames']} frames, "
              f"{len(st['cameras'])} cameras, {st['used_detections']} of {st['detections']} "
              f"detections used, {st['births']} tracks born, detections on or above the "
              f"horizon left out: {off}; each camera's boxes in {out / scene.name}")
        if args.plot is not None:
            from .ground_plane import ground_truth_world, plot_birds_eye

            plot_dir = Path(args.plot)
            plot_dir.mkdir(parents=True, exist_ok=True)
            w = result["world"]
            gt_path = scene / "gt" / "gt.txt"
            gt = ground_truth_world(gt_path) if gt_path.is_file() else None
            path = plot_birds_eye(gt, {"id": w["ids"], "world": w["world"]},
                                  plot_dir / f"{scene.name}_birds_eye.png",
                                  title=f"{scene.name}: {len(st['cameras'])} cameras fused",
                                  footprints=camera_footprints(scene, args.calibration,
                                                               args.calibration_units))
            print(f"wrote {path}")
        reports.append(scene)
    if args.eval and reports:
        from .ground_plane import MAX_DIST, evaluate_ground_plane, format_ground_table

        with_gt = [s for s in reports if (s / "gt" / "gt.txt").is_file()]
        if not with_gt:
            print("--eval: no scene has gt/gt.txt")
        for scene in with_gt:
            report = evaluate_ground_plane(scene.parent, out, [scene.name])
            sys.stdout.write(format_ground_table(report, MAX_DIST))
    return 2 if failed else 0


# ---- pedtrack eval --ground-plane ------------------------------------------------------------


def add_ground_eval_flags(parser: argparse.ArgumentParser) -> None:
    from .ground_plane import MAX_DIST

    group = parser.add_argument_group(
        "ground plane (3D: CLEAR MOT and IDF1 on ground distance, py-motmetrics)")
    group.add_argument("--ground-plane", action="store_true",
                       help="match by ground distance of world x, y (gt columns 8-9, result "
                       "columns 8-9) instead of box overlap")
    group.add_argument("--max-dist", type=float, default=MAX_DIST, metavar="M",
                       help="largest ground distance of a match in metres (default: "
                       "%(default)s, the 3DMOT2015 threshold)")
    group.add_argument("--plot", metavar="DIR",
                       help="also draw DIR/<seq>_birds_eye.png: gt and tracked trajectories "
                       "from above")


def run_ground_eval(args: argparse.Namespace) -> int:
    import json

    from .ground_plane import (
        _results_world,
        evaluate_ground_plane,
        format_ground_table,
        ground_truth_world,
        plot_birds_eye,
    )

    report = evaluate_ground_plane(args.gt_split_dir, args.results_dir, args.sequences,
                                   max_dist=args.max_dist)
    sys.stdout.write(format_ground_table(report, args.max_dist))
    if args.out is not None:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        path = out / "metrics_ground_plane.json"
        path.write_text(json.dumps({"max_dist": args.max_dist, "sequences": report}, indent=2))
        print(f"wrote {path}")
    if args.plot is not None:
        plot_dir = Path(args.plot)
        plot_dir.mkdir(parents=True, exist_ok=True)
        for seq in (k for k in report if k != "COMBINED"):
            gt = ground_truth_world(Path(args.gt_split_dir) / seq / "gt" / "gt.txt")
            res = _results_world(Path(args.results_dir) / f"{seq}.txt")
            m = report[seq]
            path = plot_birds_eye(gt, res, plot_dir / f"{seq}_birds_eye.png",
                                  title=f"{seq}: MOTA {m['MOTA']:.1f}, IDF1 {m['IDF1']:.1f} "
                                  f"(ground distance <= {args.max_dist:g} m)")  # fmt: skip
            print(f"wrote {path}")
    return 0


# ---- pedtrack calibrate --from-gt ------------------------------------------------------------


def _run_calibrate(args: argparse.Namespace) -> int:
    from .ground_plane import homography_from_ground_truth, write_homography

    fit = homography_from_ground_truth(args.from_gt)
    px, m = fit["pixels"], fit["metres"]
    print(f"fitted the image-to-ground homography on {fit['rows']} gt rows with world "
          f"coordinates of '{args.from_gt}'")
    print(f"reprojection error, world -> image: median {px['median']:.2f} px, mean "
          f"{px['mean']:.2f} px, max {px['max']:.2f} px")
    print(f"back-projection error, image -> ground: median {m['median']:.3f} m, mean "
          f"{m['mean']:.3f} m, max {m['max']:.3f} m")
    print("homography (image -> ground, metres):")
    for row in fit["homography"]:
        print("  " + "  ".join(f"{v: .9e}" for v in row))
    if args.out is not None:
        out = Path(args.out)
        if out.parent != Path(""):
            out.parent.mkdir(parents=True, exist_ok=True)
        write_homography(out, fit["homography"], fit["area"],
                         extra={"reprojection_px": px, "backprojection_m": m})
        print(f"wrote {out} (homography and area, the convex hull of the gt positions)")
    return 0


def add_calibrate(subparsers: Any) -> None:
    parser = subparsers.add_parser(
        "calibrate",
        help="fit an image-to-ground homography from ground truth with world coordinates",
        description="Fit the image-to-ground homography of a sequence (normalised DLT) from its "
        "gt rows with world coordinates (foot points against world x, y; MOT15 has them for "
        "PETS09-S2L1, TUD-Stadtmitte, ETH-Bahnhof, ETH-Sunnyday), print the reprojection "
        "error and optionally write a calibration file for pedtrack track --calibration.",
    )
    parser.add_argument("--from-gt", required=True, metavar="SEQ_DIR",
                        help="sequence folder with gt/gt.txt")
    parser.add_argument("--out", metavar="FILE",
                        help="write the homography calibration JSON (with the area: the "
                        "convex hull of the gt world positions)")
    parser.set_defaults(run=_run_calibrate)
