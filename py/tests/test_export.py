"""vipgran.export: the XYZ and VTK files of a trajectory read back to its positions and axes
(XYZ parsed as OVITO's extended XYZ columns; VTK read by ParaView's own reader, the `vtk`
package)."""

import numpy as np
import pytest

import vipgran

SMALL = "seed = 3\n[particles]\ncount = 30\n[run]\nwarmup_periods = 1\nframes = 4\n"


def _rotate_z(q):
    """(0, 0, 1) rotated by the unit quaternions q [N, 4] = (x, y, z, w)."""
    x, y, z, w = q.T
    return np.stack([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)], axis=1)


@pytest.fixture(scope="module")
def trajectory(tmp_path_factory):
    path = tmp_path_factory.mktemp("t") / "t.h5"
    return path, vipgran.simulate(SMALL, out=path)


def test_xyz_reads_back_as_ovito_columns(trajectory, tmp_path):
    path, t = trajectory
    assert vipgran.export(path, tmp_path, "xyz", frames="1:3") == 2
    lines = (tmp_path / "frame-000002.xyz").read_text().splitlines()
    assert int(lines[0]) == 30
    header = lines[1]
    assert "Properties=species:S:1:pos:R:3:orientation:R:4:aspherical_shape:R:3:velo:R:3:omega:R:3" in header
    assert 'Lattice="0.04 0 0 0 0.03 0 0 0 0.03"' in header
    rows = np.array([[float(v) for v in line.split()[1:]] for line in lines[2:]])
    assert rows.shape == (30, 16)
    np.testing.assert_array_equal(rows[:, 0:3], t.position[2])
    np.testing.assert_allclose(_rotate_z(rows[:, 3:7]), t.axis[2], atol=1e-12)
    np.testing.assert_array_equal(rows[:, 7:10], np.tile([0.0005, 0.0005, 0.002], (30, 1)))
    np.testing.assert_array_equal(rows[:, 10:13], t.velocity[2])
    np.testing.assert_array_equal(rows[:, 13:16], t.angular_velocity[2])
    assert not (tmp_path / "frame-000000.xyz").exists()


def test_to_xyz_writes_every_frame_into_one_file(trajectory, tmp_path):
    path, t = trajectory
    out = tmp_path / "all.xyz"
    assert t.to_xyz(out) == len(t.time)
    lines = out.read_text().splitlines()
    assert len(lines) == len(t.time) * 32, "a count line, a header and 30 rods per frame"
    for k in range(len(t.time)):
        block = lines[32 * k:32 * (k + 1)]
        assert int(block[0]) == 30
        assert float(block[1].split("Time=")[1].split()[0]) == t.time[k]
        rows = np.array([[float(v) for v in line.split()[1:]] for line in block[2:]])
        np.testing.assert_array_equal(rows[:, 0:3], t.position[k])
        np.testing.assert_allclose(_rotate_z(rows[:, 3:7]), t.axis[k], atol=1e-12)
    # the same as the per-frame files of vipgran.export
    vipgran.export(path, tmp_path / "frames", "xyz")
    assert (tmp_path / "frames" / "frame-000001.xyz").read_text().splitlines() == lines[32:64]
    with pytest.raises(ValueError, match="axis"):
        vipgran._vipgran.write_xyz(str(out), t.config, t.time, t.piston_x, t.position, t.axis[:, :5],
                                   t.velocity, t.angular_velocity)


def test_vtk_reads_back_in_vtks_own_reader(trajectory, tmp_path):
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    path, t = trajectory
    assert vipgran.export(path, tmp_path, "vtk") == len(t.time)
    reader = vtk.vtkPolyDataReader()
    reader.SetFileName(str(tmp_path / "frame-000001.vtk"))
    reader.ReadAllVectorsOn()
    reader.Update()
    poly = reader.GetOutput()
    assert poly.GetNumberOfPoints() == 30 and poly.GetNumberOfVerts() == 30
    np.testing.assert_allclose(vtk_to_numpy(poly.GetPoints().GetData()), t.position[1], rtol=0, atol=1e-15)
    for name, want in [("axis", t.axis[1]), ("velocity", t.velocity[1]), ("angular_velocity", t.angular_velocity[1])]:
        np.testing.assert_allclose(vtk_to_numpy(poly.GetPointData().GetArray(name)), want, rtol=1e-14, atol=1e-15)


def test_a_bad_format_is_named(trajectory, tmp_path):
    with pytest.raises(ValueError, match="pdb"):
        vipgran.export(trajectory[0], tmp_path, "pdb")
