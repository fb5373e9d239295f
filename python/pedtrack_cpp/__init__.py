"""pedtrack: pedestrian tracking by exact JIPDA and correspondence embeddings.

The engine is C++ (``pedtrack_cpp._core``); this package re-exports it. Array conventions:
positions and boxes are float64 NumPy arrays in the caller's units (pixels in the image plane,
metres on the ground plane); N x k arrays are row-major. The Torch models live in
``pedtrack_cpp.models`` and are imported only when used.
"""

from ._core import (
    chi2_cdf,
    chi2_quantile,
    cv_process_noise,
    cv_transition,
    DetectionConfig,
    ExistenceConfig,
    frame_ranges,
    gate_threshold,
    jipda_association,
    JipdaConfig,
    JipdaResult,
    kalman_predict,
    kalman_update,
    KinematicConfig,
    linear_assignment,
    position_measurement_matrix,
    position_measurement_noise,
    read_detections,
    read_ground_truth,
    read_results,
    read_seqinfo,
    validation_matrix,
    write_results,
    __version__,
)

__all__ = [
    "chi2_cdf",
    "chi2_quantile",
    "cv_process_noise",
    "cv_transition",
    "DetectionConfig",
    "ExistenceConfig",
    "frame_ranges",
    "gate_threshold",
    "jipda_association",
    "JipdaConfig",
    "JipdaResult",
    "kalman_predict",
    "kalman_update",
    "KinematicConfig",
    "linear_assignment",
    "position_measurement_matrix",
    "position_measurement_noise",
    "read_detections",
    "read_ground_truth",
    "read_results",
    "read_seqinfo",
    "validation_matrix",
    "write_results",
    "__version__",
]
