"""Defaults of the Python-only model code, in one place.

The tracker's thresholds live in the C++ configuration structs (``pedtrack_cpp.DetectionConfig``
etc.) and are read from there; this module holds only what exists only in Python: network input
sizes and the training hyperparameters of the paper (Bicanic et al., Sec. II, "Details of training
correspondence embedding") and of our detector fine-tuning recipe.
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
#: ground-truth box) instead of another identity; not given in the paper.
EASY_NEGATIVE_PROB = 0.25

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
#: Gradients are clipped to this global L2 norm (keeps early steps of a new head stable).
DETECTOR_MAX_GRAD_NORM = 10.0

#: COCO category index of "person" in torchvision's 91-entry COCO label list.
COCO_PERSON_INDEX = 1
