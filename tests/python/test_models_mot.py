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
    path = tmp_path / "gt.txt"
    path.write_text("1,1,10,20,30,60,1,1,1\n1,2,3\n")
    with pytest.raises(ValueError, match=f"{path}:2: expected 9 .* got 3"):
        read_gt(path)
    path.write_text("1,1,10,20,30,60,1,1,x\n")
    with pytest.raises(ValueError, match=f"{path}:1: not comma-separated numbers"):
        read_gt(path)
    with pytest.raises(FileNotFoundError, match=f"{tmp_path / 'none.txt'}: ground-truth file"):
        read_gt(tmp_path / "none.txt")


@pytest.mark.data
def test_real_sequences(data):
    seq = load_sequence(mini(data, "MOT17-05"))
    assert seq.name == "MOT17-05-FRCNN" and seq.image_size() == (480, 640)
    np.testing.assert_array_equal(seq.available_frames(), np.arange(1, 7))
    assert seq.gt.has_visibility and len(seq.gt) == 73
    assert seq.frame_path(3).is_file()
    adl = load_sequence(data / "MOT15" / "train" / "ADL-Rundle-6", gt_path=mot17_09_gt(data))
    assert len(adl.available_frames()) == 525 and adl.gt.has_visibility
