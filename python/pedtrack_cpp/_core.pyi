# Type stub of the C++ extension pedtrack_cpp._core, generated from the bindings with
#   PYTHONPATH=python pybind11-stubgen pedtrack_cpp._core -o /tmp/stubs --numpy-array-use-type-var
# and checked against the module by tests/python/test_stub.py.
"""
pedtrack's C++ engine (Kalman filtering, gating, assignment, JIPDA, GNN).
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import os
import typing
__all__: list[str] = ['Anchor', 'AppearanceConfig', 'BirthConfig', 'Calibration', 'CameraReport', 'DetectionConfig', 'EmbeddingMemory', 'ExistenceConfig', 'FootPointNoise', 'FrameResult', 'FusedCamera', 'FusedFrameResult', 'FusedTracker', 'GnnConfig', 'GroundPlane', 'IdLinker', 'IoError', 'JipdaConfig', 'JipdaResult', 'KinematicConfig', 'LearningConfig', 'MeasurementConfig', 'Method', 'MultiTracker', 'NoiseScale', 'OcclusionConfig', 'PinholeCamera', 'ReportConfig', 'SequenceRunner', 'SizeConfig', 'Tracker', 'TrackerConfig', 'appearance_kappa_from_mean', 'appearance_log_density', 'appearance_log_ratio', 'camera_motion_matrix', 'camera_motion_state', 'chi2_cdf', 'chi2_quantile', 'config_for_ground_plane', 'config_for_sequence', 'config_keys', 'cv_process_noise', 'cv_transition', 'fit_appearance_kappa', 'foot_points_to_ground', 'format_results', 'frame_ranges', 'gate_threshold', 'jipda_association', 'kalman_predict', 'kalman_update', 'linear_assignment', 'ltwh_to_xyxy', 'polygon_area', 'position_measurement_matrix', 'position_measurement_noise', 'preset_config', 'preset_names', 'presets', 'read_calibration', 'read_camera_motion', 'read_detections', 'read_ground_truth', 'read_results', 'read_seqinfo', 'report_mask', 'surveillance_area', 'track_sequence', 'track_sequence_to_file', 'validation_matrix', 'write_camera_motion', 'write_results']
class IoError(OSError):
    pass
class Method:
    """
    The association method of a Tracker.
    
    Members:
    
      jipda : exact joint integrated probabilistic data association
    
      gnn : global nearest neighbour association
    """
    __members__: typing.ClassVar[dict[str, Method]]
    gnn: typing.ClassVar[Method]
    jipda: typing.ClassVar[Method]
    @typing.overload
    def __eq__(self, other: Method) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Method) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class Anchor:
    """
    Which point of the box the kinematic state tracks.
    
    Members:
    
      centre : box centre ((x1 + x2) / 2, (y1 + y2) / 2)
    
      foot : bottom centre ((x1 + x2) / 2, y2): the ground contact point
    """
    __members__: typing.ClassVar[dict[str, Anchor]]
    centre: typing.ClassVar[Anchor]
    foot: typing.ClassVar[Anchor]
    @typing.overload
    def __eq__(self, other: Anchor) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Anchor) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class NoiseScale:
    """
    How the kinematic noise is scaled.
    
    Members:
    
      fixed : sigma_q, sigma_r are in the position unit (the paper: m)
    
      box_height : sigma_q, sigma_r are multiples of the track's box height (image plane)
    """
    __members__: typing.ClassVar[dict[str, NoiseScale]]
    box_height: typing.ClassVar[NoiseScale]
    fixed: typing.ClassVar[NoiseScale]
    @typing.overload
    def __eq__(self, other: NoiseScale) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: NoiseScale) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class EmbeddingMemory:
    """
    Embedding memory of a GNN track.
    
    Members:
    
      moving_average : e <- normalise(momentum e + (1 - momentum) e_new)
    
      gallery : the last gallery_size embeddings; the distance is the smallest over them
    """
    __members__: typing.ClassVar[dict[str, EmbeddingMemory]]
    gallery: typing.ClassVar[EmbeddingMemory]
    moving_average: typing.ClassVar[EmbeddingMemory]
    @typing.overload
    def __eq__(self, other: EmbeddingMemory) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: EmbeddingMemory) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class KinematicConfig:
    """
    Constant-velocity motion and position measurement noise.
    """
    _fields: typing.ClassVar[tuple] = ('sigma_q', 'sigma_r', 'max_position_sigma')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def max_position_sigma(self) -> float:
        """
        a track ends when its predicted position std exceeds this many sqrt(surveillance_area) (a time gap the motion model cannot carry; inf disables)
        """
    @max_position_sigma.setter
    def max_position_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sigma_q(self) -> float:
        """
        white acceleration noise std [unit/s^2, or box heights/s^2 with box_height noise]
        """
    @sigma_q.setter
    def sigma_q(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sigma_r(self) -> float:
        """
        position measurement noise std [unit, or box heights with box_height noise]
        """
    @sigma_r.setter
    def sigma_r(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ExistenceConfig:
    """
    Track existence: survival, and the thresholds that initiate, confirm and delete tracks.
    """
    _fields: typing.ClassVar[tuple] = ('p_survival', 'w_init', 'w_confirm', 'w_delete')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def p_survival(self) -> float:
        """
        P_S: probability that a target survives one step
        """
    @p_survival.setter
    def p_survival(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_confirm(self) -> float:
        """
        w_confirm: a track is confirmed (reported) once its existence exceeds this
        """
    @w_confirm.setter
    def w_confirm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_delete(self) -> float:
        """
        w_delete: a track is deleted once its existence falls below this
        """
    @w_delete.setter
    def w_delete(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_init(self) -> float:
        """
        w_init: existence probability of a newborn track
        """
    @w_init.setter
    def w_init(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class JipdaConfig:
    """
    Data association of JIPDA: detection, gating, clutter and birth.
    """
    _fields: typing.ClassVar[tuple] = ('p_detect', 'p_gate', 'clutter_count', 'birth_threshold', 'max_exact_nodes', 'max_frame_nodes', 'hard_in_clusters')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def birth_threshold(self) -> float:
        """
        a detection starts a track when 1 - sum_j beta_ij exceeds this
        """
    @birth_threshold.setter
    def birth_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clutter_count(self) -> float:
        """
        expected false detections per frame over the surveillance area V (clutter density lambda = clutter_count / V)
        """
    @clutter_count.setter
    def clutter_count(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hard_in_clusters(self) -> bool:
        """
        state update of tracks sharing a cluster: the most likely joint event's measurement instead of PDA (true or false)
        """
    @hard_in_clusters.setter
    def hard_in_clusters(self, arg0: bool) -> None:
        ...
    @property
    def max_exact_nodes(self) -> int:
        """
        clusters whose hypothesis tree exceeds this many nodes are approximated by loopy belief propagation
        """
    @max_exact_nodes.setter
    def max_exact_nodes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_frame_nodes(self) -> int:
        """
        hypothesis-tree nodes a frame may build over all its clusters; clusters past it are approximated by loopy belief propagation
        """
    @max_frame_nodes.setter
    def max_frame_nodes(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def p_detect(self) -> float:
        """
        P_D: probability that an existing target is detected
        """
    @p_detect.setter
    def p_detect(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def p_gate(self) -> float:
        """
        P_G: probability that a target's detection falls in its gate
        """
    @p_gate.setter
    def p_gate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class DetectionConfig:
    """
    Detector output filtering.
    """
    _fields: typing.ClassVar[tuple] = ('score_threshold', 'max_detections')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def max_detections(self) -> int:
        """
        a frame with more detections than this at or above the score threshold is refused (bounds a frame's work)
        """
    @max_detections.setter
    def max_detections(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def score_threshold(self) -> float:
        """
        detections scoring below this are discarded (any finite value: scores need not be probabilities)
        """
    @score_threshold.setter
    def score_threshold(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class MeasurementConfig:
    """
    How detections become measurements of the kinematic state.
    """
    _fields: typing.ClassVar[tuple] = ('anchor', 'noise_scale', 'noise_x_ratio')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def anchor(self) -> Anchor:
        """
        tracked point of the box: centre or foot (bottom centre)
        """
    @anchor.setter
    def anchor(self, arg1: typing.Any) -> None:
        ...
    @property
    def noise_scale(self) -> NoiseScale:
        """
        kinematic noise in fixed (position units) or box_height (multiples of the track's box height)
        """
    @noise_scale.setter
    def noise_scale(self, arg1: typing.Any) -> None:
        ...
    @property
    def noise_x_ratio(self) -> float:
        """
        horizontal / vertical measurement noise ratio (1: isotropic)
        """
    @noise_x_ratio.setter
    def noise_x_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SizeConfig:
    """
    Box size (width, height) smoothing: a random walk filtered beside the kinematic state;
    both standard deviations are relative to the current box height.
    """
    _fields: typing.ClassVar[tuple] = ('sigma_q', 'sigma_r')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def sigma_q(self) -> float:
        """
        box size random walk std [box heights / sqrt(s)]
        """
    @sigma_q.setter
    def sigma_q(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sigma_r(self) -> float:
        """
        box size measurement noise std [box heights]
        """
    @sigma_r.setter
    def sigma_r(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BirthConfig:
    """
    Track initiation shared by both trackers.
    """
    _fields: typing.ClassVar[tuple] = ('velocity_sigma')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def velocity_sigma(self) -> float:
        """
        std of the unknown initial velocity [unit/s, or box heights/s with box_height noise]
        """
    @velocity_sigma.setter
    def velocity_sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GnnConfig:
    """
    Global nearest neighbour association (the paper's appearance tracker and a kinematic one).
    """
    _fields: typing.ClassVar[tuple] = ('appearance_weight', 'kinematic_gate', 'p_gate', 'max_appearance_distance', 'max_cost', 'confirm_hits', 'max_misses', 'tentative_max_misses', 'memory', 'ema_momentum', 'gallery_size')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def appearance_weight(self) -> float:
        """
        weight in [0, 1] of the cosine distance against the kinematic cost (without embeddings: unused)
        """
    @appearance_weight.setter
    def appearance_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def confirm_hits(self) -> int:
        """
        hits that confirm a tentative track
        """
    @confirm_hits.setter
    def confirm_hits(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def ema_momentum(self) -> float:
        """
        momentum of the moving-average embedding
        """
    @ema_momentum.setter
    def ema_momentum(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gallery_size(self) -> int:
        """
        embeddings kept per track (memory = gallery)
        """
    @gallery_size.setter
    def gallery_size(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def kinematic_gate(self) -> bool:
        """
        forbid pairs outside the chi-square gate (true or false)
        """
    @kinematic_gate.setter
    def kinematic_gate(self, arg0: bool) -> None:
        ...
    @property
    def max_appearance_distance(self) -> float:
        """
        largest accepted cosine distance of a match
        """
    @max_appearance_distance.setter
    def max_appearance_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_cost(self) -> float:
        """
        largest accepted combined cost of a match
        """
    @max_cost.setter
    def max_cost(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_misses(self) -> int:
        """
        consecutive misses that delete a confirmed track
        """
    @max_misses.setter
    def max_misses(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def memory(self) -> EmbeddingMemory:
        """
        embedding memory of a track: moving_average or gallery
        """
    @memory.setter
    def memory(self, arg1: typing.Any) -> None:
        ...
    @property
    def p_gate(self) -> float:
        """
        gate probability of the kinematic gate
        """
    @p_gate.setter
    def p_gate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tentative_max_misses(self) -> int:
        """
        consecutive misses that delete a tentative track
        """
    @tentative_max_misses.setter
    def tentative_max_misses(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class ReportConfig:
    """
    Which tracks a sequence run writes to its result file.
    """
    _fields: typing.ClassVar[tuple] = ('only_confirmed', 'max_misses', 'min_existence', 'link_gap', 'link_distance', 'link_growth', 'link_size_ratio', 'learn_coasting')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def learn_coasting(self) -> bool:
        """
        write a track's rows without a detection only while the stream's re-detections show such predictions hold (true or false; image-plane sequence runs)
        """
    @learn_coasting.setter
    def learn_coasting(self, arg0: bool) -> None:
        ...
    @property
    def link_distance(self) -> float:
        """
        re-link: largest foot-point distance at no gap [lost track's box heights]
        """
    @link_distance.setter
    def link_distance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def link_gap(self) -> float:
        """
        re-link: a newly written track takes the id of a written track the engine deleted, if born at most this long after that track's last detection, where it would be carried forward [s]; 0: off (image-plane sequence runs)
        """
    @link_gap.setter
    def link_gap(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def link_growth(self) -> float:
        """
        re-link: growth of that distance per second of gap [box heights / s]
        """
    @link_growth.setter
    def link_growth(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def link_size_ratio(self) -> float:
        """
        re-link: the new box height within this factor of the lost track's
        """
    @link_size_ratio.setter
    def link_size_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_misses(self) -> int:
        """
        write a track while it has missed at most this many consecutive detections
        """
    @max_misses.setter
    def max_misses(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def min_existence(self) -> float:
        """
        JIPDA: write a track only while its existence probability is at least this
        """
    @min_existence.setter
    def min_existence(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def only_confirmed(self) -> bool:
        """
        write only confirmed tracks (true or false)
        """
    @only_confirmed.setter
    def only_confirmed(self, arg0: bool) -> None:
        ...
class AppearanceConfig:
    """
    Appearance inside JIPDA: g_ij *= p(s_ij | kappa_same) / p(s_ij | kappa_other) with
    p(s | k) = k exp(k s) / (2 sinh k) on [-1, 1]; kappa_same = kappa_other is off.
    """
    _fields: typing.ClassVar[tuple] = ('kappa_same', 'kappa_other', 'memory_momentum')
    max_kappa: typing.ClassVar[float] = 200.0
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def kappa_other(self) -> float:
        """
        JIPDA appearance: concentration of the similarity to clutter and other targets' detections
        """
    @kappa_other.setter
    def kappa_other(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kappa_same(self) -> float:
        """
        JIPDA appearance: concentration of the similarity to the track's own target's detections (equal kappas: off)
        """
    @kappa_same.setter
    def kappa_same(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def memory_momentum(self) -> float:
        """
        JIPDA appearance: m of the memory update e <- normalise(e + (1 - m) sum_i beta_ij (e_i - e))
        """
    @memory_momentum.setter
    def memory_momentum(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class LearningConfig:
    """
    What JIPDA learns from the stream: the score's rank as evidence (target versus clutter
    score densities) and P_D, clutter and birth rates by online EM (detector_model.hpp).
    """
    _fields: typing.ClassVar[tuple] = ('score_evidence', 'learn_rates', 'score_bins', 'score_window', 'prior_weight', 'prior_frames', 'memory_frames', 'birth_rate', 'clutter_map', 'clutter_map_cell', 'clutter_map_floor', 'clutter_map_prior_frames')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def birth_rate(self) -> float:
        """
        prior mean of new targets per frame
        """
    @birth_rate.setter
    def birth_rate(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clutter_map(self) -> bool:
        """
        JIPDA: learn a spatial clutter density from the stream (clutter_map.hpp)
        """
    @clutter_map.setter
    def clutter_map(self, arg0: bool) -> None:
        ...
    @property
    def clutter_map_cell(self) -> float:
        """
        side of a clutter-map cell [measurement units: pixels in the image plane]
        """
    @clutter_map_cell.setter
    def clutter_map_cell(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clutter_map_floor(self) -> float:
        """
        smallest clutter-map factor kappa (1: the map only raises the density)
        """
    @clutter_map_floor.setter
    def clutter_map_floor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def clutter_map_prior_frames(self) -> float:
        """
        weight of the clutter map's prior (the global density) at every place [frames]
        """
    @clutter_map_prior_frames.setter
    def clutter_map_prior_frames(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def learn_rates(self) -> bool:
        """
        JIPDA: learn P_D, the clutter rate and the birth rate online (true or false)
        """
    @learn_rates.setter
    def learn_rates(self, arg0: bool) -> None:
        ...
    @property
    def memory_frames(self) -> float:
        """
        time constant of forgetting the learned statistics [frames]
        """
    @memory_frames.setter
    def memory_frames(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prior_frames(self) -> float:
        """
        weight of the priors of the clutter and birth rates [frames]
        """
    @prior_frames.setter
    def prior_frames(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def prior_weight(self) -> float:
        """
        weight of the priors of P_D and of the score densities [detections]
        """
    @prior_weight.setter
    def prior_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def score_bins(self) -> int:
        """
        bins of the score-rank densities
        """
    @score_bins.setter
    def score_bins(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def score_evidence(self) -> bool:
        """
        JIPDA: use the detection score's rank as evidence, g_ij *= p_T(u) / p_C(u) (true or false)
        """
    @score_evidence.setter
    def score_evidence(self, arg0: bool) -> None:
        ...
    @property
    def score_window(self) -> int:
        """
        detections whose scores define a score's rank
        """
    @score_window.setter
    def score_window(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class OcclusionConfig:
    """
    Occlusion-aware P_D of JIPDA: P_D,j = P_D f(v_j), v_j the expected visible fraction of
    track j's image box behind nearer tracks' boxes, f(v) = min(1, v / full_visibility)
    (occlusion.hpp).
    """
    _fields: typing.ClassVar[tuple] = ('enabled', 'full_visibility', 'static_map', 'map_cell', 'map_prior_weight', 'map_floor', 'map_memory_frames')
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def enabled(self) -> bool:
        """
        JIPDA: lower each track's P_D by the share of its image box that nearer tracks cover (true or false)
        """
    @enabled.setter
    def enabled(self, arg0: bool) -> None:
        ...
    @property
    def full_visibility(self) -> float:
        """
        visible fraction from which a box is detected as often as an unoccluded one (1: P_D,j = P_D v_j)
        """
    @full_visibility.setter
    def full_visibility(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def map_cell(self) -> float:
        """
        side of a detection-map cell [pixels]
        """
    @map_cell.setter
    def map_cell(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def map_floor(self) -> float:
        """
        smallest detection share of a cell, in (0, 1]
        """
    @map_floor.setter
    def map_floor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def map_memory_frames(self) -> float:
        """
        time constant of forgetting the detection map [frames]
        """
    @map_memory_frames.setter
    def map_memory_frames(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def map_prior_weight(self) -> float:
        """
        weight of a cell's prior share 1 [expected detections]
        """
    @map_prior_weight.setter
    def map_prior_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def static_map(self) -> bool:
        """
        JIPDA: also scale each track's P_D by the detection share of its image cell, learned from the stream (static occluders; true or false)
        """
    @static_map.setter
    def static_map(self, arg0: bool) -> None:
        ...
class TrackerConfig:
    """
    Everything a Tracker needs. TrackerConfig() is the paper's kinematic JIPDA on the ground
    plane (metres, seconds); TrackerConfig.image_plane() the same method in pixels with noise
    scaled by the box height, the score as evidence and the detector learned from the stream
    (mot15_frcnn(), mot15_acf(): fixed values tuned in-sample on MOT15).
    """
    _fields: typing.ClassVar[tuple] = ('method', 'kinematic', 'existence', 'jipda', 'detection', 'measurement', 'size', 'birth', 'gnn', 'report', 'appearance', 'learning', 'occlusion', 'surveillance_area', 'default_dt')
    reference_pedestrian_height: typing.ClassVar[float] = 1.7
    @staticmethod
    def image_plane() -> TrackerConfig:
        """
        The image-plane default for any detector: every detection kept, the score's
        rank as evidence, P_D and clutter learned from the stream (see config.hpp).
        """
    @staticmethod
    def mot15_acf() -> TrackerConfig:
        """
        mot15_frcnn() with the detector-dependent fields tuned in-sample on MOT15's
        ACF detections det/det.txt (scores are not probabilities).
        """
    @staticmethod
    def mot15_frcnn() -> TrackerConfig:
        """
        Fixed values tuned in-sample on MOT15 det/frcnn.txt (probability scores,
        threshold 0.9): box-height-scaled noise, foot point (see config.hpp).
        """
    def __init__(self, **kwargs) -> None:
        """
        Build with the documented defaults, overriding any field by keyword; validated.
        """
    def __repr__(self) -> str:
        ...
    def get(self, key: str) -> typing.Any:
        """
        The value of the field `key` ('jipda.p_detect'); ValueError if unknown.
        """
    def set(self, key: str, value: typing.Any) -> None:
        """
        Set the field `key` ('jipda.p_detect', 'method', see config_keys()) from a str parsed by
        the field's type (numbers, true/false/1/0, enum names) or from a bool, int, float (exact:
        its repr) or enum member. Raises ValueError naming the key and the value. Checks only the
        value: call validate() after the last set (w_delete < w_confirm needs both set).
        """
    def to_dict(self) -> dict:
        """
        The fields and their values as a dict.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the field and the value if any field is out of range.
        """
    @property
    def appearance(self) -> AppearanceConfig:
        """
        AppearanceConfig: Appearance inside JIPDA: g_ij *= p(s_ij | kappa_same) / p(s_ij | kappa_other) with
        p(s | k) = k exp(k s) / (2 sinh k) on [-1, 1]; kappa_same = kappa_other is off.
        """
    @appearance.setter
    def appearance(self, arg0: AppearanceConfig) -> None:
        ...
    @property
    def birth(self) -> BirthConfig:
        """
        BirthConfig: Track initiation shared by both trackers.
        """
    @birth.setter
    def birth(self, arg0: BirthConfig) -> None:
        ...
    @property
    def default_dt(self) -> float:
        """
        time step when step() gets no time stamp [s]; a sequence run takes 1 / frameRate of seqinfo.ini unless it is given
        """
    @default_dt.setter
    def default_dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def detection(self) -> DetectionConfig:
        """
        DetectionConfig: Detector output filtering.
        """
    @detection.setter
    def detection(self, arg0: DetectionConfig) -> None:
        ...
    @property
    def existence(self) -> ExistenceConfig:
        """
        ExistenceConfig: Track existence: survival, and the thresholds that initiate, confirm and delete tracks.
        """
    @existence.setter
    def existence(self, arg0: ExistenceConfig) -> None:
        ...
    @property
    def gnn(self) -> GnnConfig:
        """
        GnnConfig: Global nearest neighbour association (the paper's appearance tracker and a kinematic one).
        """
    @gnn.setter
    def gnn(self, arg0: GnnConfig) -> None:
        ...
    @property
    def jipda(self) -> JipdaConfig:
        """
        JipdaConfig: Data association of JIPDA: detection, gating, clutter and birth.
        """
    @jipda.setter
    def jipda(self, arg0: JipdaConfig) -> None:
        ...
    @property
    def kinematic(self) -> KinematicConfig:
        """
        KinematicConfig: Constant-velocity motion and position measurement noise.
        """
    @kinematic.setter
    def kinematic(self, arg0: KinematicConfig) -> None:
        ...
    @property
    def learning(self) -> LearningConfig:
        """
        LearningConfig: What JIPDA learns from the stream: the score's rank as evidence (target versus clutter
        score densities) and P_D, clutter and birth rates by online EM (detector_model.hpp).
        """
    @learning.setter
    def learning(self, arg0: LearningConfig) -> None:
        ...
    @property
    def measurement(self) -> MeasurementConfig:
        """
        MeasurementConfig: How detections become measurements of the kinematic state.
        """
    @measurement.setter
    def measurement(self, arg0: MeasurementConfig) -> None:
        ...
    @property
    def method(self) -> Method:
        """
        association method: jipda (exact JIPDA) or gnn (global nearest neighbour)
        """
    @method.setter
    def method(self, arg1: typing.Any) -> None:
        ...
    @property
    def occlusion(self) -> OcclusionConfig:
        """
        OcclusionConfig: Occlusion-aware P_D of JIPDA: P_D,j = P_D f(v_j), v_j the expected visible fraction of
        track j's image box behind nearer tracks' boxes, f(v) = min(1, v / full_visibility)
        (occlusion.hpp).
        """
    @occlusion.setter
    def occlusion(self, arg0: OcclusionConfig) -> None:
        ...
    @property
    def report(self) -> ReportConfig:
        """
        ReportConfig: Which tracks a sequence run writes to its result file.
        """
    @report.setter
    def report(self, arg0: ReportConfig) -> None:
        ...
    @property
    def size(self) -> SizeConfig:
        """
        SizeConfig: Box size (width, height) smoothing: a random walk filtered beside the kinematic state;
        both standard deviations are relative to the current box height.
        """
    @size.setter
    def size(self, arg0: SizeConfig) -> None:
        ...
    @property
    def surveillance_area(self) -> float:
        """
        surveillance area V [unit^2]; a sequence run takes imWidth x imHeight of seqinfo.ini unless it is given
        """
    @surveillance_area.setter
    def surveillance_area(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class JipdaResult:
    """
    Marginals of one JIPDA association of T tracks, M measurements.
    """
    def __repr__(self) -> str:
        ...
    @property
    def approximated_clusters(self) -> int:
        """
        clusters solved by loopy belief propagation instead of exactly
        """
    @property
    def beta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        beta (T, M + 1) float64: column 0 = missed (beta_0j), column 1 + i = beta_ij; rows sum to 1.
        """
    @property
    def cluster_of_track(self) -> list[int]:
        """
        cluster of each track (list of T ints), numbered by lowest track index
        """
    @property
    def cluster_sizes(self) -> list[int]:
        """
        tracks per cluster (list of ints)
        """
    @property
    def existence(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        posterior existence r_j^+ (T,) float64.
        """
    @property
    def hypothesis_nodes(self) -> int:
        """
        nodes of the hypothesis trees of the exactly solved clusters
        """
    @property
    def joint(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        P(H^j, H_i^j | Z) (T, M) float64, row = track j, column = measurement i.
        """
    @property
    def largest_cluster(self) -> int:
        """
        largest cluster size (0 without tracks)
        """
    @property
    def measurement_unassigned(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        1 - sum_j P(H^j, H_i^j | Z) (M,) float64: probability that no track took i (birth).
        """
class PinholeCamera:
    """
    OpenCV pinhole camera: K (3, 3), distortion (5,) k1, k2, p1, p2, k3,
    R (3, 3) and t (3,) [m] with X_c = R X + t.
    """
    def __init__(self) -> None:
        ...
    @property
    def K(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @K.setter
    def K(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def R(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
    @R.setter
    def R(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> None:
        ...
    @property
    def centre(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        camera centre -R^T t [m]
        """
    @property
    def distortion(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        ...
    @distortion.setter
    def distortion(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[5, 1]"]) -> None:
        ...
    @property
    def t(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @t.setter
    def t(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class FootPointNoise:
    """
    Pixel noise of a box's foot point, relative to the box height h:
    diag((x_ratio sigma h)^2, (sigma h)^2).
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        ...
    @property
    def sigma(self) -> float:
        ...
    @sigma.setter
    def sigma(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def x_ratio(self) -> float:
        ...
    @x_ratio.setter
    def x_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GroundPlane:
    """
    A map between the image and the ground plane z = 0 [m]: a calibrated
    camera or an image-to-ground homography.
    """
    @staticmethod
    def from_camera(camera: PinholeCamera) -> GroundPlane:
        """
        Validated camera (ValueError naming K, dist, R or t).
        """
    @staticmethod
    def from_homography(homography: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> GroundPlane:
        """
        From a (3, 3) image-to-ground homography, scaled so that w > 0 in front of the camera.
        """
    def clutter_area(self, width: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, cell: typing.SupportsFloat | typing.SupportsIndex = 2.0) -> float:
        """
        Surveillance area V [m^2] of a width x height image: A_g^2 / int |det d pixel /
        d ground| over the pixels that see the ground (pedtrack/geometry/ground_plane.hpp).
        ValueError when the camera looks above the horizon.
        """
    def clutter_area_at(self, width: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, foot_points: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], cell: typing.SupportsFloat | typing.SupportsIndex = 2.0) -> float:
        """
        Surveillance area V [m^2] of a width x height image at detections' foot points
        (N, 2) pixels: A_g / mean |det d pixel / d ground| over those that see the ground
        (pedtrack/geometry/ground_plane.hpp). ValueError when none (or no pixel) sees the ground.
        """
    def jacobian(self, pixel: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
        """
        d ground / d pixel (2, 2) at a pixel (2,).
        """
    def sees_ground(self, pixels: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.bool]:
        """
        (N, 2) pixels -> (N,) bool: whether each sees the ground (below the horizon, where
        the distortion can be inverted). ValueError for a non-finite pixel.
        """
    def to_ground(self, pixels: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, 2) pixels -> (N, 2) ground x, y [m] (undistorted, ray meets z = 0). ValueError
        for a pixel on or above the horizon.
        """
    def to_image(self, ground: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, 2) ground x, y [m] -> (N, 2) pixels (with distortion).
        """
    @property
    def camera(self) -> PinholeCamera:
        ...
    @property
    def has_camera(self) -> bool:
        ...
    @property
    def homography(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        ...
class Calibration:
    """
    A calibration file's ground plane.
    """
    def describe(self) -> str:
        ...
    @property
    def area(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 2]"] | None:
        """
        surveillance polygon (K, 2) [m] or None
        """
    @property
    def camera(self) -> str:
        """
        camera name ('' for a homography)
        """
    @property
    def plane(self) -> GroundPlane:
        ...
    @property
    def source(self) -> str:
        ...
class FrameResult:
    """
    One frame's tracks (K rows) and events.
    """
    def __len__(self) -> int:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def approximated_clusters(self) -> int:
        ...
    @property
    def births(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def boxes(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 4) float64 x1, y1, x2, y2
        """
    @property
    def cluster_sizes(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def confirmed(self) -> numpy.typing.NDArray[numpy.bool]:
        ...
    @property
    def deaths(self) -> numpy.typing.NDArray[numpy.int64]:
        ...
    @property
    def detection(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (K,) input row that updated each track, or -1
        """
    @property
    def existence(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (K,) JIPDA existence; NaN for GNN
        """
    @property
    def frame(self) -> int:
        ...
    @property
    def hits(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def hypothesis_nodes(self) -> int:
        ...
    @property
    def ids(self) -> numpy.typing.NDArray[numpy.int64]:
        """
        (K,) int64 track ids
        """
    @property
    def misses(self) -> numpy.typing.NDArray[numpy.int32]:
        ...
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 2) float64 tracked point in the tracker's frame [unit] (metres on the ground)
        """
    @property
    def timestamp(self) -> float:
        ...
    @property
    def used_detections(self) -> int:
        ...
    @property
    def velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 2) float64 [unit/s]
        """
class Tracker:
    """
    Multi-pedestrian tracker (exact JIPDA or GNN), one step() per frame.
    
    Safe to share between Python threads: calls on one Tracker are
    serialised by its own lock (taken with the GIL released), so
    concurrent step() calls give the results of some serial order.
    """
    @staticmethod
    def load_state(data: bytes) -> Tracker:
        """
        The tracker a save_state() checkpoint holds. Raises ValueError naming the field, its
        byte offset and the expected and found values for a truncated, corrupt, foreign or
        other-version checkpoint.
        """
    def __getstate__(self) -> tuple[bytes]:
        ...
    def __init__(self, config: TrackerConfig = ...) -> None:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def _pybind_step(self, boxes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scores: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], embeddings: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, timestamp: typing.SupportsFloat | typing.SupportsIndex | None = None, position_covariances: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> FrameResult:
        """
        Process one frame (call it for every frame, also with no detections).
        
        boxes: (N, 4) float64 x1, y1, x2, y2 pixels; scores: (N,); embeddings: (N, D) or None;
        positions: (N, 2) measurement points replacing the box anchor (e.g. ground-plane
        metres) or None; timestamp: seconds, non-decreasing, or None (previous + default_dt);
        position_covariances: (N, 2, 2) covariance of each position, replacing sigma_r in the
        gate, the likelihood and the update, or None.
        Returns a FrameResult. Raises ValueError naming the argument and row on bad input;
        the tracker is unchanged then.
        """
    def apply_camera_motion(self, affine: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        """
        Map every track from the previous frame's image coordinates to the current frame's;
        call it before step() of the current frame. affine: (2, 3) [A | t] with p' = A p + t
        (OpenCV's convention) or (3, 3) with last row (0, 0, 1). Positions p' = A p + t,
        velocities A v, covariances T P T^T, box sizes scaled by sqrt|det A|. Raises
        ValueError (tracker unchanged) unless affine is finite with an invertible A.
        """
    def reset(self) -> None:
        """
        Forget all tracks; ids restart at 1.
        """
    def save_state(self) -> bytes:
        """
        A versioned binary checkpoint (bytes) of everything that changes what later steps
        return: config, tracks, counters, the learned detector model and detection map, the
        image projection. Tracker.load_state() of it steps bit for bit as this tracker.
        """
    def step(self, boxes, scores, embeddings = None, positions = None, timestamp = None, position_covariances = None):
        """
        Process one frame (call it for every frame, also with no detections).
        
        boxes: (N, 4) float64 x1, y1, x2, y2 pixels; scores: (N,); embeddings: (N, D) or None;
        positions: (N, 2) measurement points replacing the box anchor (e.g. ground-plane
        metres) or None; timestamp: seconds, non-decreasing, or None (previous + default_dt);
        position_covariances: (N, 2, 2) covariance of each position, replacing sigma_r in the
        gate, the likelihood and the update, or None.
        Returns a FrameResult. Raises ValueError naming the argument and row on bad input;
        the tracker is unchanged then.
        """
    def use_image_projection(self, plane: GroundPlane) -> None:
        """
        Place ground-plane tracks (frames with positions) in the image by plane for the
        occlusion model: the predicted ground position is the foot of a box of the track's
        filtered size. Kept by reset().
        """
    @property
    def config(self) -> TrackerConfig:
        """
        the tracker's TrackerConfig (a copy: changing it does not change the tracker)
        """
    @property
    def frame(self) -> int:
        """
        frames stepped since start or reset()
        """
    @property
    def num_tracks(self) -> int:
        ...
class MultiTracker:
    """
    N independent trackers (one per camera or stream) stepped together: step() takes one
    frame per stream and runs the N Tracker steps on a pool of C++ threads with the GIL
    released. Stream i gives exactly the FrameResults of a separate Tracker(configs[i]) fed
    the same frames. Safe to share between Python threads (calls are serialised).
    """
    @staticmethod
    def load_state(data: bytes, threads: typing.SupportsInt | typing.SupportsIndex = 0) -> MultiTracker:
        """
        The MultiTracker a save_state() checkpoint holds, on `threads` C++ threads (as the
        constructor's; not part of the state). Raises ValueError naming the field and byte
        offset (and the stream, for an error inside one stream's checkpoint).
        """
    def __getstate__(self) -> tuple[bytes, int]:
        ...
    def __init__(self, configs: collections.abc.Sequence[TrackerConfig], threads: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        One tracker per config; threads: C++ threads stepping them (0: one per core), at
        most one per stream.
        """
    def __len__(self) -> int:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    def reset(self) -> None:
        """
        Forget every stream's tracks; ids restart at 1.
        """
    def save_state(self) -> bytes:
        """
        A versioned binary checkpoint (bytes) of every stream: each stream's
        Tracker.save_state(), in stream order. MultiTracker.load_state() of it steps every
        stream bit for bit as this MultiTracker.
        """
    def step(self, boxes: list, scores: list, embeddings: list | None = None, positions: list | None = None, timestamps: list | None = None, position_covariances: list | None = None) -> list:
        """
        Step every stream by one frame. boxes, scores: one (N_i, 4) and (N_i,) array per
        stream (empty arrays for a stream without detections); embeddings, positions,
        position_covariances ((N_i, 2, 2), as Tracker.step's): None or one array (or None)
        per stream; timestamps: None or one float (or None) per stream.
        Returns a list of FrameResult, one per stream. Raises ValueError naming the stream,
        with no tracker changed, on bad input.
        """
    @property
    def frames(self) -> list[int]:
        """
        frames stepped by each stream
        """
    @property
    def num_tracks(self) -> list[int]:
        """
        live tracks of each stream
        """
    @property
    def threads(self) -> int:
        ...
class IdLinker:
    """
    The rows and ids that pedtrack track writes of a frame loop's results. Ids: a newly
    written track takes the id of a written track that the engine deleted shortly before,
    where that track carried forward would be (config.report.link_gap, link_distance,
    link_growth, link_size_ratio; off when link_gap is 0). Rows: report_mask's rule, and with
    config.report.learn_coasting a row without a detection only while the stream's
    re-detections show such predictions hold. Step it with every FrameResult, in order:
    
        linker = pt.IdLinker(config)
        result = tracker.step(boxes, scores, timestamp=t)
        ids = linker.ids(result)         # takes the frame
        keep = linker.keep               # the rows pedtrack track writes
        ids[keep], result.boxes[keep]    # its ids and boxes
    """
    def __init__(self, config: TrackerConfig) -> None:
        """
        config: the tracker's TrackerConfig (its report fields).
        """
    def ids(self, result: FrameResult) -> numpy.typing.NDArray[numpy.int64]:
        """
        (K,) int64: the written id of each row of this frame's FrameResult (takes the frame;
        call once per frame, in order).
        """
    @property
    def keep(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        (K,) bool: which rows of the last FrameResult given to ids() pedtrack track writes
        (report_mask with the learned coasting rule).
        """
class SequenceRunner:
    """
    The sequence runner stepped frame by frame: the loop of track_sequence() with per-frame
    inputs (camera motion, embeddings) computed by the caller from the frames.
    
        runner = SequenceRunner(det_path, seqinfo_path, config)
        while not runner.done:
            boxes, scores = runner.next_detections()   # (n, 4) x1, y1, x2, y2; (n,)
            runner.step(camera_motion=affine_or_None, embeddings=emb_or_None)
        result = runner.results()                      # as track_sequence() returns
    """
    @staticmethod
    def open(frame_rate: typing.SupportsFloat | typing.SupportsIndex, config: TrackerConfig, source: str = 'frames') -> SequenceRunner:
        """
        An open runner: no detection table and no length; each frame's detections
        come with step_detections() (video, camera, stream, a detector). Frame k has
        time stamp (k - 1) / frame_rate; source names the input in errors.
        """
    def __init__(self, detections: os.PathLike | str | bytes, seqinfo: os.PathLike | str | bytes, config: TrackerConfig, area_from_seqinfo: bool = True) -> None:
        """
        Read and check the detection file (ValueError naming the file and line) and the
        seqinfo.ini; with area_from_seqinfo the config gets config_for_sequence().
        """
    def next_detections(self) -> tuple[typing.Any, typing.Any]:
        """
        The next frame's detections: boxes (n, 4) float64 x1, y1, x2, y2 pixels and scores
        (n,), in file order (copies).
        """
    def results(self, first_row: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
        """
        The rows reported so far (from row first_row on: the rows of later frames) and the
        statistics, as track_sequence() returns them.
        """
    def run(self) -> None:
        """
        Step every remaining frame with no per-frame inputs.
        """
    def step(self, camera_motion: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, embeddings: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> FrameResult:
        """
        Step the next frame. camera_motion: (2, 3) [A | t] or (3, 3), the image motion from
        the previous frame to this one, applied to the tracks before the step; embeddings:
        (n, D), one row per detection of next_detections(). Returns the FrameResult.
        Raises ValueError (nothing stepped) on bad inputs or when done.
        """
    def step_detections(self, boxes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scores: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], camera_motion: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, embeddings: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> FrameResult:
        """
        Step the next frame of an open runner with its detections: boxes (n, 4) left, top,
        width, height [px] (detection-file rows), scores (n,); camera_motion and embeddings
        as step(). Returns the FrameResult. Raises ValueError (nothing stepped) on bad
        inputs or for a runner with a detection table.
        """
    def use_ground_plane(self, plane: GroundPlane, noise: FootPointNoise = ..., calibration: str = 'the calibration') -> None:
        """
        Track on the ground plane (before the first step): box foot points mapped by plane
        (GroundPlane) with covariances from noise (FootPointNoise); results() then has
        world (R, 2) x, y [m]. Detections whose foot point sees no ground (on or above the
        horizon) are left out and counted in stats['off_ground'].
        """
    @property
    def config(self) -> TrackerConfig:
        """
        the effective TrackerConfig (a copy)
        """
    @property
    def done(self) -> bool:
        ...
    @property
    def frames_done(self) -> int:
        """
        frames stepped; the next frame is number frames_done + 1
        """
    @property
    def is_open(self) -> bool:
        """
        whether frames come with step_detections() (SequenceRunner.open)
        """
    @property
    def num_frames(self) -> int:
        """
        seqLength (an open runner: the frames stepped so far)
        """
    @property
    def rows(self) -> int:
        """
        rows reported so far
        """
class FusedCamera:
    """
    A calibrated camera of a fused scene: name, ground plane, image size [px].
    """
    def __init__(self, name: str, plane: GroundPlane, width: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height(self) -> float:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def plane(self) -> GroundPlane:
        ...
    @property
    def width(self) -> float:
        ...
class CameraReport:
    """
    What one camera saw of the fused tracks in one frame (rows as the tracks).
    """
    @property
    def boxes(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 4) the detection that updated each track in this camera, else its predicted person box there; NaN where the camera does not see it
        """
    @property
    def detect_factor(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (K,) field-of-view share times occlusion factor at this camera's update
        """
    @property
    def detection(self) -> list[int]:
        """
        (K,) row of this camera's boxes that updated each track, or -1
        """
    @property
    def off_ground(self) -> int:
        """
        detections left out: their foot point sees no ground
        """
    @property
    def present(self) -> bool:
        """
        the camera had a frame at this time
        """
class FusedFrameResult:
    """
    The fused world tracks of one frame.
    """
    @property
    def births(self) -> list[int]:
        ...
    @property
    def cameras(self) -> list[CameraReport]:
        """
        one CameraReport per camera
        """
    @property
    def confirmed(self) -> list[int]:
        ...
    @property
    def deaths(self) -> list[int]:
        ...
    @property
    def existence(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def frame(self) -> int:
        ...
    @property
    def ids(self) -> list[int]:
        """
        (K,) track ids, one identity per person across the cameras
        """
    @property
    def misses(self) -> list[int]:
        ...
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 2) ground x, y [m]
        """
    @property
    def reported(self) -> numpy.typing.NDArray[numpy.bool]:
        """
        (K,) bool: the tracks written to results under config.report
        """
    @property
    def timestamp(self) -> float:
        ...
    @property
    def used_detections(self) -> int:
        ...
    @property
    def velocities(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 2) [m/s]
        """
class FusedTracker:
    """
    JIPDA on one ground plane with the detections of several calibrated
    cameras: per camera its own measurement covariances, P_D (field of
    view, occlusion by nearer tracks in that view, learned base rate) and
    clutter density; sequential per-camera updates (pedtrack/runtime/fusion.hpp).
    """
    def __init__(self, config: TrackerConfig, cameras: collections.abc.Sequence[FusedCamera], noise: FootPointNoise = ...) -> None:
        ...
    def reset(self) -> None:
        ...
    def step(self, frames: dict, timestamp: typing.SupportsFloat | typing.SupportsIndex | None = None) -> FusedFrameResult:
        """
        One frame: {camera name: (boxes (N, 4) x1, y1, x2, y2, scores (N,))} for the cameras
        that have a frame at this time (a camera left out is no evidence; one with no boxes
        missed every track it sees), updated in that order. Returns a FusedFrameResult.
        Raises ValueError naming the camera and the row, leaving the tracker unchanged.
        """
    @property
    def camera_areas(self) -> list[float]:
        """
        V of each camera [m^2] (GroundPlane.clutter_area)
        """
    @property
    def cameras(self) -> list[FusedCamera]:
        ...
    @property
    def config(self) -> TrackerConfig:
        ...
def appearance_kappa_from_mean(mean_similarity: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    The kappa whose mean similarity coth(k) - 1/k equals the argument (in (-1, 1)).
    """
def appearance_log_density(s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], kappa: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    log p(s | kappa) = kappa s - log(2 sinh(kappa) / kappa), elementwise.
    """
def appearance_log_ratio(s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], kappa_same: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], kappa_other: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    log rho(s) = log p(s | kappa_same) - log p(s | kappa_other), elementwise.
    """
def camera_motion_matrix(affine: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    T (4, 4): the map of A on the interleaved state [x, vx, y, vy].
    """
def camera_motion_state(mean: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], covariance: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], affine: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
    """
    A kinematic state [x, vx, y, vy] carried by the camera motion p' = A p + t: returns
    (T mean + (t_x, 0, t_y, 0), T covariance T^T) with T the map of A on positions and
    velocities. affine: (2, 3) [A | t] or (3, 3) with last row (0, 0, 1).
    """
def chi2_cdf(x: typing.SupportsFloat | typing.SupportsIndex, dof: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Chi-square CDF F(x; dof) = P(dof/2, x/2) (regularised lower incomplete gamma).
    Raises ValueError for dof < 1 or x = nan.
    """
def chi2_quantile(p: typing.SupportsFloat | typing.SupportsIndex, dof: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Inverse chi-square CDF: x with F(x; dof) = p, p in (0, 1), dof >= 1.
    A few 1e-15 relative accuracy for dof <= 100 and p in [1e-10, 1 - 1e-12].
    """
def config_for_ground_plane(config: TrackerConfig, seqinfo: os.PathLike | str | bytes, calibration: Calibration, foot_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] = ...) -> TrackerConfig:
    """
    The config with surveillance_area = the calibration's surveillance area [m^2] in the
    sequence's image (at the detections' foot_points (N, 2) pixels when given) and
    default_dt = 1 / frameRate.
    """
def config_for_sequence(config: TrackerConfig, seqinfo: os.PathLike | str | bytes) -> TrackerConfig:
    """
    The config with surveillance_area = image area and default_dt = 1 / frameRate read from
    a seqinfo.ini.
    """
def config_keys() -> list[str]:
    """
    Every key of TrackerConfig.set() / get(), in the order of config.hpp: 'method',
    'kinematic.sigma_q', ..., 'default_dt'.
    """
def cv_process_noise(sigma_q: typing.SupportsFloat | typing.SupportsIndex, dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    Q(dt) = sigma_q^2 blockdiag(G G^T, G G^T), G = [dt^2/2, dt]: shape (4, 4).
    """
def cv_transition(dt: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]:
    """
    F(dt) of the constant-velocity model, shape (4, 4), state [x, vx, y, vy].
    """
def fit_appearance_kappa(similarities: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
    """
    Maximum-likelihood kappa of p(s | k) = k exp(k s) / (2 sinh k) from cosine similarities
    s (n,) in [-1, 1]: the root of coth(k) - 1/k = mean(s). Fit kappa_same on pairs of one
    identity and kappa_other on pairs of different identities. Raises ValueError on values
    outside [-1, 1], an empty array, or all values equal to 1 (or -1).
    """
def foot_points_to_ground(plane: GroundPlane, boxes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], noise: FootPointNoise = ...) -> tuple[typing.Any, numpy.typing.NDArray[numpy.float64]]:
    """
    Foot points (bottom centres) of boxes (N, 4) x1, y1, x2, y2 on the ground: positions
    (N, 2) [m] and covariances (N, 2, 2) [m^2] propagated from the pixel noise.
    """
def format_results(frame: typing.Any, ids: typing.Any, boxes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scores: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> str:
    """
    The text write_results() writes for these rows, with the same checks: one line per row.
    Rows are formatted one by one, so the texts of consecutive frames concatenate to the
    file of all of them (the incremental writer of live sources appends them).
    """
def frame_ranges(frame: typing.Any, num_frames: typing.SupportsInt | typing.SupportsIndex | None = None) -> numpy.typing.NDArray[numpy.int64]:
    """
    For frames 1..num_frames (default: the last frame), the [begin, end) rows of each frame
    in the ascending frame column: int64 (num_frames, 2), row f - 1 for frame f, begin == end
    for a frame without rows.
    """
def gate_threshold(p_gate: typing.SupportsFloat | typing.SupportsIndex, measurement_dim: typing.SupportsInt | typing.SupportsIndex) -> float:
    """
    Gate threshold gamma with P(d^2 <= gamma) = P_G for a measurement of dimension
    measurement_dim: the chi-square quantile of p_gate.
    """
def jipda_association(likelihood: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], existence: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], p_detect: typing.SupportsFloat | typing.SupportsIndex, p_gate: typing.SupportsFloat | typing.SupportsIndex, clutter_density: typing.SupportsFloat | typing.SupportsIndex, max_exact_nodes: typing.SupportsInt | typing.SupportsIndex = 262144, belief_propagation_work: typing.SupportsFloat | typing.SupportsIndex = 1048576.0, max_frame_nodes: typing.SupportsInt | typing.SupportsIndex = 1048576) -> JipdaResult:
    """
    JIPDA association of T tracks and M measurements (exact per cluster, loopy belief
    propagation past max_exact_nodes tree nodes within belief_propagation_work edge updates
    per cluster, inf: to convergence; and past max_frame_nodes tree nodes for all clusters
    together, in cluster order; see pedtrack/association/jipda.hpp).
    
    likelihood: (T, M) float64, g_ij = N(z_i; z^_j, S_j) / P_G inside the gate, 0 outside.
    existence: (T,) float64, predicted existence r_j in [0, 1].
    p_detect: P_D in (0, 1]; p_gate: P_G in (0, 1); clutter_density: lambda > 0.
    Returns a JipdaResult. Raises ValueError naming the bad argument.
    """
def kalman_predict(mean: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], covariance: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], transition: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], process_noise: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 4]"]]:
    """
    Kalman prediction x = F x, P = F P F^T + Q. Returns (mean (4,), covariance (4, 4)).
    """
def kalman_update(mean: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], covariance: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], measurement: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], measurement_matrix: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], measurement_noise: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> dict:
    """
    Kalman update (Joseph form) with one position measurement. Returns a dict with mean (4,),
    covariance (4, 4), residual (2,), predicted_measurement (2,), innovation_covariance (2, 2),
    gain (4, 2), mahalanobis2 and log_likelihood (floats).
    """
def linear_assignment(cost: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.int64], numpy.typing.NDArray[numpy.int64], float]:
    """
    Rectangular linear assignment minimising the total cost.
    
    cost: (rows, cols) float64; +inf forbids a pair, nan and -inf raise ValueError.
    Finds the largest matching of allowed pairs and, among those, the cheapest (shortest
    augmenting paths, Crouse 2016). Returns (row_to_col int64 (rows,), col_to_row int64
    (cols,), total_cost float) with -1 marking an unassigned row or column.
    """
def ltwh_to_xyxy(ltwh: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Boxes (N, 4) left, top, width, height -> (N, 4) x1, y1, x2, y2 with x2 = left + width,
    y2 = top + height: read_detections() rows to what Tracker.step() takes. A new float64
    array; an empty (0,) or (0, 4) input gives (0, 4).
    """
def polygon_area(polygon: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
    """
    Area of a simple polygon (K, 2) (shoelace formula).
    """
def position_measurement_matrix() -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 4]"]:
    """
    H = [[1, 0, 0, 0], [0, 0, 1, 0]], shape (2, 4).
    """
def position_measurement_noise(sigma_r: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 2]"]:
    """
    R = sigma_r^2 I, shape (2, 2).
    """
def preset_config(name: str) -> TrackerConfig:
    """
    A named preset (see preset_names()):
      'image': TrackerConfig::image_plane(), the default: pixels, every detection, score as evidence, P_D and clutter learned from the stream (any detector)
      'mot15-frcnn': TrackerConfig::mot15_frcnn(): fixed values tuned in-sample on MOT15 frcnn.txt (score threshold 0.9)
      'mot15-acf': TrackerConfig::mot15_acf(): mot15_frcnn() re-tuned in-sample on MOT15's ACF det.txt (score threshold 30)
      'paper': TrackerConfig{}: the paper's ground-plane values (metres, seconds)
      'ground': TrackerConfig::ground_plane(): the paper's metre values, every detection, score as evidence, P_D and clutter learned (with --calibration: per-detection ground covariance)
    """
def preset_names() -> list[str]:
    """
    The names preset_config() accepts, in order.
    """
def presets() -> dict:
    """
    {name: one-line description} of every preset, in order.
    """
def read_calibration(path: os.PathLike | str | bytes, camera: str = '', default_units: str = 'mm') -> Calibration:
    """
    Read a calibration JSON file (cameras with K, dist, R, t, or a homography; see
    pedtrack/io/calibration_file.hpp). camera: name ('' = the first); default_units: the
    length unit when the file has no "units". ValueError names the file, line and field.
    """
def read_camera_motion(path: os.PathLike | str | bytes, num_frames: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    Read a camera-motion file (lines frame, a11, a12, tx, a21, a22, ty; '#' comments and a
    header allowed) for a sequence of num_frames frames (seqLength, >= 1).
    
    Returns float64 (num_frames, 2, 3): row f - 1 the affine [A | t] mapping frame f - 1
    pixels p to frame f pixels A p + t, all NaN for a frame without a line (always frame 1).
    Raises ValueError '<path>:<line>: ...' for a bad line (7 fields; frame an integer in
    [2, num_frames], given once; finite values; A invertible) and OSError when the file
    cannot be opened.
    """
def read_detections(path: os.PathLike | str | bytes) -> dict:
    """
    Read a MOTChallenge detection file (frame, id, left, top, width, height, score[, x, y, z]).
    
    Returns a dict sorted by frame (stable): frame int64 (N,) >= 1; boxes float64 (N, 4) left,
    top, width, height in pixels; scores float64 (N,); world float64 (N, 3) for 10-field files
    (-1 = unknown) or (N, 0) for 7-field files; line int64 (N,) source line numbers.
    Raises ValueError '<path>:<line>: field <k> (<name>) must be ..., got '<text>'' on
    malformed input and OSError when the file cannot be opened.
    """
def read_ground_truth(path: os.PathLike | str | bytes) -> dict:
    """
    Read MOTChallenge ground truth: MOT15 (10 fields: ..., consider, x, y, z) or MOT16/17/20
    (9 fields: ..., consider, class, visibility). Returns a dict sorted by frame: frame, id
    int64 (N,); boxes float64 (N, 4) left, top, width, height [px]; consider int64 (N,) 1 to
    evaluate, 0 to ignore; class int64 (N,) (-1 for MOT15); visibility float64 (N,) in [0, 1]
    (-1 for MOT15); world float64 (N, 3) for MOT15 (-1 = unknown) or (N, 0); line int64 (N,).
    """
def read_results(path: os.PathLike | str | bytes, num_frames: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
    """
    Read a MOTChallenge tracker result file. Ids must be >= 1 and unique within a frame; when
    num_frames > 0, frames must lie in [1, num_frames]. Returns a dict sorted by frame: frame
    and id int64 (N,), boxes float64 (N, 4) left, top, width, height [px], scores float64
    (N,), line int64 (N,), world float64 (N, 2) columns 8-9 (x, y; -1 = unknown) of 10-field
    files, else (N, 0). Raises ValueError / OSError as read_detections.
    """
def read_seqinfo(path: os.PathLike | str | bytes) -> dict:
    """
    Read the [Sequence] section of a seqinfo.ini. Returns a dict: name, im_dir, im_ext (str),
    frame_rate (float, frames/s), seq_length, im_width, im_height (int, frames and pixels).
    Every key is required; ValueError names a missing key or a bad value.
    """
def report_mask(result: FrameResult, config: TrackerConfig) -> numpy.typing.NDArray[numpy.bool]:
    """
    (K,) bool: which tracks of a FrameResult config.report writes (only_confirmed,
    max_misses, min_existence for JIPDA), without the learned coasting rule
    (report.learn_coasting, which needs every frame: IdLinker.keep gives the rows of
    pedtrack track). config: the tracker's TrackerConfig.
    """
def surveillance_area(calibration: Calibration, width: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, foot_points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"] = ...) -> float:
    """
    Surveillance area V [m^2]: the calibration's polygon, or GroundPlane.clutter_area_at
    the detections' foot_points (N, 2) when given, or GroundPlane.clutter_area.
    """
def track_sequence(detections: os.PathLike | str | bytes, seqinfo: os.PathLike | str | bytes, config: TrackerConfig, area_from_seqinfo: bool = True) -> dict:
    """
    Track a MOTChallenge detection file over the sequence described by seqinfo.ini.
    
    Returns a dict: frame (R,) int64, ids (R,) int64, boxes (R, 4) float64 left, top, width,
    height, scores (R,) and stats (dict). Pass frame, ids, boxes, scores to write_results().
    With area_from_seqinfo the surveillance area is the image area and the default time
    step 1 / frameRate.
    """
def track_sequence_to_file(detections: os.PathLike | str | bytes, seqinfo: os.PathLike | str | bytes, config: TrackerConfig, output: os.PathLike | str | bytes, area_from_seqinfo: bool = True) -> dict:
    """
    track_sequence() writing its rows to the result file `output` as write_results() would
    (the same bytes), reading the detections and writing the rows frame by frame: constant
    memory in the sequence length. The file is replaced atomically when the run succeeds
    and left as it was when it fails; its folder must exist. Returns a dict: rows (int) and
    stats (track_sequence's).
    """
def validation_matrix(d2: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], threshold: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.bool], "[m, n]"]:
    """
    Validation matrix: d2 (tracks, measurements) float64 squared Mahalanobis distances ->
    bool array of the same shape, True where d2 <= threshold (nan is outside).
    """
def write_camera_motion(path: os.PathLike | str | bytes, affines: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], ok: typing.Any = None) -> None:
    """
    Write a camera-motion file atomically (a header line, then frame, a11, a12, tx, a21, a22,
    ty for each frame with a motion, ascending; shortest round-trip numbers, so
    read_camera_motion gives back the same doubles).
    
    affines: float64 (F, 2, 3), row k the motion [A | t] into frame k + 1 (p' = A p + t from
    frame k pixels). ok: bool (F,), the rows to write (a frame without a row gets no motion);
    None writes every row that is not all NaN (what read_camera_motion returns). Row 0
    (frame 1) must not be written. Raises ValueError, naming the frame, for a written row
    that is not finite or whose A is not invertible (nothing is written), and OSError when
    the file cannot be written.
    """
def write_results(path: os.PathLike | str | bytes, frame: typing.Any, ids: typing.Any, boxes: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], scores: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], world: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None) -> None:
    """
    Write a MOTChallenge result file (frame, id, left, top, width, height, conf, -1, -1, -1)
    atomically: a temporary file in the same folder renamed over path, so a failure leaves an
    earlier file intact. frame, ids: integer (N,) >= 1 with (frame, id) unique; boxes float64
    (N, 4) left, top, width, height [px]; scores (N,). Rows are written in the given order,
    numbers in shortest round-trip form. world: (N, 2) float64 ground x, y [m] written in
    columns 8-9 (3DMOT2015), or None for -1. Raises ValueError on invalid input (nothing is
    written) and OSError when the file cannot be written (e.g. the folder does not exist).
    """
__version__: str = '0.1.0'
