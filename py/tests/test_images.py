import numpy as np
import pytest

import vipgran

ONE_ROD = """
seed = 5
[particles]
count = 1
[run]
warmup_periods = 0
frames = 2
[[initial.particles]]
position_mm = [2.0, -1.0, 3.0]
axis = [1.0, 0.0, 0.0]
velocity_m_s = [0.0, 0.0, 0.0]
"""


@pytest.fixture(scope="module")
def rod():
    return vipgran.simulate(ONE_ROD)


def test_render_shadow_area_and_centroid_match_the_rod(rod):
    img = vipgran.render(rod, 0, "bottom", noise_sigma=0.0, blur_sigma_px=0.0, falloff=0.0)
    assert img.shape == (900, 1024) and img.dtype == np.uint8
    inside = img[:, 200:800].astype(float)
    dark = (220.0 - inside) / (220.0 - 30.0)
    # analytic shadow of a 3 x 1 mm capsule lying along x: pi r^2 + 2 r * segment = 0.785 + 2 mm^2
    area_px = dark.sum()
    expected = (np.pi * 0.25 + 2.0) * 20 ** 2
    assert abs(area_px - expected) / expected < 0.01
    rows, cols = np.mgrid[0:900, 200:800]
    cx, cy = (dark * cols).sum() / area_px, (dark * rows).sum() / area_px
    # col = (W-1)/2 + x ppmm, bottom row = (H-1)/2 + y ppmm
    assert abs(cx - (511.5 + 2.0 * 20)) < 0.1 and abs(cy - (449.5 - 1.0 * 20)) < 0.1


def test_front_view_looks_along_y(rod):
    img = vipgran.render(rod, 0, "front", noise_sigma=0.0, blur_sigma_px=0.0, falloff=0.0)
    dark = (220.0 - img[:, 200:800].astype(float)) / 190.0
    rows = np.mgrid[0:900, 200:800][0]
    cy = (dark * rows).sum() / dark.sum()
    assert abs(cy - (449.5 - 3.0 * 20)) < 0.1  # front row = (H-1)/2 - z ppmm


def test_same_seed_same_noise(rod):
    a = vipgran.render(rod, 1, "bottom")
    b = vipgran.render(rod, 1, "bottom")
    c = vipgran.render(rod, 0, "bottom")
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)  # noise differs frame to frame


def test_shadow_density_counts_and_normalises(rod):
    frames = np.stack([vipgran.render(rod, k, "bottom") for k in range(2)])
    cam = vipgran.camera_toml(rod.config, views=["bottom"])
    d = vipgran.shadow_density(frames, cam, "bottom", single_area_px=(np.pi * 0.25 + 2.0) * 400)
    widths = np.diff(d["edges_mm"])
    row = d["density"][0]
    assert abs((row * widths).sum() - 1.0) < 1e-9
    # the rod (x from 0.5 to 3.5 mm) is in the slices around x = 2 mm
    assert d["x_mm"][np.argmax(row)] == pytest.approx(2.0, abs=1.7)
    assert d["count"][0].sum() == pytest.approx(1.0, abs=0.05)
    with pytest.raises(ValueError):
        vipgran.shadow_density(frames[0], cam)
    # 16-bit frames are thresholded at 16 bit: levels in the low byte give the same profiles
    low = vipgran.shadow_density(frames.astype(np.uint16), cam, "bottom", single_area_px=(np.pi * 0.25 + 2.0) * 400)
    np.testing.assert_array_equal(low["density"], d["density"])
    wide = vipgran.shadow_density(frames.astype(np.uint16) * 257, cam, "bottom", single_area_px=(np.pi * 0.25 + 2.0) * 400)
    np.testing.assert_array_equal(wide["density"], d["density"])
    with pytest.raises(ValueError, match="uint8 or uint16"):
        vipgran.shadow_density(frames.astype(np.float32), cam)
