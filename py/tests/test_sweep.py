"""vipgran.sweep: the same four-case sweep locally and as Dask tasks on a LocalCluster with
2 workers gives the same table (seeded runs), finished cases are skipped, a failing case is
recorded while the others finish."""

import os
import time

import pytest

import vipgran

TINY = """seeds = [1, 2]

[base.run]
frames = 120
warmup_periods = 1

[base.camera.bottom]
width_px = 256
height_px = 225
px_per_mm = 5.0

[base.camera.front]
width_px = 256
height_px = 225
px_per_mm = 5.0

[grid]
"particles.count" = [10, 20]
"""

NAMES = ["count=10,seed=1", "count=10,seed=2", "count=20,seed=1", "count=20,seed=2"]


def _table(rows):
    """Rows without the columns that differ between runs (times, log paths)."""
    if hasattr(rows, "to_dict"):
        rows = rows.to_dict("records")
    return [{k: v for k, v in r.items() if not k.startswith("seconds") and k != "log"} for r in rows]


def test_local_sweep_runs_every_case_and_skips_finished_ones(tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY)
    rows = _table(vipgran.sweep(spec, tmp_path / "out", jobs=2))
    assert [r["case"] for r in rows] == NAMES
    assert [r["status"] for r in rows] == ["ok"] * 4
    assert [r["particles.count"] for r in rows] == [10.0, 10.0, 20.0, 20.0]
    l1 = [r["density.both_density.l1_frame45"] for r in rows]
    assert all(0.0 < v < 0.5 for v in l1), l1
    assert l1[0] != l1[1], "seeds 1 and 2 gave the same ensemble"
    metrics = tmp_path / "out" / "cases" / NAMES[0] / "metrics.json"
    stamp = os.stat(metrics).st_mtime_ns
    t = time.time()
    again = _table(vipgran.sweep(str(spec), tmp_path / "out"))
    assert time.time() - t < 5.0
    assert os.stat(metrics).st_mtime_ns == stamp
    assert again == rows


def test_dask_local_cluster_gives_the_local_table(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY)
    local = _table(vipgran.sweep(spec, tmp_path / "local"))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            dask_rows = _table(vipgran.sweep(spec, tmp_path / "dask", client=client))
    assert dask_rows == local
    assert (tmp_path / "dask" / "sweep.h5").exists() and (tmp_path / "dask" / "report.html").exists()


def test_a_failing_case_is_recorded_and_bad_keys_are_named(tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY.replace("seeds = [1, 2]", "seeds = [1]"))
    (tmp_path / "out" / "cases" / "count=10,seed=1" / "trajectory.h5" / "x").mkdir(parents=True)
    rows = _table(vipgran.sweep(spec, tmp_path / "out"))
    assert [r["status"] for r in rows] == ["failed", "ok"]
    assert "trajectory.h5" in rows[0]["error"]
    with pytest.raises(ValueError, match="particles.cuont"):
        vipgran.sweep('[grid]\n"particles.cuont" = [1, 2]\n', tmp_path / "bad")
