"""Camera motion compensation: the estimator on real frames warped by a known motion, the C++
state transform against NumPy, Tracker.apply_camera_motion, a panning-camera scenario, and
track_sequence_with_images against the C++ sequence runner."""

import numpy as np
import pytest

import pedtrack_cpp as pt
from pedtrack_cpp import camera

cv2 = pytest.importorskip("cv2", reason="OpenCV (the models extra) is not installed")

def known_motion(w, h):
    """15 px shift + 1 degree rotation + 2 % zoom about the image centre."""
    m = cv2.getRotationMatrix2D((w / 2, h / 2), 1.0, 1.02)
    m[:, 2] += (15.0, -6.0)
    return m


def corner_error(estimate, truth, w, h):
    """Largest displacement error over the image corners [px]."""
    corners = np.array([[0, 0, 1], [w, 0, 1], [0, h, 1], [w, h, 1]], float).T
    return np.abs(estimate @ corners - truth @ corners).max()


# ---- estimator -----------------------------------------------------------------------------------


@pytest.mark.data
@pytest.mark.parametrize("method", camera.METHODS)
@pytest.mark.parametrize(
    "frame", ["MOT15/train/ADL-Rundle-6/img1/000001.jpg",
              "MOT17-mini/train/MOT17-05-FRCNN/img1/000001.jpg"])
def test_estimate_recovers_a_known_warp_of_a_real_frame(data, method, frame):
    image = cv2.imread(str(data / frame), cv2.IMREAD_GRAYSCALE)
    h, w = image.shape
    truth = known_motion(w, h)
    warped = cv2.warpAffine(image, truth, (w, h))
    est = camera.estimate_camera_motion(image, warped, method=method)
    assert est.ok
    assert est.affine.shape == (2, 3) and est.affine.dtype == np.float64
    # Measured: <= 0.7 px at every corner (ecc, orb) and <= 0.05 px (flow) on these frames;
    # tolerance 1.5 px, a tenth of the shift.
    assert corner_error(est.affine, truth, w, h) < 1.5
    if method != "ecc":
        assert est.inliers >= 100


@pytest.mark.data
def test_masks_exclude_regions_and_identical_frames_give_the_identity(data):
    image = cv2.imread(str(data / "MOT15/train/ADL-Rundle-6/img1/000001.jpg"))  # BGR
    h, w = image.shape[:2]
    boxes = np.array([[100.0, 100.0, 500.0, 900.0], [1200.0, 50.0, 1900.0, 1000.0]])
    mask = camera.background_mask(image.shape, boxes, margin=0.0)
    assert mask.dtype == np.uint8 and mask.shape == (h, w)
    assert mask[500, 300] == 0 and mask[500, 800] == 255
    truth = known_motion(w, h)
    warped = cv2.warpAffine(image, truth, (w, h))
    est = camera.estimate_camera_motion(image, warped, mask=mask, method="orb")
    assert est.ok and corner_error(est.affine, truth, w, h) < 1.5
    same = camera.estimate_camera_motion(image, image.copy(), method="flow")
    assert same.ok
    np.testing.assert_allclose(same.affine, np.eye(2, 3), atol=1e-6)


@pytest.mark.parametrize("method", camera.METHODS)
def test_a_featureless_pair_returns_the_identity_and_a_flag(method):
    blank = np.full((240, 320), 128, np.uint8)
    est = camera.estimate_camera_motion(blank, blank, method=method)
    if method == "ecc":  # a constant image correlates perfectly with the identity warp or fails
        np.testing.assert_allclose(est.affine, np.eye(2, 3), atol=1e-9)
    else:
        assert not est.ok and est.inliers == 0
        np.testing.assert_array_equal(est.affine, np.eye(2, 3))


def test_estimator_rejects_bad_arguments():
    img = np.zeros((64, 64), np.uint8)
    with pytest.raises(ValueError, match="method must be one of 'orb', 'ecc', 'flow', got 'sift'"):
        camera.estimate_camera_motion(img, img, method="sift")
    with pytest.raises(ValueError, match="previous and current must have the same shape"):
        camera.estimate_camera_motion(img, np.zeros((32, 64), np.uint8))
    with pytest.raises(ValueError, match="previous must be a uint8 image, got dtype float64"):
        camera.estimate_camera_motion(img.astype(float), img)
    with pytest.raises(ValueError, match=r"mask must have the image shape \(64, 64\)"):
        camera.estimate_camera_motion(img, img, mask=np.ones((3, 3)))


# ---- the C++ transform ---------------------------------------------------------------------------


