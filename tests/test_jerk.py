"""Jerk bounds (``jmax``): the jerk of the planned cubic, evaluated densely by scipy, holds its
bound, for both methods and both norms, and every other property of a plan still holds."""

from __future__ import annotations

import pickle
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline as ScipyBSpline

import knotshift
from knotshift import examples as ex

from checks import REL, check_trajectory, norm_of

METHODS = ["interior-point", "sweep"]


def dense_jerk(traj, norm):
    """Jerk on every knot span, evaluated by scipy at three points inside it (it is constant
    there), as ``norm_of`` values: shape (spans * 3, d or 1)."""
    knots = traj.knots
    spl = ScipyBSpline(knots, traj.control_points, 3).derivative(3)
    a, b = knots[3:-4], knots[4:-3]
    t = np.concatenate([a + f * (b - a) for f in (0.25, 0.5, 0.75)])
    return norm_of(spl(t), norm)


def check_jerk(traj, points, vmax, amax, jmax, norm="axis", label=""):
    check_trajectory(traj, points, vmax, amax, norm, label=label)
    d = traj.dim
    j_lim = np.broadcast_to(np.asarray(jmax, float), (d if norm == "axis" else 1,))
    worst = float(np.max(dense_jerk(traj, norm) / j_lim))
    assert worst <= 1 + REL, f"{label}: jerk exceeds its bound: max |j|/J = {worst!r}"
    report = traj.verify()
    assert report.ok and abs(report.jerk_ratio - worst) <= 1e-9 * max(1.0, worst), (label, report)
    return worst


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("norm", ["axis", "euclidean"])
@pytest.mark.parametrize(
    ("name", "points", "v", "a", "j"),
    [
        ("circle", ex.circle(60), 1.0, 2.0, 5.0),
        ("triangle", ex.triangle(30), 0.5, 2.0, 3.0),
        ("random 6-D", ex.random_smooth(120, 6, 2), 1.0, 2.0, 4.0),
        ("zigzag", ex.zigzag(200), 1.0, 2.0, 10.0),
    ],
)
def test_jerk_bound_holds_densely(method, norm, name, points, v, a, j):
    traj = knotshift.plan(points, v, a, jmax=j, norm=norm, method=method)
    worst = check_jerk(traj, points, v, a, j, norm, label=f"{name} {method} {norm}")
    free = knotshift.plan(points, v, a, norm=norm, method=method)
    # The cases need the bound: without it the jerk is higher, and the bound costs time.
    assert float(np.max(dense_jerk(free, norm))) > j
    assert worst > 0.9 and traj.duration > free.duration


def test_interior_point_is_no_longer_than_the_sweep_with_jerk():
    for seed in range(8):
        pts = ex.random_smooth(50, 1 + seed % 4, seed)
        ip = knotshift.plan(pts, 1.0, 2.0, jmax=3.0)
        sw = knotshift.plan(pts, 1.0, 2.0, jmax=3.0, method="sweep")
        assert ip.duration <= sw.duration, seed


def test_per_axis_jerk_bounds_bind_per_axis():
    pts = ex.circle(60)
    traj = knotshift.plan(pts, 1.0, 2.0, jmax=[5.0, 1.0])
    check_jerk(traj, pts, 1.0, 2.0, [5.0, 1.0])
    mj = traj.max_jerk()
    assert mj.shape == (2,) and mj[1] <= 1.0 * (1 + REL) and mj[1] > 0.99
    assert np.array_equal(traj.jmax, [5.0, 1.0])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    d=st.integers(1, 3),
    m=st.integers(2, 30),
    seed=st.integers(0, 2**32 - 1),
    euclidean=st.booleans(),
    method=st.sampled_from(METHODS),
    remove=st.booleans(),
)
def test_random_walks_hold_a_jerk_bound(d, m, seed, euclidean, method, remove):
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(size=(m, d)), axis=0)
    if np.all(points == points[0]):
        return
    norm = "euclidean" if euclidean else "axis"
    v, a, j = (float(rng.uniform(lo, hi)) for lo, hi in ((0.2, 3), (0.5, 10), (0.5, 50)))
    try:
        traj = knotshift.plan(points, v, a, jmax=j, norm=norm, method=method, remove_knots=remove)
    except knotshift.ShapeError as e:
        assert "identical" in str(e)
        return
    check_jerk(traj, points, v, a, j, norm, label=f"d={d} m={m} seed={seed} {norm} {method}")


