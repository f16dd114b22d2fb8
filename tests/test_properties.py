"""Hypothesis property tests: any valid input plans to a motion within its bounds, at rest at
both ends; anything else raises a typed KnotshiftError. Never a panic, never NaN."""

from __future__ import annotations

import os

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import knotshift

from checks import check_trajectory

#: More examples for a long local run: KNOTSHIFT_HYPOTHESIS_EXAMPLES=2000 pytest ...
EXAMPLES = int(os.environ.get("KNOTSHIFT_HYPOTHESIS_EXAMPLES", "60"))
SETTINGS = settings(
    max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)


@st.composite
def problems(draw):
    d = draw(st.integers(1, 4))
    m = draw(st.integers(2, 25))
    scale = draw(st.sampled_from([1e-3, 1.0, 1e2]))
    coords = st.floats(-10, 10, allow_nan=False, allow_infinity=False, width=64)
    pts = draw(arrays(np.float64, (m, d), elements=coords)) * scale
    norm = draw(st.sampled_from(["axis", "euclidean"]))
    size = d if norm == "axis" else 1
    bound = st.floats(0.05, 50, allow_nan=False, allow_infinity=False)
    vmax = np.array(draw(st.lists(bound, min_size=size, max_size=size))) * scale
    amax = np.array(draw(st.lists(bound, min_size=size, max_size=size))) * scale
    eta = draw(st.sampled_from([1e-4, 0.005, 0.05]))
    remove = draw(st.booleans())
    return pts, vmax, amax, norm, eta, remove


@SETTINGS
@given(problems())
def test_random_problems_plan_within_bounds_or_raise_typed_errors(problem):
    pts, vmax, amax, norm, eta, remove = problem
    try:
        traj = knotshift.plan(pts, vmax, amax, norm=norm, eta=eta, remove_knots=remove)
    except knotshift.KnotshiftError as e:
        # The only valid input the planner may refuse: no motion at all.
        assert "identical" in str(e), (str(e), problem)
        assert np.all(pts == pts[0]), problem
        return
    assert np.all(np.isfinite(traj.knots)) and np.all(np.isfinite(traj.control_points))
    check_trajectory(traj, pts, vmax, amax, norm, label=repr(problem))
    assert traj.stats.converged, problem


@SETTINGS
@given(
    st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=1, max_size=12),
    st.integers(1, 3),
    st.one_of(st.floats(width=64), st.just(0.0), st.just(-1.0)),
    st.one_of(st.floats(width=64), st.just(1.0)),
)
def test_arbitrary_numbers_never_panic(values, d, vmax, eta):
    flat = np.array(values)
    pts = flat[: (flat.size // d) * d].reshape(-1, d)
    try:
        traj = knotshift.plan(pts, vmax, 1.0, eta=eta)
    except knotshift.KnotshiftError:
        return
    # Accepted: every input was valid, and the result is a real motion (checked with the exact
    # maxima: at absurd scales such as 1e128 m a dense scipy evaluation itself overflows).
    assert np.all(np.isfinite(pts)) and vmax > 0 and eta > 0
    assert np.all(np.isfinite(traj.knots)) and np.all(np.isfinite(traj.control_points))
    assert np.all(np.diff(traj.knots[3:-3]) > 0)
    assert np.all(traj.max_velocity() <= vmax * (1 + 1e-9))
    assert np.all(traj.max_acceleration() <= 1.0 * (1 + 1e-9))
    ends = traj(np.array([0.0, traj.duration]), 1)
    assert np.all(ends == 0.0)
    if np.max(np.abs(pts)) < 1e6 and 1e-6 < eta < 1e3:
        check_trajectory(traj, pts, vmax, 1.0)
