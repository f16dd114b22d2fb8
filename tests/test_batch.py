"""Batches (plan_many on all cores), output verification, pickling across processes."""

from __future__ import annotations

import multiprocessing as mp
import pickle

import numpy as np
import pytest

import knotshift
from knotshift import examples as ex

from checks import check_trajectory


def test_plan_many_returns_each_result_in_order_and_isolates_bad_paths():
    paths = [
        ex.triangle(30),
        np.zeros((1, 2)),  # too few points
        ex.circle(60),
        [[0.0, np.nan], [1.0, 1.0]],  # NaN
        ex.random_smooth(50, 2, 1),
        [[1.0, 1.0], [1.0, 1.0]],  # no motion
    ]
    out = knotshift.plan_many(paths, 1.0, 2.0)
    assert len(out) == len(paths)
    for k in (0, 2, 4):
        assert isinstance(out[k], knotshift.Trajectory)
        single = knotshift.plan(paths[k], 1.0, 2.0)
        assert np.array_equal(out[k].knots, single.knots)
        assert np.array_equal(out[k].control_points, single.control_points)
        check_trajectory(out[k], paths[k], 1.0, 2.0)
    assert isinstance(out[1], knotshift.ShapeError) and str(out[1]).startswith("paths[1]: ")
    assert isinstance(out[3], knotshift.NonFiniteError) and "paths[3]: points[0, 1]" in str(out[3])
    assert isinstance(out[5], knotshift.ShapeError) and "identical" in str(out[5])


def test_plan_many_rejects_bad_shared_options_up_front():
    with pytest.raises(knotshift.BoundError, match=r"vmax\[0\]"):
        knotshift.plan_many([ex.triangle()], 0.0, 1.0)
    with pytest.raises(knotshift.ParameterError, match="norm"):
        knotshift.plan_many([ex.triangle()], 1.0, 1.0, norm="l2")


def test_verify_accepts_plans_and_names_broken_rules():
    traj = knotshift.plan(ex.figure_eight(120), 1.0, 2.0)
    report = traj.verify(eta=0.005)
    assert report.ok and not report.problems
    assert report.acceleration_ratio == pytest.approx(1.0, abs=1e-5)
    assert report.velocity_ratio <= 1.0
    assert report.rest_residual == 0.0
    # The same motion checked against half the bounds breaks both.
    traj.vmax = traj.vmax / 2
    traj.amax = traj.amax / 2
    bad = traj.verify()
    assert not bad.ok
    assert any("velocity" in p for p in bad.problems)
    assert any("acceleration" in p for p in bad.problems)
    # And a motion whose knots are closer than eta is reported.
    assert not knotshift.plan(ex.triangle(), 0.5, 2.0, eta=0.005).verify(eta=10.0).ok


def _plan_in_child(points):
    return knotshift.plan(points, 1.0, 2.0)


def test_trajectories_cross_process_boundaries():
    paths = [ex.random_smooth(40, 3, s) for s in range(4)]
    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        remote = pool.map(_plan_in_child, paths)
    for p, r in zip(paths, remote):
        local = knotshift.plan(p, 1.0, 2.0)
        assert r == local
        assert pickle.loads(pickle.dumps(r)) == local


def test_dask_local_cluster_example_runs():
    pytest.importorskip("dask.distributed")
    import subprocess
    import sys
    from pathlib import Path

    example = Path(__file__).resolve().parents[1] / "examples" / "dask_batch.py"
    env = dict(__import__("os").environ)
    env["PYTHONPATH"] = str(Path(knotshift.__file__).resolve().parents[1])
    done = subprocess.run(
        [sys.executable, str(example)], capture_output=True, text=True, timeout=120, env=env
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "identical to plan_many: True" in done.stdout


def test_dask_processes_scheduler():
    dask = pytest.importorskip("dask")
    from dask import delayed

    paths = [ex.random_smooth(40, 2, s) for s in range(3)]
    jobs = [delayed(knotshift.plan)(p, 1.0, 2.0) for p in paths]
    results = dask.compute(*jobs, scheduler="processes", num_workers=2)
    for p, r in zip(paths, results):
        assert r == knotshift.plan(p, 1.0, 2.0)
