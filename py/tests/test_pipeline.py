"""The end-to-end pipeline from Python, on a small case, against its own ground truth."""
import json
import os

import numpy as np
import pytest

import vipgran

SMALL = """
seed = 2
[particles]
count = 183
[run]
warmup_periods = 3
frames = 241
[velocity]
window_px = 40
"""


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    metrics = vipgran.run(SMALL, out)
    return out, metrics


def test_run_writes_every_output(run_dir):
    out, m = run_dir
    for f in ["trajectory.h5", "profiles.h5", "metrics.json", "report.html"]:
        assert os.path.getsize(out / f) > 0, f
    for f in ["density_profile.png", "density_space_time.png", "et_profiles.png", "et_space_time.png", "displacements.png"]:
        with open(out / "figures" / f, "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n", f
    assert json.load(open(out / "metrics.json"))["frames"] == 241
    html = open(out / "report.html").read()
    assert html.count("data:image/png;base64,") >= 5


def test_profiles_agree_with_truth(run_dir):
    out, m = run_dir
    p = vipgran.load_profiles(out / "profiles.h5")
    assert p["bottom/density"].shape == (60, len(p["x_mm"]))
    widths = np.diff(p["edges_mm"])
    np.testing.assert_allclose((p["truth/density"] * widths).sum(axis=1), 1.0, atol=1e-9)
    # 4 periods only: the density still follows the truth closely with the overlap estimator
    assert m["accuracy"]["density"]["both_density"]["l1_mean_over_phases"] < 0.12
    # E_T from tracking is within a factor ~1.5 of the truth over 4 periods
    assert m["accuracy"]["velocity"]["et_relative_l2_mean_over_phases"] < 0.6
    assert p.attrs["window_px"] == 40


def test_truth_profiles_match_the_run(run_dir):
    out, _ = run_dir
    t = vipgran.truth_profiles(out / "trajectory.h5")
    p = vipgran.load_profiles(out / "profiles.h5")
    np.testing.assert_allclose(t["density"], p["truth/density"])
    np.testing.assert_allclose(t["et"], p["truth/v2_x"] + p["truth/v2_y"] + p["truth/v2_z"])


def test_velocity_profiles_of_numpy_frames(run_dir):
    out, _ = run_dir
    t = vipgran.load(out / "trajectory.h5")
    frames = np.stack([vipgran.render(t, k, "bottom") for k in range(0, 13)])
    v = vipgran.velocity_profiles(frames, vipgran.camera_toml(t.config), "bottom", window_px=40)
    assert v["pairs"] == 12 and v["features"] > 100
    assert v["v2_x"].shape == (60, len(v["x_mm"]))
    assert np.isnan(v["v2_x"][30]).all()  # phase 30 was never observed
    # ⟨Vx²⟩ and ⟨Vy²⟩ tracked over the first 12 phases of one period against the truth of those
    # phases (over all 4 periods): measured 0.82 and 1.21 of it
    truth = vipgran.truth_profiles(out / "trajectory.h5")
    np.testing.assert_allclose(v["x_mm"], truth["x_mm"])
    for tracked, true in [("v2_x", "v2_x"), ("v2_perp", "v2_y")]:
        ratio = np.nanmean(v[tracked][:12]) / np.nanmean(truth[true][:12])
        assert 0.6 < ratio < 1.5, (tracked, ratio)
