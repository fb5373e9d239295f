"""The models' optional imports (see pedtrack_cpp._optional)."""

from .._optional import (  # noqa: F401
    EVAL_HINT,
    MODELS_HINT,
    cv2,
    matplotlib_figure,
    optional_import,
    tqdm,
)
