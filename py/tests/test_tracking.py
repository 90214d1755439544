"""vipgran's tracker against OpenCV (opencv-python-headless is a test-only reference)."""
import numpy as np
import pytest

import vipgran

cv2 = pytest.importorskip("cv2")

GAS = """
seed = 11
[particles]
count = 367
[run]
warmup_periods = 2
frames = 3
"""


@pytest.fixture(scope="module")
def pair():
    t = vipgran.simulate(GAS)
    return vipgran.render(t, 0, "bottom"), vipgran.render(t, 1, "bottom")


def test_good_features_match_cv2(pair):
    img = pair[0]
    ours = vipgran.good_features(img)
    ref = cv2.goodFeaturesToTrack(img, 50000, 0.1, 5.0, blockSize=3).reshape(-1, 2)
    assert len(ours) > 100
    ours_set = {tuple(p) for p in np.round(ours, 3)}
    same = sum(tuple(p) in ours_set for p in np.round(ref, 3))
    assert same >= 0.99 * len(ref) and abs(len(ours) - len(ref)) <= 0.01 * len(ref)


def test_lk_matches_cv2(pair):
    a, b = pair
    pts = cv2.goodFeaturesToTrack(a, 50000, 0.1, 5.0, blockSize=3).reshape(-1, 2).astype(np.float32)
    p1, st, err = vipgran.lk(a, b, pts)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 10, 0.03)
    r1, rst, _ = cv2.calcOpticalFlowPyrLK(a, b, pts, None, winSize=(30, 30), maxLevel=2, criteria=crit,
                                          minEigThreshold=1e-4)
    rst = rst.reshape(-1)
    assert (st == rst).mean() >= 0.99
    ok = (st == 1) & (rst == 1)
    d = np.linalg.norm(p1[ok] - r1.reshape(-1, 2)[ok], axis=1)
    assert np.median(d) <= 0.01 and np.percentile(d, 99) <= 0.1


def test_track_sparse_is_pytrx_forward_backward(pair):
    a, b = pair
    got = vipgran.track_sparse(a, b, window_px=30, backtrack_px=10.0)
    pts = cv2.goodFeaturesToTrack(a, 50000, 0.1, 5.0, blockSize=3)
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 10, 0.03)
    lk = dict(winSize=(30, 30), maxLevel=2, criteria=crit, minEigThreshold=1e-4)
    p1, _, _ = cv2.calcOpticalFlowPyrLK(a, b, pts, None, **lk)
    p0r, _, _ = cv2.calcOpticalFlowPyrLK(b, a, p1, None, **lk)
    dist = np.linalg.norm((pts - p0r).reshape(-1, 2), axis=1)
    keep = dist < 10.0
    assert abs(len(got["p0"]) - keep.sum()) <= max(2, 0.01 * keep.sum())
    assert np.all(got["backtrack_error"] < 10.0)
    assert got["p0"].shape == got["p1"].shape and got["p0"].dtype == np.float32


def test_track_dense_recovers_a_known_shift():
    rng = np.random.default_rng(3)
    base = cv2.GaussianBlur((rng.random((240, 320)) * 255).astype(np.uint8), (0, 0), 2.0)
    shifted = np.roll(base, (2, -3), axis=(0, 1))  # rows +2, cols -3
    d = vipgran.track_dense(base, shifted, grid_px=40, template_px=20, search_px=40, min_correlation=0.5)
    assert len(d["p0"]) > 10
    disp = np.median(d["p1"] - d["p0"], axis=0)
    np.testing.assert_allclose(disp, [-3.0, 2.0], atol=0.05)
    assert d["correlation"].min() >= 0.5
