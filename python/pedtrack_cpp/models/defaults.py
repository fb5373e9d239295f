"""Defaults of the Python-only model code, in one place.

The tracker's thresholds live in the C++ configuration structs (``pedtrack_cpp.DetectionConfig``
etc.) and are read from there; this module holds only what exists only in Python: network input
sizes and the training hyperparameters of the paper (Bicanic et al., Sec. II, "Details of training
correspondence embedding") and of our detector fine-tuning recipe. The model functions and the
model commands of the ``pedtrack`` CLI (``models/cli.py``) take their defaults from here.

Each value says where it comes from: the paper, a cited source, or "convention" (a usual choice
that was not tuned; none of the values below was tuned on held-out data).
"""

from __future__ import annotations

import math

#: Crop size fed to the correspondence embedding, (height, width) in pixels (paper: 224 x 96).
CROP_SIZE: tuple[int, int] = (224, 96)
#: Output dimension of the correspondence embedding (paper: 64).
EMBEDDING_DIM = 64
#: Residual blocks of ResNet-18 kept in the embedding trunk (paper: RB1 + RB2).
EMBEDDING_BLOCKS = 2

#: Angular loss half-angle alpha [rad]. Wang et al. (ICCV 2017) report the best results for
#: alpha in 36..55 degrees; 45 degrees gives 4 tan^2(alpha) = 4.
ANGULAR_ALPHA = math.radians(45.0)
#: Margin m of the angular loss. On unit vectors with a perfect positive (r = p) the loss
#: m - 8 tan^2(alpha) (1 - r.q) vanishes iff r.q <= 1 - m / (8 tan^2 alpha); with alpha = 45 deg
#: and m = 4 the negative must be at least 60 degrees away (r.q <= 0.5), and a negative
#: orthogonal to r and p satisfies the loss iff r.p >= 0 (see angular_loss).
ANGULAR_MARGIN = 4.0

#: Sampling of training triplets (paper): boxes less visible than this are dropped ...
MIN_VISIBILITY = 0.5
#: ... and positives are the same identity less than this many frames away.
MAX_POSITIVE_GAP = 4
#: Probability that a triplet's negative is an easy negative (a random box intersecting no
#: ground-truth box) instead of another identity; not given in the paper (convention).
EASY_NEGATIVE_PROB = 0.25
#: Easy-negative boxes drawn per frame for the sampler's pool (convention: a few per frame, so
#: the pool grows with the sequence; not in the paper).
EASY_NEGATIVES_PER_FRAME = 4
#: Fraction of each sequence's frames (its last ones) held out for early stopping when no
#: validation sequence is given. The paper holds out whole sequences (MOT16-02, -04, -05);
#: 0.2 is the usual 80/20 split (convention).
EMBEDDING_VAL_FRACTION = 0.2

#: Optimiser of the embedding (paper): Adam, fixed learning rate and weight decay, 10 epochs.
EMBEDDING_LR = 1e-4
EMBEDDING_WEIGHT_DECAY = 1e-4
EMBEDDING_EPOCHS = 10
EMBEDDING_BATCH_SIZE = 32
#: Epochs without a validation improvement before early stopping.
EMBEDDING_PATIENCE = 3

#: Detector fine-tuning (torchvision's reference recipe scaled to small batches): SGD with
#: momentum, linear warm-up, cosine decay, gradient clipping.
DETECTOR_LR = 0.005
DETECTOR_MOMENTUM = 0.9
DETECTOR_WEIGHT_DECAY = 1e-4
DETECTOR_EPOCHS = 10
DETECTOR_BATCH_SIZE = 2
DETECTOR_WARMUP_STEPS = 100
#: Gradients are clipped to this global L2 norm (keeps early steps of a new head stable;
#: convention).
DETECTOR_MAX_GRAD_NORM = 10.0
#: Probability of a random horizontal flip of a training image (convention: torchvision's
#: detection reference, RandomHorizontalFlip(0.5)).
DETECTOR_FLIP_PROB = 0.5
#: Shorter image side the detector resizes to and bound on the longer side [px]: torchvision's
#: Mask R-CNN defaults (GeneralizedRCNNTransform), which its COCO weights were trained with.
DETECTOR_MIN_SIZE = 800
DETECTOR_MAX_SIZE = 1333
#: Trainable ResNet stages (of 5, counted from the last) with and without pretrained weights:
#: torchvision's defaults for maskrcnn_resnet50_fpn (convention).
DETECTOR_TRAINABLE_LAYERS_PRETRAINED = 3
DETECTOR_TRAINABLE_LAYERS_SCRATCH = 5
#: Training boxes narrower or lower than this after clipping to the image are dropped [px]
#: (convention: degenerate boxes give no regression target).
DETECTOR_MIN_BOX_SIDE = 1.0

#: Frames per forward pass of ``detect`` and crops per forward pass of ``embed_boxes`` and of
#: the embedding evaluation (convention: memory, not results; the outputs do not depend on it).
DETECT_BATCH_SIZE = 4
EMBED_BATCH_SIZE = 64

#: Frame separations at which eval-embedding compares same-identity pairs. The paper's Fig. 3
#: shows the similarity of one object at consecutive time steps up to a separation of five
#: frames (Sec. IV); 1, 3 and 5 sample that range (convention).
EVAL_GAPS: tuple[int, ...] = (1, 3, 5)

#: COCO category index of "person" in torchvision's 91-entry COCO label list.
COCO_PERSON_INDEX = 1