def numpy_transform(mean, cov, affine):
    """Reference: on the interleaved state [x, vx, y, vy], T = kron(A, I_2)."""
    a, t = affine[:, :2], affine[:, 2]
    big_t = np.kron(a, np.eye(2))
    return big_t @ mean + np.array([t[0], 0.0, t[1], 0.0]), big_t @ cov @ big_t.T


def test_state_transform_matches_numpy():
    rng = np.random.default_rng(0)
    for _ in range(20):
        affine = np.hstack([rng.normal(size=(2, 2)) + np.eye(2), rng.normal(0, 30, (2, 1))])
        mean = rng.normal(0, 100, 4)
        lower = rng.normal(size=(4, 4))
        cov = lower @ lower.T + np.eye(4)
        m, p = pt.camera_motion_state(mean, cov, affine)
        em, ep = numpy_transform(mean, cov, affine)
        np.testing.assert_allclose(m, em, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(p, ep, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(pt.camera_motion_matrix(affine),
                                   np.kron(affine[:, :2], np.eye(2)))
        # A (3, 3) homogeneous matrix with last row (0, 0, 1) is the same motion.
        m3, _ = pt.camera_motion_state(mean, cov, np.vstack([affine, [0, 0, 1]]))
        np.testing.assert_array_equal(m3, m)


def test_tracker_apply_camera_motion_moves_tracks_like_numpy():
    config = pt.TrackerConfig.mot15_frcnn()
    tracker = pt.Tracker(config)
    boxes = np.array([[100.0, 300.0, 140.0, 400.0], [900.0, 200.0, 960.0, 350.0]])
    for k in range(5):  # walking right at 3 px / frame
        r = tracker.step(boxes + [3.0 * k, 0, 3.0 * k, 0], np.ones(2), timestamp=k / 30)
    affine = known_motion(1920, 1080)
    tracker.apply_camera_motion(affine)
    # A step at the same time stamp predicts with dt = 0: the state as transformed.
    moved = tracker.step(np.zeros((0, 4)), np.zeros(0), timestamp=4 / 30)
    np.testing.assert_array_equal(moved.ids, r.ids)
    scale = np.sqrt(abs(np.linalg.det(affine[:, :2])))
    for j in range(2):
        before, after = r.boxes[j], moved.boxes[j]
        foot = np.array([(before[0] + before[2]) / 2, before[3]])  # image_plane: foot anchor
        np.testing.assert_allclose([(after[0] + after[2]) / 2, after[3]],
                                   affine[:, :2] @ foot + affine[:, 2], atol=1e-9)
        np.testing.assert_allclose(after[2:] - after[:2], scale * (before[2:] - before[:2]),
                                   rtol=1e-12)
        np.testing.assert_allclose(moved.velocities[j], affine[:, :2] @ r.velocities[j],
                                   atol=1e-9)


@pytest.mark.parametrize(
    ("affine", "message"),
    [
        (np.eye(2), r"affine must have shape \(2, 3\) or \(3, 3\), got \(2, 2\)"),
        (np.array([[1.0, 0, np.nan], [0, 1, 0]]), r"affine must be finite, got \[\[1, 0, nan\]"),
        (np.array([[1.0, 2, 0], [2, 4, 0]]), "affine must be invertible: its 2 x 2 part has det 0"),
        (np.array([[1.0, 0, 0], [0, 1, 0], [1e-3, 0, 1]]),
         r"a 3 x 3 affine must have last row \(0, 0, 1\) \(no perspective\), got \(0.001, 0, 1\)"),
    ],
)
def test_bad_affines_raise_and_leave_the_tracker_unchanged(affine, message):
    tracker = pt.Tracker(pt.TrackerConfig.mot15_frcnn())
    tracker.step(np.array([[100.0, 300.0, 140.0, 400.0]]), np.ones(1), timestamp=0.0)
    with pytest.raises(ValueError, match=message):
        tracker.apply_camera_motion(affine)
    res = tracker.step(np.zeros((0, 4)), np.zeros(0), timestamp=0.0)
    np.testing.assert_allclose(res.boxes[0], [100.0, 300.0, 140.0, 400.0], atol=1e-9)


# ---- a panning camera over a static scene --------------------------------------------------------


def run_pan(compensate, seed=0):
    """Six people standing still; the camera pans right at 45 px / frame for a second, then
    shakes. Returns (distinct confirmed ids seen, confirmed tracks at the end)."""
    rng = np.random.default_rng(seed)
    tracker = pt.Tracker(pt.TrackerConfig.mot15_frcnn())
    feet = np.column_stack([300.0 + 250.0 * np.arange(6), 700.0 + 20.0 * (np.arange(6) % 2)])
    size = np.array([60.0, 150.0])
    camera_pos = np.zeros(2)
    seen = set()
    for k in range(120):
        shift = np.zeros(2)
        if 20 <= k < 50:
            shift = np.array([45.0, 0.0])
        elif 50 <= k < 80:
            shift = rng.normal(0, 25.0, 2)
        camera_pos += shift
        if compensate and k > 0:
            tracker.apply_camera_motion(np.hstack([np.eye(2), -shift[:, None]]))
        foot = feet - camera_pos + rng.normal(0, 2.0, feet.shape)
        boxes = np.hstack([foot - [size[0] / 2, size[1]], foot + [size[0] / 2, 0.0]])
        res = tracker.step(boxes, np.ones(len(boxes)), timestamp=k / 30)
        seen.update(int(i) for i in res.ids[res.confirmed])
    return len(seen), int(res.confirmed.sum())


def test_panning_camera_keeps_ids_and_confirmation_with_compensation():
    ids, confirmed = run_pan(compensate=True)
    assert ids == 6 and confirmed == 6
    ids_without, _ = run_pan(compensate=False)
    # Measured: without compensation the pan breaks every track at least once.
    assert ids_without > 6, f"{ids_without} distinct confirmed ids without compensation"


# ---- whole sequences -----------------------------------------------------------------------------


def assert_same_result(a, b):
    assert a.keys() == b.keys()
    for key in ("frame", "ids", "boxes", "scores"):
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert a["stats"] == b["stats"]


@pytest.mark.data
@pytest.mark.parametrize(
    ("detector", "method", "report"),
    [("frcnn", "jipda", {}),
     ("det", "jipda", {"only_confirmed": False, "max_misses": 3, "min_existence": 0.5}),
     ("frcnn", "gnn", {"max_misses": 1})],
)
def test_without_cmc_the_image_runner_equals_track_sequence(data, detector, method, report):
    seq = data / "MOT15/train/ADL-Rundle-6"
    config = pt.TrackerConfig.mot15_frcnn()
    config.method = method
    config.detection.score_threshold = 0.0 if detector == "det" else 0.5
    for key, value in report.items():
        setattr(config.report, key, value)
    det = seq / "det" / f"{detector}.txt"
    ours = camera.track_sequence_with_images(seq, det, config, cmc=False)
    reference = pt.track_sequence(det, seq / "seqinfo.ini", config)
    assert len(reference["frame"]) > 1000
    assert_same_result(ours, reference)


@pytest.mark.data
def test_cmc_on_a_static_camera_estimates_near_identity(data):
    seq = data / "MOT15/train/ADL-Rundle-6"
    config = pt.TrackerConfig.mot15_frcnn()
    det = seq / "det" / "frcnn.txt"
    n = 12
    with_cmc = camera.track_sequence_with_images(seq, det, config, cmc=True, method="flow",
                                                 max_frames=n)
    motion = with_cmc["camera_motion"]
    assert motion["affines"].shape == (n, 2, 3) and motion["ok"].all()
    # A static camera: every frame corner moves by well under a pixel.
    for affine in motion["affines"]:
        assert corner_error(affine, np.eye(2, 3), 1920, 1080) < 1.0
    without = camera.track_sequence_with_images(seq, det, config, cmc=False, max_frames=n)
    np.testing.assert_array_equal(with_cmc["ids"], without["ids"])
    np.testing.assert_allclose(with_cmc["boxes"], without["boxes"], atol=2.0)


def test_image_runner_reports_missing_frames(tmp_path):
    seq = tmp_path / "SEQ"
    (seq / "img1").mkdir(parents=True)
    (seq / "seqinfo.ini").write_text(
        "[Sequence]\nname=SEQ\nimDir=img1\nframeRate=10\nseqLength=2\nimWidth=64\n"
        "imHeight=48\nimExt=.png\n")
    det = tmp_path / "det.txt"
    det.write_text("1,-1,10,10,5,10,1\n2,-1,11,10,5,10,1\n")
    cv2.imwrite(str(seq / "img1" / "000001.png"), np.zeros((48, 64), np.uint8))
    with pytest.raises(FileNotFoundError, match="000002.png"):
        camera.track_sequence_with_images(seq, det, pt.TrackerConfig.mot15_frcnn())
    det.write_text("1,-1,10,10,0,10,1\n")
    with pytest.raises(ValueError, match=r"det.txt:1: box width and height must be > 0 to be "
                                         r"tracked, got 0 x 10"):
        camera.track_sequence_with_images(seq, det, pt.TrackerConfig.mot15_frcnn(), cmc=False)
