"""Type stub of the C++ extension pedtrack_cpp._core (see the bind_<area>.cpp files)."""

from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str

class IoError(OSError): ...

# ---- bind_config.cpp -------------------------------------------------------------------------
class KinematicConfig:
    _fields: tuple[str, ...]
    sigma_q: float
    sigma_r: float
    def __init__(self, **kwargs: float) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...

class ExistenceConfig:
    _fields: tuple[str, ...]
    p_survival: float
    w_init: float
    w_confirm: float
    w_delete: float
    def __init__(self, **kwargs: float) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...

class JipdaConfig:
    _fields: tuple[str, ...]
    p_detect: float
    p_gate: float
    clutter_count: float
    birth_threshold: float
    max_exact_nodes: int
    def __init__(self, **kwargs: float) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...

class DetectionConfig:
    _fields: tuple[str, ...]
    score_threshold: float
    def __init__(self, **kwargs: float) -> None: ...
    def validate(self) -> None: ...
    def to_dict(self) -> dict[str, Any]: ...

# ---- bind_kalman.cpp -------------------------------------------------------------------------
def cv_transition(dt: float) -> npt.NDArray[np.float64]: ...
def cv_process_noise(sigma_q: float, dt: float) -> npt.NDArray[np.float64]: ...
def position_measurement_matrix() -> npt.NDArray[np.float64]: ...
def position_measurement_noise(sigma_r: float) -> npt.NDArray[np.float64]: ...
def kalman_predict(
    mean: npt.ArrayLike,
    covariance: npt.ArrayLike,
    transition: npt.ArrayLike,
    process_noise: npt.ArrayLike,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def kalman_update(
    mean: npt.ArrayLike,
    covariance: npt.ArrayLike,
    measurement: npt.ArrayLike,
    measurement_matrix: npt.ArrayLike,
    measurement_noise: npt.ArrayLike,
) -> dict[str, Any]: ...

# ---- bind_gating.cpp -------------------------------------------------------------------------
def chi2_cdf(x: float, dof: int) -> float: ...
def chi2_quantile(p: float, dof: int) -> float: ...
def gate_threshold(p_gate: float, measurement_dim: int) -> float: ...
def validation_matrix(d2: npt.ArrayLike, threshold: float) -> npt.NDArray[np.bool_]: ...

# ---- bind_assignment.cpp ---------------------------------------------------------------------
def linear_assignment(
    cost: npt.ArrayLike,
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], float]: ...

# ---- bind_jipda.cpp ---------------------------------------------------------------------------

class JipdaResult:
    """Marginals of one JIPDA association of T tracks, M measurements."""

    @property
    def beta(self) -> npt.NDArray[np.float64]:
        """(T, M + 1): column 0 = missed (beta_0j), column 1 + i = beta_ij; rows sum to 1."""
    @property
    def existence(self) -> npt.NDArray[np.float64]:
        """(T,): posterior existence r_j^+."""
    @property
    def joint(self) -> npt.NDArray[np.float64]:
        """(T, M): P(H^j, H_i^j | Z)."""
    @property
    def measurement_unassigned(self) -> npt.NDArray[np.float64]:
        """(M,): 1 - sum_j P(H^j, H_i^j | Z)."""
    @property
    def cluster_of_track(self) -> list[int]: ...
    @property
    def cluster_sizes(self) -> list[int]: ...
    @property
    def largest_cluster(self) -> int: ...
    @property
    def approximated_clusters(self) -> int: ...
    @property
    def hypothesis_nodes(self) -> int: ...

def jipda_association(
    likelihood: npt.ArrayLike,
    existence: npt.ArrayLike,
    p_detect: float,
    p_gate: float,
    clutter_density: float,
    max_exact_nodes: int = ...,
) -> JipdaResult:
    """JIPDA association; max_exact_nodes defaults to JipdaConfig().max_exact_nodes."""
