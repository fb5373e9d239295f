"""pedtrack_cpp.models.mot: MOT15 / MOT16-17 ground truth and sequence folders."""

import numpy as np
import pytest

from _models_data import mini, mot17_09_gt

from pedtrack_cpp.models.mot import load_sequence, read_gt


def test_mot17_columns(tmp_path):
    path = tmp_path / "gt.txt"
    path.write_text("2,7,10,20,30,60,1,1,0.25\n1,3,1.5,2.5,10,20,0,12,1.0\n1,2,0,0,5,5,1,1,1\n")
    gt = read_gt(path)
    np.testing.assert_array_equal(gt.frames, [1, 1, 2])
    np.testing.assert_array_equal(gt.ids, [2, 3, 7])
    np.testing.assert_array_equal(gt.boxes[1], [1.5, 2.5, 10, 20])
    np.testing.assert_array_equal(gt.considered, [True, False, True])
    np.testing.assert_array_equal(gt.classes, [1, 12, 1])
    np.testing.assert_array_equal(gt.visibility, [1.0, 1.0, 0.25])
    assert gt.has_visibility
    np.testing.assert_array_equal(gt.pedestrians(), [0, 2])
    np.testing.assert_array_equal(gt.pedestrians(min_visibility=0.5), [0])


def test_mot15_columns(tmp_path):
    path = tmp_path / "gt.txt"
    path.write_text("1,1,10,20,30,60,1,-1,-1,-1\n1,2,10,20,30,60,0,-1,-1,-1\n")
    gt = read_gt(path)
    assert not gt.has_visibility
    np.testing.assert_array_equal(gt.pedestrians(min_visibility=0.5), [0])


def test_errors_name_path_and_line(tmp_path):
    """The C++ reader's messages (pedtrack/io/mot.hpp), unchanged."""
    path = tmp_path / "gt.txt"
    cases = [("1,1,10,20,30,60,1,1,1\n1,2,3\n", "2: expected 9 fields as on line 1, got 3"),
             ("1,2,3\n", "1: expected 9 or 10 fields, got 3"),
             ("1,1,10,20,30,60,1,1,x\n", "1: field 9 (visibility) must be a number in [0, 1], "
              "got 'x'"),
             ("1,1,10,20,30,60,2,1,1\n", "1: field 7 (consider) must be 0 or 1, got '2'")]
    for text, message in cases:
        path.write_text(text)
        with pytest.raises(ValueError) as info:
            read_gt(path)
        assert str(info.value) == f"{path}:{message}"
    missing = tmp_path / "none.txt"
    with pytest.raises(FileNotFoundError) as info:
        read_gt(missing)
    assert str(info.value) == f"{missing}: ground-truth file not found"


def test_rows_sorted_by_frame_then_id_keep_file_order_within_a_pair(tmp_path):
    path = tmp_path / "gt.txt"
    path.write_text("2,5,0,0,1,1,1,1,1\n1,9,0,0,2,2,1,1,1\n1,4,0,0,3,3,1,1,1\n"
                    "1,4,0,0,4,4,1,1,1\n")
    gt = read_gt(path)
    np.testing.assert_array_equal(gt.frames, [1, 1, 1, 2])
    np.testing.assert_array_equal(gt.ids, [4, 4, 9, 5])
    np.testing.assert_array_equal(gt.boxes[:, 2], [3, 4, 2, 1])


def test_seqinfo_gives_the_image_folder_extension_and_size(tmp_path):
    seq = tmp_path / "Walk"
    (seq / "gt").mkdir(parents=True)
    (seq / "gt" / "gt.txt").write_text("1,1,0,0,5,5,1,1,1\n")
    (seq / "frames").mkdir()
    (seq / "seqinfo.ini").write_text("[Sequence]\nname=Walk\nimDir=frames\nframeRate=10\n"
                                     "seqLength=3\nimWidth=640\nimHeight=480\nimExt=.png\n")
    loaded = load_sequence(seq)
    assert loaded.image_dir == seq / "frames" and loaded.image_ext == ".png"
    assert loaded.image_size() == (480, 640)
    (seq / "seqinfo.ini").write_text("[Sequence]\nname=Walk\nimDir=frames\n")
    with pytest.raises(ValueError) as info:  # the C++ reader needs every key
        load_sequence(seq)
    assert str(info.value) == f"{seq / 'seqinfo.ini'}:1: [Sequence] has no key 'frameRate'"


@pytest.mark.data
def test_real_sequences(data):
    seq = load_sequence(mini(data, "MOT17-05"))
    assert seq.name == "MOT17-05-FRCNN" and seq.image_size() == (480, 640)
    np.testing.assert_array_equal(seq.available_frames(), np.arange(1, 7))
    assert seq.gt.has_visibility and len(seq.gt) == 73
    assert seq.frame_path(3).is_file()
    adl = load_sequence(data / "MOT15" / "train" / "ADL-Rundle-6", gt_path=mot17_09_gt(data))
    assert len(adl.available_frames()) == 525 and adl.gt.has_visibility
