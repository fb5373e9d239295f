"""The ``pedtrack`` command line.

``pedtrack <command> ...``: each command is a subparser added by a *registrar*, a function
``add_subcommands(subparsers)`` that calls ``subparsers.add_parser(...)`` and sets the handler
with ``parser.set_defaults(run=handler)``, where ``handler(args: argparse.Namespace) -> int``.
The built-in registrars are listed in ``_REGISTRARS``; the optional modules in
``OPTIONAL_REGISTRAR_MODULES`` (the Torch models' commands) are imported only when the parser is
built, and skipped silently when they do not exist.

Commands: ``eval`` (TrackEval metrics of result files; ``--ground-plane``: CLEAR MOT and IDF1 on
ground distance), ``track`` (MOTChallenge sequences through the C++ sequence runner, the same run
as the ``pedtrack-mot`` executable; ``--calibration``: on the ground plane; videos, image folders,
cameras, the detector and overlay videos through ``pedtrack_cpp.pipeline_cli``), ``demo`` (a
synthetic scene tracked by JIPDA and GNN, evaluated and drawn; see ``pedtrack_cpp.demo``) and
``calibrate`` (an image-to-ground homography from ground truth; see
``pedtrack_cpp.ground_plane_cli``).

Exit codes: 0 on success, 2 for a usage error or bad input (a ``ValueError`` or ``OSError`` from
the engine, e.g. a malformed file, or a missing optional dependency), printed as one line on
stderr.
"""

from __future__ import annotations

import argparse
import functools
import importlib
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NoReturn

__all__ = ["OPTIONAL_REGISTRAR_MODULES", "apply_override", "build_parser", "main"]

Registrar = Callable[[Any], None]

#: Modules with an ``add_subcommands(subparsers)`` that register further commands when present.
OPTIONAL_REGISTRAR_MODULES = ("pedtrack_cpp.models.cli",)


class _UsageError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors become one line on stderr and exit code 2 (from main)."""

    #: names of the registered commands (set by build_parser on the top-level parser)
    commands: tuple[str, ...] = ()

    def error(self, message: str) -> NoReturn:
        raise _UsageError(f"{self.prog}: error: {message}")


# ---- pedtrack eval ------------------------------------------------------------------------


def _run_eval(args: argparse.Namespace) -> int:
    if args.ground_plane:
        from .ground_plane_cli import run_ground_eval

        return run_ground_eval(args)
    from .evaluation import evaluate, format_table, write_report

    report = evaluate(
        args.gt_split_dir,
        args.results_dir,
        sequences=args.sequences,
        benchmark=args.benchmark,
        metrics=args.metrics,
    )
    sys.stdout.write(format_table(report))
    if args.out is not None:
        csv_path, json_path = write_report(report, args.out)
        print(f"wrote {csv_path} and {json_path}")
    return 0


def _add_eval(subparsers: Any) -> None:
    from .evaluation import BENCHMARKS, METRIC_FAMILIES

    parser = subparsers.add_parser(
        "eval",
        help="evaluate MOTChallenge results against ground truth (TrackEval)",
        description="Evaluate MOTChallenge result files <RESULTS_DIR>/<seq>.txt against the "
        "ground truth <GT_SPLIT_DIR>/<seq>/gt/gt.txt with TrackEval (HOTA, CLEAR, Identity) and "
        "print one row per sequence and a COMBINED row.",
    )
    inputs = parser.add_argument_group("inputs")
    inputs.add_argument("gt_split_dir", metavar="GT_SPLIT_DIR",
                        help="split folder with <seq>/gt/gt.txt and <seq>/seqinfo.ini, or one "
                        "sequence folder")
    inputs.add_argument("results_dir", metavar="RESULTS_DIR",
                        help="folder with one result file <seq>.txt per sequence")
    inputs.add_argument("--sequences", nargs="+", metavar="SEQ",
                        help="sequences to evaluate (default: every sequence with gt, each of "
                        "which must have results; the error names those without)")
    inputs.add_argument("--benchmark", choices=BENCHMARKS,
                        help="TrackEval's benchmark rules (default: MOT15 for 10-field ground "
                        "truth, MOT17 for 9-field ground truth with classes)")
    inputs.add_argument("--metrics", nargs="+", choices=tuple(METRIC_FAMILIES),
                        default=list(METRIC_FAMILIES), metavar="FAMILY",
                        help=f"metric families (default: all of {', '.join(METRIC_FAMILIES)})")
    output = parser.add_argument_group("output")
    output.add_argument("--out", metavar="DIR",
                        help="also write DIR/metrics.csv and DIR/metrics.json")
    from .ground_plane_cli import add_ground_eval_flags

    add_ground_eval_flags(parser)
    parser.set_defaults(run=_run_eval)


# ---- pedtrack track -----------------------------------------------------------------------


def apply_override(config: Any, item: str) -> None:
    """Set one ``KEY=VALUE`` on a TrackerConfig in place: ``jipda.p_detect=0.8``,
    ``method=gnn``, ``report.only_confirmed=false`` (``jipda.p-detect=0.8`` alike), through
    ``TrackerConfig.set`` (the C++ schema parses the text by the field's type; ranges are
    checked by ``validate()``; an unknown key names the closest few).
    Raises ``ValueError`` for a malformed item, an unknown key or a value of the wrong type."""
    key, sep, text = item.partition("=")
    if not sep or not key.strip():
        raise ValueError(f"--set expects KEY=VALUE, got '{item}'")
    config.set(key.strip(), text)


def _tracking_config(args: argparse.Namespace, seqinfo: Any = None) -> Any:
    """The preset, then (with a seqinfo.ini) its image area and frame interval, then the
    command line's settings, in the same order as pedtrack-mot; validated."""
    from ._core import config_for_sequence, preset_config

    config = preset_config(args.preset)
    if seqinfo is not None and getattr(args, "calibration_data", None) is not None:
        from ._core import config_for_ground_plane

        config = config_for_ground_plane(config, seqinfo, args.calibration_data)
    elif seqinfo is not None:
        config = config_for_sequence(config, seqinfo)
    if args.tracker is not None:
        config.set("method", args.tracker)
    if args.score_threshold is not None:
        config.set("detection.score_threshold", args.score_threshold)  # exact: a float's repr
    for item in args.set:
        apply_override(config, item)
    config.validate()
    return config


