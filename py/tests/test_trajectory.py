import numpy as np
import pytest

import vipgran

SMALL = """
seed = 3
[particles]
count = 20
[run]
warmup_periods = 0
frames = 30
"""


def test_simulate_returns_numpy_arrays_in_si_units():
    t = vipgran.simulate(SMALL)
    assert t.frames == 30 and t.particles == 20
    assert t.position.shape == (30, 20, 3) and t.position.dtype == np.float64
    assert t.piston_x.shape == (30, 2)
    np.testing.assert_allclose(np.diff(t.time), 1 / 900.0, rtol=1e-9)
    # the rods stay between the walls (m): |y|, |z| <= 15 mm, x between the pistons
    assert np.all(np.abs(t.position[:, :, 1:]) < 0.015)
    assert np.all(t.position[:, :, 0] > t.piston_x[:, :1]) and np.all(t.position[:, :, 0] < t.piston_x[:, 1:])
    np.testing.assert_allclose(np.linalg.norm(t.axis, axis=2), 1.0, atol=1e-9)
    assert 1e-8 < t.dt < 1e-5
    assert t.frames_per_period == 60


def test_same_seed_same_trajectory_and_load_round_trips(tmp_path):
    out = tmp_path / "t.h5"
    a = vipgran.simulate(SMALL, out=out)
    b = vipgran.load(out)
    np.testing.assert_array_equal(a.position, b.position)
    c = vipgran.simulate(SMALL)
    np.testing.assert_array_equal(a.velocity, c.velocity)


def test_threads_give_the_same_trajectory_bit_for_bit():
    gas = "seed = 5\n[particles]\ncount = 300\ninitial_speed_m_s = 1.0\n[run]\nwarmup_periods = 0\nframes = 20\n"
    one, two = vipgran.simulate(gas, threads=1), vipgran.simulate(gas, threads=2)
    for name in ("position", "axis", "velocity", "angular_velocity"):
        np.testing.assert_array_equal(getattr(one, name), getattr(two, name))
    assert np.abs(one.velocity[-1] - one.velocity[0]).max() > 0.01  # the rods collided meanwhile


def test_config_errors_name_the_key():
    with pytest.raises(ValueError, match=r"particles\.restitution"):
        vipgran.simulate("[particles]\nrestitution = 2.0\n")
    with pytest.raises(ValueError, match="lenght_mm"):
        vipgran.check_config("[particles]\nlenght_mm = 3.0\n")


def test_default_config_is_the_embedded_default():
    resolved = vipgran.check_config(vipgran.DEFAULT_CONFIG)
    assert "count = 367" in resolved
