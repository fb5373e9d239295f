"""A frame loop in Python: a detection file, one Tracker.step per frame, the reported tracks.

    python examples/python_loop.py [--sequence ADL-Rundle-6] [--out out/examples]

The loop writes the rows ``pedtrack track SEQ --det frcnn.txt`` writes (the same configuration
and report rule), to ``<out>/<sequence>.txt``.
"""

import numpy as np

import pedtrack_cpp as pt
from _common import arguments

args = arguments(__doc__.splitlines()[0])
seqinfo = pt.read_seqinfo(args.seq / "seqinfo.ini")

# ---- the loop ----------------------------------------------------------------------------------
config = pt.config_for_sequence(pt.preset_config("image"), args.seq / "seqinfo.ini")
tracker = pt.Tracker(config)
linker = pt.IdLinker(config)                                            # what it writes
detections = pt.read_detections(args.seq / "det" / "frcnn.txt")  # boxes: left, top, width, height
rows = []
for frame, dets in pt.iter_frames(detections, seqinfo["seq_length"]):  # every frame, even empty
    boxes = pt.ltwh_to_xyxy(dets["boxes"])                              # step takes x1, y1, x2, y2
    result = tracker.step(boxes, dets["scores"], timestamp=(frame - 1) / seqinfo["frame_rate"])
    ids = linker.ids(result)                                            # pedtrack track's ids
    keep = linker.keep                                                  # and rows
    rows += [(frame, i, b, r) for i, b, r in zip(ids[keep], result.boxes[keep],
                                                  result.existence[keep])]
# -----------------------------------------------------------------------------------------------

frame, ids, xyxy, existence = (np.array(c) for c in zip(*rows))
ltwh = np.column_stack([xyxy[:, :2], xyxy[:, 2:] - xyxy[:, :2]])
path = args.out / f"{args.sequence}.txt"
pt.write_results(path, frame, ids, ltwh, existence)
print(f"{args.sequence}: {len(rows)} rows, {len(set(ids.tolist()))} tracks -> {path}")
