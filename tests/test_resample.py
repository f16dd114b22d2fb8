"""knotshift.resample: evenly spaced points on the same polyline."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import knotshift
from knotshift import examples as ex


def on_polyline(points, q, tol=1e-9):
    """Largest distance of the rows of q from the polyline through points."""
    a, b = points[:-1], points[1:]
    ab = b - a
    l2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    ap = q[:, None, :] - a[None]
    u = np.clip(np.einsum("kij,ij->ki", ap, ab) / l2, 0, 1)
    return float(np.linalg.norm(ap - u[..., None] * ab[None], axis=-1).min(axis=1).max())


@settings(max_examples=80, deadline=None)
@given(
    m=st.integers(2, 30),
    d=st.integers(1, 4),
    count=st.integers(2, 200),
    seed=st.integers(0, 2**32 - 1),
    corner=st.sampled_from([None, 10.0, 30.0, 90.0]),
)
def test_resampled_points_lie_on_the_polyline_and_keep_its_ends(m, d, count, seed, corner):
    pts = np.cumsum(np.random.default_rng(seed).normal(size=(m, d)), axis=0)
    out = knotshift.resample(pts, count, corner_angle=corner)
    assert np.array_equal(out[0], pts[0]) and np.array_equal(out[-1], pts[-1])
    assert on_polyline(pts, out) <= 1e-9 * max(1.0, float(np.abs(pts).max()))
    assert np.all(np.any(np.diff(out, axis=0) != 0, axis=1))
    if corner is None:
        assert len(out) == count
        # Even spacing by arc length (to rounding) when no vertex is kept.
        steps = np.linalg.norm(np.diff(out, axis=0), axis=1)
        total = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        assert np.all(steps <= total / (count - 1) * (1 + 1e-9))


def test_corners_are_kept():
    tri = ex.triangle(4)  # the three corners and the start again
    out = knotshift.resample(tri, 30)
    for corner in tri:
        assert np.min(np.linalg.norm(out - corner, axis=1)) == 0.0
    assert len(out) == 30


def test_denser_points_bring_the_motion_closer_to_the_polyline():
    # On a 13-gon, more points on the same polygon make the spline follow its corners more
    # closely: the contour error falls (and the motion, turning sharper, gets longer).
    polygon = ex.circle(13)
    errors, durations = [], []
    for n in (13, 50, 200):
        traj = knotshift.plan(knotshift.resample(polygon, n, corner_angle=None), 1.0, 2.0)
        errors.append(traj.contour_error(polygon))
        durations.append(traj.duration)
    assert errors[0] > errors[1] > errors[2], errors
    assert durations[1] < durations[2], durations


@pytest.mark.parametrize(
    ("args", "kwargs", "pattern"),
    [
        ((ex.circle(10), 1), {}, "count = 1"),
        ((ex.circle(10), 2.5), {}, "count = 2.5"),
        ((ex.circle(10), True), {}, "count = True"),
        ((ex.circle(10), 20), {"corner_angle": 200.0}, "corner_angle = 200.0"),
        ((np.ones((4, 2)), 10), {}, "all points are identical"),
    ],
)
def test_bad_arguments_are_typed_errors(args, kwargs, pattern):
    with pytest.raises(knotshift.ParameterError, match=pattern):
        knotshift.resample(*args, **kwargs)


def test_bad_points_are_typed_errors():
    with pytest.raises(knotshift.NonFiniteError):
        knotshift.resample([[0.0, 0.0], [np.nan, 1.0]], 10)
    with pytest.raises(knotshift.ShapeError):
        knotshift.resample([[0.0, 0.0]], 10)
