"""Imported first by every module that needs torch: turns a missing torch into advice."""

try:
    import torch  # noqa: F401
    import torchvision  # noqa: F401
except ImportError as exc:
    raise ImportError("pedtrack_cpp.models needs torch and torchvision: "
                      "pip install 'pedtrack-cpp[models]'") from exc
