"""Running every sequence of a split when some of them fail.

``pedtrack track SPLIT`` tracks each sequence in turn. A sequence that fails (a malformed file,
an input the engine refuses) must neither stop the others nor go unnoticed: the run goes on,
then prints one summary naming each failed sequence, its error, and whether a result file from
an earlier run is still there for it (results are written atomically, so a failed sequence never
touches its file: an older file is left as it was and is not this run's), and the command exits
with 2. Earlier outputs are never deleted.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

__all__ = ["SequenceFailure", "format_failures", "run_sequences"]


@dataclass(frozen=True)
class SequenceFailure:
    """One sequence that failed: its name, the error, and the result file of an earlier run
    still at its output path (None when there is none)."""

    name: str
    error: str
    stale_result: Path | None


def _one_line(err: BaseException) -> str:
    message = " ".join(str(err).split())
    if isinstance(err, (ValueError, OSError)):  # the engine's and the file system's bad input
        return message
    return f"{type(err).__name__}: {message}"


def run_sequences(sequences: Iterable[Path], track: Callable[[Path], None],
                  result_path: Callable[[Path], Path]) -> list[SequenceFailure]:
    """Call ``track(seq_dir)`` for every sequence, going on after one raises; return the
    failures in order. ``result_path(seq_dir)`` is where that sequence's result file goes.
    KeyboardInterrupt and SystemExit are not caught."""
    failures = []
    for seq_dir in sequences:
        try:
            track(seq_dir)
        except Exception as err:  # noqa: BLE001 -- reported in the summary, exit code 2
            path = result_path(seq_dir)
            failures.append(SequenceFailure(seq_dir.name, _one_line(err),
                                            path if path.is_file() else None))
    return failures


def format_failures(failures: list[SequenceFailure], total: int) -> str:
    """The summary printed after the run (several lines, no trailing newline)."""
    lines = [f"{len(failures)} of {total} sequences failed "
             "(the others were tracked and written):"]
    for failure in failures:
        left = (f"an older result file is left at '{failure.stale_result}' (not from this run)"
                if failure.stale_result is not None else "no result file")
        lines.append(f"  {failure.name}: {failure.error}; {left}")
    return "\n".join(lines)
