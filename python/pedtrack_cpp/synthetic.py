"""A synthetic pedestrian scene in the image plane, for the demo, tests and benchmarks.

Walkers move on a 1920 x 1080 image with piecewise-constant velocity: each frame a walker turns
with probability ``turn_probability`` (new heading uniform, new speed 0.3 to 1.2 box heights per
second). Boxes are 80 to 220 px high with aspect 0.41 (MOT pedestrians). Each walker is detected
with probability ``p_detect``, its box jittered by ``jitter`` box heights; ``clutter_rate``
false detections per frame (Poisson) fall uniformly in the image. Walkers enter and leave
through the image border.

Everything is in MOTChallenge conventions: frames are 1-based, ground-truth and detection rows
are (frame, id, left, top, width, height, score/conf, -1, -1, -1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SceneConfig", "Scene", "make_scene"]


@dataclass(frozen=True)
class SceneConfig:
    """Parameters of the synthetic scene (documented in the module docstring)."""

    frames: int = 300
    frame_rate: float = 30.0
    width: int = 1920
    height: int = 1080
    walkers: int = 12
    p_detect: float = 0.9
    clutter_rate: float = 1.0
    jitter: float = 0.03
    turn_probability: float = 0.01
    seed: int = 0


@dataclass
class Scene:
    """Ground truth and detections of a synthetic scene.

    ``gt`` and ``detections`` are float64 arrays of MOTChallenge rows (M, 10); the boxes are
    (left, top, width, height) pixels; ``detections[:, 1]`` is -1 and column 6 is the score.
    """

    config: SceneConfig
    gt: np.ndarray
    detections: np.ndarray


def make_scene(config: SceneConfig = SceneConfig()) -> Scene:
    rng = np.random.default_rng(config.seed)
    c = config
    gt_rows, det_rows = [], []
    n = c.walkers
    heights = rng.uniform(80, 220, n)
    # foot points anywhere in the image; velocities in box heights per second
    feet = np.column_stack([rng.uniform(0, c.width, n), rng.uniform(c.height * 0.3, c.height, n)])
    heading = rng.uniform(0, 2 * np.pi, n)
    speed = rng.uniform(0.3, 1.2, n)
    ids = np.arange(1, n + 1)
    next_id = n + 1
    dt = 1.0 / c.frame_rate
    for frame in range(1, c.frames + 1):
        turn = rng.random(n) < c.turn_probability
        heading[turn] = rng.uniform(0, 2 * np.pi, turn.sum())
        speed[turn] = rng.uniform(0.3, 1.2, turn.sum())
        vel = np.column_stack([np.cos(heading), 0.35 * np.sin(heading)]) * (speed * heights)[:, None]
        feet = feet + vel * dt
        # walkers whose box has left the image are replaced by a new identity at the border
        w = 0.41 * heights
        out = (feet[:, 0] + w / 2 < 0) | (feet[:, 0] - w / 2 > c.width) | (feet[:, 1] < heights) | (
            feet[:, 1] > c.height + heights / 2
        )
        for i in np.flatnonzero(out):
            heights[i] = rng.uniform(80, 220)
            side = rng.integers(2)
            feet[i] = [0.0 if side == 0 else float(c.width), rng.uniform(c.height * 0.4, c.height)]
            heading[i] = rng.uniform(-0.6, 0.6) + (0.0 if side == 0 else np.pi)
            ids[i] = next_id
            next_id += 1
        w = 0.41 * heights
        left, top = feet[:, 0] - w / 2, feet[:, 1] - heights
        for i in range(n):
            gt_rows.append([frame, ids[i], left[i], top[i], w[i], heights[i], 1, 1, 1, -1])
            if rng.random() < c.p_detect:
                j = rng.normal(0, c.jitter, 4) * heights[i]
                det_rows.append([frame, -1, left[i] + j[0], top[i] + j[1], max(w[i] + j[2], 4.0),
                                 max(heights[i] + j[3], 8.0), rng.uniform(0.96, 1.0), -1, -1, -1])
        for _ in range(rng.poisson(c.clutter_rate)):
            h = rng.uniform(80, 220)
            det_rows.append([frame, -1, rng.uniform(0, c.width - 0.41 * h), rng.uniform(0, c.height - h),
                             0.41 * h, h, rng.uniform(0.95, 1.0), -1, -1, -1])
    return Scene(config, np.array(gt_rows, float), np.array(det_rows, float).reshape(-1, 10))
