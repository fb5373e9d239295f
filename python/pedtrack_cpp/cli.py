"""The ``pedtrack`` command line.

``pedtrack <command> ...``: each command is a subparser added by a *registrar*, a function
``add_subcommands(subparsers)`` that calls ``subparsers.add_parser(...)`` and sets the handler
with ``parser.set_defaults(run=handler)``, where ``handler(args: argparse.Namespace) -> int``.
The built-in registrars are listed in ``_REGISTRARS``; the optional modules in
``OPTIONAL_REGISTRAR_MODULES`` (the Torch models' commands) are imported only when the parser is
built, and skipped silently when they do not exist.

Exit codes: 0 on success, 2 for a usage error or bad input (a ``ValueError`` or ``OSError`` from
the engine, e.g. a malformed file), printed as one line on stderr.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

__all__ = ["OPTIONAL_REGISTRAR_MODULES", "build_parser", "main"]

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
                        help="split folder with <seq>/gt/gt.txt and <seq>/seqinfo.ini")
    inputs.add_argument("results_dir", metavar="RESULTS_DIR",
                        help="folder with one result file <seq>.txt per sequence")
    inputs.add_argument("--sequences", nargs="+", metavar="SEQ",
                        help="sequences to evaluate (default: every sequence with gt)")
    inputs.add_argument("--benchmark", choices=BENCHMARKS,
                        help="TrackEval's benchmark rules (default: MOT15 for 10-field ground "
                        "truth, MOT17 for 9-field ground truth with classes)")
    inputs.add_argument("--metrics", nargs="+", choices=tuple(METRIC_FAMILIES),
                        default=list(METRIC_FAMILIES), metavar="FAMILY",
                        help=f"metric families (default: all of {', '.join(METRIC_FAMILIES)})")
    output = parser.add_argument_group("output")
    output.add_argument("--out", metavar="DIR",
                        help="also write DIR/metrics.csv and DIR/metrics.json")
    parser.set_defaults(run=_run_eval)


_REGISTRARS: tuple[Registrar, ...] = (_add_eval,)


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
    except (ValueError, OSError) as err:
        print(f"pedtrack {args.command}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
