"""Writes tests/golden/frames_results.json: the SHA-256 of the result files of the frame-driven
runs (camera motion compensation estimated from the frames, embeddings computed from the
frames) on the first frames of ADL-Rundle-6, for JIPDA with appearance and for GNN with
appearance. The regression oracle of tests/python/test_golden.py for the paths that feed the
sequence runner frame by frame. Regenerate only for an intended change of behaviour:

    python tests/golden/make_golden_frames.py $PEDTRACK_DATA
"""

from __future__ import annotations

import hashlib
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

import pedtrack_cpp
from pedtrack_cpp import camera

#: Frames of ADL-Rundle-6 used (the optical flow of all 525 takes a minute on 2 cores).
MAX_FRAMES = 120
SEQUENCE = "MOT15/train/ADL-Rundle-6"


def colour_embedder(frame: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """A deterministic stand-in for the embedding net: the mean BGR colour of a 4 x 2 grid of
    cells of each box (24 dimensions), centred by 128."""
    h, w = frame.shape[:2]
    out = np.zeros((len(boxes), 24))
    for n, (x1, y1, x2, y2) in enumerate(boxes):
        xs = np.clip(np.linspace(x1, x2, 3), 0, w).astype(int)
        ys = np.clip(np.linspace(y1, y2, 5), 0, h).astype(int)
        cells = []
        for a in range(4):
            for b in range(2):
                cell = frame[ys[a]:max(ys[a + 1], ys[a] + 1), xs[b]:max(xs[b + 1], xs[b] + 1)]
                cells.append(cell.reshape(-1, 3).mean(axis=0) if cell.size else np.zeros(3))
        out[n] = np.concatenate(cells) - 128.0
    return out


def configs() -> dict[str, pedtrack_cpp.TrackerConfig]:
    jipda = pedtrack_cpp.TrackerConfig.mot15_frcnn()
    jipda.appearance = pedtrack_cpp.AppearanceConfig(kappa_same=20.0, kappa_other=5.0)
    def gnn_config(**memory):
        c = pedtrack_cpp.TrackerConfig.mot15_frcnn()
        c.method = pedtrack_cpp.Method.gnn
        c.gnn = pedtrack_cpp.GnnConfig(appearance_weight=0.5, kinematic_gate=True,
                                       max_appearance_distance=0.5, confirm_hits=2,
                                       max_misses=10, p_gate=0.99999, **memory)
        return c

    gnn = gnn_config()
    gallery = gnn_config(memory=pedtrack_cpp.EmbeddingMemory.gallery, gallery_size=4)
    return {"jipda-appearance": jipda, "gnn-appearance": gnn, "gnn-gallery": gallery}


def cases():
    """(name, config, cmc, with embeddings)."""
    for name, config in configs().items():
        yield f"{name}/cmc", config, True, True
        yield f"{name}/static", config, False, True
    plain = pedtrack_cpp.TrackerConfig.mot15_frcnn()
    yield "jipda/cmc", plain, True, False


def run(data: Path, config, cmc: bool, embeddings: bool) -> bytes:
    seq = data / SEQUENCE
    result = camera.track_sequence_with_images(
        seq, seq / "det" / "frcnn.txt", config, cmc, method="flow", max_frames=MAX_FRAMES,
        embedder=colour_embedder if embeddings else None)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "r.txt"
        pedtrack_cpp.write_results(path, result["frame"], result["ids"], result["boxes"],
                                   result["scores"])
        return path.read_bytes()


def main(argv: list[str]) -> int:
    data = Path(argv[1])
    out = {name: hashlib.sha256(run(data, c, cmc, e)).hexdigest()
           for name, c, cmc, e in cases()}
    path = Path(__file__).with_name("frames_results.json")
    path.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {path}: {len(out)} result files")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