def test_jerk_plans_pickle_and_batch():
    pts = ex.triangle(20)
    traj = knotshift.plan(pts, 0.5, 2.0, jmax=3.0)
    back = pickle.loads(pickle.dumps(traj))
    assert back == traj and np.array_equal(back.jmax, [3.0, 3.0])
    assert back.verify().ok
    (batch,) = knotshift.plan_many([pts], 0.5, 2.0, jmax=3.0)
    assert batch == traj


@pytest.mark.parametrize(
    ("jmax", "exc", "pattern"),
    [
        (0.0, knotshift.BoundError, r"jmax\[0\] = 0\.0: bounds must be positive"),
        (-np.inf, knotshift.BoundError, r"jmax\[0\] = -inf"),
        (np.nan, knotshift.BoundError, r"jmax\[0\] = NaN"),
        ([1.0, 2.0, 3.0], knotshift.ShapeError, r"jmax: has length 3"),
        ("fast", knotshift.KnotshiftError, r"jmax"),
    ],
)
def test_bad_jerk_bounds_are_typed_errors(jmax, exc, pattern):
    with pytest.raises(exc, match=pattern):
        knotshift.plan(ex.circle(10), 1.0, 2.0, jmax=jmax)
    # plan_many checks the shared options up front; what depends on the path's dimension is
    # that path's entry (a 3-entry bound is fine for some 3-D path).
    try:
        (entry,) = knotshift.plan_many([ex.circle(10)], 1.0, 2.0, jmax=jmax)
    except exc as e:
        assert re.search(pattern, str(e))
    else:
        assert isinstance(entry, exc) and re.search(pattern, str(entry)), entry


def test_euclidean_jerk_must_be_a_scalar():
    with pytest.raises(knotshift.ShapeError, match="jmax: has length 2; with norm='euclidean'"):
        knotshift.plan(ex.circle(10), 1.0, 2.0, jmax=[1.0, 2.0], norm="euclidean")


def test_the_jerk_bound_holds_on_the_returned_knots_of_a_long_plan():
    # Found by a randomised campaign: on long plans with short intervals the jerk
    # (x''_k - x''_{k-1}) / h_k amplifies the rounding of the returned absolute knots by about
    # A / (J h); the plain rounding margin let it exceed its bound by 2.6e-8 here. The jerk
    # bound now gets a margin that grows with A / (J eta) (Limits::for_rounding).
    from pathlib import Path

    points = np.load(Path(__file__).parent / "fixtures" / "jerk_rounding.npz")["points"]
    v, a, j, eta = 0.06730856132706156, 0.10402412962321342, 0.01310434, 0.0007368304963521571
    traj = knotshift.plan(points, v, a, jmax=j, eta=eta)
    report = traj.verify()
    assert report.ok, report
    assert report.jerk_ratio <= 1.0, report.jerk_ratio
    # The exact jerk from the returned knots and control points, per span.
    knots, cps = traj.knots, traj.control_points
    spline = ScipyBSpline(knots, cps, 3)
    mids = 0.5 * (knots[3:-4] + knots[4:-3])
    jerk = np.abs(spline.derivative(3)(mids[np.diff(knots)[3:-3] > 0]))
    assert np.max(jerk) / j <= 1.0 + 1e-12, np.max(jerk) / j


def test_a_jerk_bound_far_below_the_acceleration_over_eta_still_plans_and_holds():
    # A / (J eta) = 40,000: the jerk's rounding margin is capped (at 1e-3 of the bound) and the
    # plan re-checks the jerk on its returned knots (stretching time by what is left), instead
    # of refusing the input as it did when the margin first grew with A / (J eta).
    s = np.linspace(0.0, 2.0 * np.pi, 100)
    points = np.c_[np.cos(s), np.sin(s)]
    traj = knotshift.plan(points, 1.0, 2.0, jmax=0.05, eta=1e-4)
    report = traj.verify()
    assert report.ok and report.jerk_ratio <= 1.0, report
    spline = ScipyBSpline(traj.knots, traj.control_points, 3)
    mids = 0.5 * (traj.knots[3:-4] + traj.knots[4:-3])
    jerk = np.abs(spline.derivative(3)(mids[np.diff(traj.knots)[3:-3] > 0]))
    assert np.max(jerk) / 0.05 <= 1.0 + 1e-12