def _sequence_dirs(root: Path) -> list[Path]:
    from .mot import find_sequences

    if (root / "seqinfo.ini").is_file():
        return [root]
    names = find_sequences(root)
    if not names:
        raise ValueError(f"'{root}' is neither a sequence folder (no seqinfo.ini) nor a split "
                         "folder with sequences")  # fmt: skip
    return [root / name for name in names]


def _progress(items: list[Path]) -> Any:
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is in the eval extra; without it there is no bar
        return items
    return tqdm(items, desc="pedtrack track", unit="seq", disable=None, leave=False)


def _embedder(checkpoint: str) -> Any:
    """embedder(frame_bgr, boxes_xyxy) -> (N, D) embeddings of a correspondence checkpoint."""
    from .models import embed_boxes, embedding_from_checkpoint

    net = embedding_from_checkpoint(checkpoint)
    return lambda frame, boxes: embed_boxes(net, frame, boxes, bgr=True)


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``a`` and ``b`` name one file: ``os.path.samefile`` when both exist, else their
    resolved paths compared."""
    if a.exists() and b.exists():
        return os.path.samefile(a, b)
    return a.resolve() == b.resolve()


def _check_output_is_no_input(output: Path, inputs: dict[str, Path]) -> None:
    """Raise ValueError when ``output`` is one of ``inputs`` (writing it would destroy it)."""
    for what, path in inputs.items():
        if _same_file(output, path):
            raise ValueError(f"output '{output}' is the same file as the {what} '{path}'; "
                             "refusing to overwrite an input")


def _track_one(args: argparse.Namespace, seq_dir: Path, out: Path | None = None) -> dict:
    """One sequence's result dict (track_sequence's); module level, so that the process pool
    and Ray can run it (parallel.py). With `out` (in-process runs), the plain detection-file
    path streams: detections read and results written to <out>/<seq>.txt frame by frame
    (constant memory), and the dict has rows, stats and path instead of the rows."""
    from ._core import track_sequence, track_sequence_to_file
    from .mot import results_path

    det, seqinfo = seq_dir / "det" / args.det, seq_dir / "seqinfo.ini"
    for path in (seqinfo, det):
        if not path.is_file():
            raise FileNotFoundError(f"sequence '{seq_dir.name}': '{path}' does not exist")
    if getattr(args, "calibration", None) and args.calibration_data is None:
        # A worker process (--workers, --ray): the bound calibration does not pickle, so the
        # driver sends the path and the worker reads the file again.
        from ._core import read_calibration

        args = argparse.Namespace(**vars(args))
        args.calibration_data = read_calibration(args.calibration, args.camera,
                                                 args.calibration_units)
    config = _tracking_config(args, seqinfo)
    if args.calibration_data is not None:
        from .ground_plane import track_sequence_ground

        return track_sequence_ground(det, seqinfo, config, args.calibration_data,
                                     configured=True)
    if args.cmc != "off" or args.embedding:
        from .camera import track_sequence_with_images

        return track_sequence_with_images(
            seq_dir, det, config, cmc=args.cmc != "off",
            method=args.cmc if args.cmc != "off" else "flow", area_from_seqinfo=False,
            embedder=_cached_embedder(args.embedding) if args.embedding else None,
        )
    if out is not None:  # detections read and results written frame by frame
        path = results_path(out, seq_dir.name)
        path.parent.mkdir(parents=True, exist_ok=True)
        result = track_sequence_to_file(det, seqinfo, config, path, area_from_seqinfo=False)
        return {**result, "path": path}
    return track_sequence(det, seqinfo, config, area_from_seqinfo=False)


def _track_or_error(args: argparse.Namespace, seq_dir: Path,
                    out: Path | None = None) -> dict | Exception:
    """_track_one's result, or the exception it raised (returned, so that a failed sequence does
    not stop the pool or Ray from delivering the others; split_run.py reports it)."""
    try:
        return _track_one(args, seq_dir, out)
    except Exception as err:  # noqa: BLE001 -- re-raised in the driver, in sequence order
        return err


@functools.lru_cache(maxsize=None)
def _cached_embedder(checkpoint: str) -> Any:
    return _embedder(checkpoint)


def _run_track(args: argparse.Namespace) -> int:
    from .mot import results_path, write_sequence_results
    from .ground_plane_cli import prepare_ground_track
    from .parallel import map_ordered
    from .pipeline_cli import run as run_pipeline, wants_pipeline

    prepare_ground_track(args)  # --calibration: read it, default preset 'ground'
    if getattr(args, "fuse", False):  # many cameras, one ground plane (fusion.py)
        from .ground_plane_cli import run_fused_track

        if wants_pipeline(args):
            raise ValueError("--fuse works on scene folders of MOTChallenge sequences only, "
                             "not with --detector, --video or a video, image folder or camera")
        args.det = args.det or "det.txt"
        return run_fused_track(args)
    if wants_pipeline(args):  # a video, images, a camera, the detector or --video
        if args.calibration_data is not None:
            raise ValueError("--calibration (ground plane) works on MOTChallenge sequence "
                             "folders only, not with --detector, --video or a video, image "
                             "folder or camera source")
        return run_pipeline(args, _tracking_config)
    args.det = args.det or "det.txt"
    _tracking_config(args)  # reject bad settings before any sequence is tracked
    if args.ray is not None:  # once, before any sequence: not one error per sequence
        from .parallel import require_ray

        if args.workers != 1:
            raise ValueError("--workers and --ray are alternatives: give one of them")
        require_ray()
    sequences = _sequence_dirs(Path(args.input).resolve())
    if args.embedding:
        _cached_embedder(args.embedding)  # a bad checkpoint fails before any sequence
    out = Path(args.out)
    for seq_dir in sequences:  # before anything is written
        _check_output_is_no_input(results_path(out, seq_dir.name), {
            "detection file": seq_dir / "det" / args.det,
            "seqinfo.ini": seq_dir / "seqinfo.ini",
        })
    bar = _progress(sequences)
    # Workers (--workers, --ray) only compute; the files are written here, in order.
    in_process = args.workers <= 1 and args.ray is None
    worker_args = args if in_process else argparse.Namespace(**{**vars(args),
                                                                "calibration_data": None})
    # In this process, plain runs stream straight to their files (constant memory); workers
    # send their rows back.
    outcomes = map_ordered(functools.partial(_track_or_error, worker_args,
                                             out=out if in_process else None),
                           sequences, workers=args.workers, ray_address=args.ray)

    def track_one(seq_dir: Path) -> None:  # called in the order of `sequences`
        result = next(outcomes)
        if isinstance(result, BaseException):
            raise result
        if "path" in result:  # streamed to its file
            path, rows = result["path"], result["rows"]
        else:
            path = write_sequence_results(out, seq_dir.name, result["frame"], result["ids"],
                                          result["boxes"], result["scores"],
                                          result.get("world"))  # fmt: skip
            rows = len(result["frame"])
        stats = result["stats"]
        message = (f"wrote {path}: {rows} rows, {stats['frames']} frames, "
                   f"{stats['used_detections']} of {stats['detections']} detections used, "
                   f"{stats['births']} tracks born")  # fmt: skip
        if getattr(args, "calibration", None):
            message += f", {stats['off_ground']} detections on or above the horizon left out"
        (bar.write if hasattr(bar, "write") else print)(message)

    if len(sequences) == 1:  # one sequence: its error is the command's (main prints it)
        track_one(sequences[0])
    else:
        from .split_run import format_failures, run_sequences

        failures = run_sequences(bar, track_one, lambda seq: results_path(out, seq.name))
        if failures:  # the others ran; name each failure and what is left (split_run.py)
            print(f"pedtrack track: error: {format_failures(failures, len(sequences))}",
                  file=sys.stderr)
            return 2
    if args.eval:
        from .pipeline import evaluate_sequences

        sys.stdout.write(evaluate_sequences(sequences, out) or "--eval: no sequence has gt\n")
    return 0


def _add_track(subparsers: Any) -> None:
    from ._core import Method, TrackerConfig, presets

    image = TrackerConfig.image_plane()  # the defaults shown are read from the C++ structs
    preset_help = "; ".join(f"{name}: {text}" for name, text in presets().items())
    parser = subparsers.add_parser(
        "track",
        help="track MOTChallenge sequences (one sequence folder or a split folder)",
        description="Track every sequence of a split folder (or one sequence folder) from its "
        "detections <seq>/det/<DET> and <seq>/seqinfo.ini, and write MOTChallenge results "
        "<OUT>/<seq>.txt. The configuration is the preset, then seqinfo.ini's image area "
        "(surveillance_area) and frame interval (default_dt), then --tracker, "
        "--score-threshold and each --set in order; the same run as the pedtrack-mot "
        "executable, which writes identical files.",
    )
    inputs = parser.add_argument_group("inputs and outputs")
    inputs.add_argument("input", metavar="SOURCE",
                        help="a sequence folder (with seqinfo.ini), a split folder of them, a "
                        "video file, a folder of images, a camera index or a stream URL")
    inputs.add_argument("--det", metavar="FILE",
                        help="detections: a file name in <seq>/det/ for MOTChallenge folders "
                        "(default det.txt), a MOTChallenge detection file aligned to the frames "
                        "for other sources (default: run --detector)")
    inputs.add_argument("--out", default="results", metavar="DIR",
                        help="results folder, created if needed (default: %(default)s)")
    tracker = parser.add_argument_group("tracker")
    tracker.add_argument("--tracker", choices=tuple(Method.__members__),
                         help="association method (default: the preset's; image: "
                         f"{image.method.name})")
    tracker.add_argument("--preset", choices=tuple(presets()),
                         help=f"starting configuration (default: {next(iter(presets()))}; "
                         f"ground with --calibration); {preset_help}")
    tracker.add_argument("--score-threshold", type=float, metavar="X",
                         help="discard detections scoring below X (detection.score_threshold; "
                         f"default: the preset's; image: {image.detection.score_threshold!r})")
    tracker.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                         help="set any configuration field by its key (pedtrack_cpp."
                         "config_keys(); dashes or underscores alike, as pedtrack-mot's "
                         "--jipda.p-detect), e.g. jipda.p_detect=0.8 or report.max_misses=2; "
                         "repeatable, applied in order after the options above")
    frames = parser.add_argument_group(
        "from the frames (<seq>/<imDir>; a Python loop over frames instead of the C++ runner)")
    frames.add_argument("--cmc", choices=("off", "flow", "orb", "ecc"), default="off",
                        help="camera motion compensation for moving cameras, estimated between "
                        "consecutive frames with OpenCV (default: %(default)s)")
    frames.add_argument("--embedding", metavar="CHECKPOINT",
                        help="correspondence embedding checkpoint (pedtrack train-embedding's "
                        "best.pt): appearance embeddings of the detections for GNN (the paper's "
                        "appearance tracker) or JIPDA with appearance.kappa_same > 0; needs "
                        "pedtrack-cpp[models]")
    from .ground_plane_cli import add_ground_track_flags
    from .pipeline_cli import add_arguments as add_source_arguments

    add_ground_track_flags(parser)
    add_source_arguments(parser)
    scale = parser.add_argument_group("parallel (identical files to the serial run)")
    scale.add_argument("--workers", type=int, default=1, metavar="N",
                       help="track N sequences at once on a local process pool (default: 1)")
    scale.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                       help="one Ray task per sequence on the cluster at ADDRESS, or on a local "
                       "Ray started for the run when no ADDRESS is given; needs "
                       "pedtrack-cpp[distributed]")
    parser.set_defaults(run=_run_track)


# ---- pedtrack demo ------------------------------------------------------------------------


def _run_demo(args: argparse.Namespace) -> int:
    from .demo import TRACKERS, format_metrics, run_demo
    from .synthetic import SceneConfig

    if args.frames < 1:
        raise ValueError(f"--frames must be >= 1, got {args.frames}")
    out = Path(args.out)
    metrics = run_demo(out, scene_config=SceneConfig(frames=args.frames, seed=args.seed))
    sys.stdout.write(format_metrics({TRACKERS[k][1]: v for k, v in metrics.items()}))
    print(f"wrote {out / 'demo.png'}, {out / 'metrics.json'} and results in {out / 'results'}")
    return 0


def _add_demo(subparsers: Any) -> None:
    from .synthetic import SceneConfig

    defaults = SceneConfig()
    parser = subparsers.add_parser(
        "demo",
        help="track a synthetic scene with JIPDA and GNN, evaluate and plot (no data needed)",
        description="Build a synthetic scene (pedtrack_cpp.synthetic: walkers in a 1920 x 1080 "
        "image, missed detections, clutter), track it with JIPDA and with kinematic GNN "
        "(image-plane preset), evaluate both with TrackEval, print the metrics and write "
        "<OUT>/demo.png (ground truth against each tracker's tracks), <OUT>/metrics.json, the "
        "scene in MOTChallenge layout (<OUT>/data) and the results (<OUT>/results/<tracker>).",
    )
    parser.add_argument("--out", default="pedtrack-demo", metavar="DIR",
                        help="output folder, created if needed (default: %(default)s)")
    parser.add_argument("--frames", type=int, default=defaults.frames, metavar="N",
                        help="scene length in frames (default: %(default)s)")
    parser.add_argument("--seed", type=int, default=defaults.seed, metavar="S",
                        help="random seed of the scene (default: %(default)s)")
    parser.set_defaults(run=_run_demo)


def _add_calibrate(subparsers: Any) -> None:
    from .ground_plane_cli import add_calibrate

    add_calibrate(subparsers)


_REGISTRARS: tuple[Registrar, ...] = (_add_eval, _add_track, _add_demo, _add_calibrate)


def _optional_registrars() -> list[Registrar]:
    found = []
    for name in OPTIONAL_REGISTRAR_MODULES:
        parts = name.split(".")
        absent = {".".join(parts[: i + 1]) for i in range(len(parts))}
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as err:
            if err.name in absent:
                continue  # that part of pedtrack is not there (yet)
            raise
        found.append(module.add_subcommands)
    return found


def build_parser() -> _Parser:
    """The ``pedtrack`` parser with every registered command."""
    from . import __version__

    parser = _Parser(prog="pedtrack", description="Pedestrian tracking by exact JIPDA.")
    parser.add_argument("--version", action="version", version=f"pedtrack {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for register in (*_REGISTRARS, *_optional_registrars()):
        register(subparsers)
    parser.commands = tuple(sorted(subparsers.choices))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``pedtrack`` with ``argv`` (default ``sys.argv[1:]``); returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as err:
        print(err, file=sys.stderr)
        return 2
    except SystemExit as done:  # --help, --version
        return done.code if isinstance(done.code, int) else 0
    if getattr(args, "run", None) is None:
        print(f"pedtrack: error: choose a command ({', '.join(parser.commands)}); "
              "see pedtrack --help",
              file=sys.stderr)
        return 2
    try:
        return int(args.run(args))
    except (ValueError, OSError, ImportError) as err:
        message = " ".join(str(err).split())  # one line, whatever the source
        print(f"pedtrack {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
