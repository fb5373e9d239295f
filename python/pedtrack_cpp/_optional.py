"""Optional third-party imports with an actionable message when they are missing.

``import pedtrack_cpp`` needs only NumPy. ``torch`` and ``torchvision`` are imported by
``pedtrack_cpp.models`` itself (see its ``__init__``); OpenCV, TrackEval, tqdm and matplotlib are
imported only by the functions that need them, through ``optional_import``.
"""

from __future__ import annotations

import importlib
from types import ModuleType

MODELS_HINT = "pip install 'pedtrack-cpp[models]'"
EVAL_HINT = "pip install 'pedtrack-cpp[eval]'"


def optional_import(module: str, hint: str, what: str) -> ModuleType:
    """Import ``module`` or raise ImportError saying what needs it and how to install it."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:  # pragma: no cover - exercised only without the extra
        raise ImportError(f"{what} needs the Python package '{module}': {hint}") from exc


def cv2() -> ModuleType:
    return optional_import("cv2", MODELS_HINT, "pedtrack_cpp.models image I/O")


def tqdm() -> ModuleType:
    return optional_import("tqdm", MODELS_HINT, "pedtrack_cpp.models progress bars")


def matplotlib_figure() -> ModuleType:
    """``matplotlib.figure`` (plots are drawn on an Agg canvas; pyplot's backend is untouched)."""
    return optional_import("matplotlib.figure", EVAL_HINT, "pedtrack_cpp.models plots")
