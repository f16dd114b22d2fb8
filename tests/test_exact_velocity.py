"""The exact velocity bound (``exact_velocity=True``): the velocity's true maximum on every span
holds the bound (dense evaluation), where the paper's control-polygon bound would not."""

from __future__ import annotations

import numpy as np
import pytest

import knotshift
from knotshift import examples as ex

from checks import check_trajectory

CASES = [
    ("circle(12)", ex.circle(12), 0.5, 20.0),
    ("random 3-D", ex.random_smooth(15, 3, 4), 0.3, 10.0),
    ("triangle", ex.triangle(30), 0.5, 2.0),
]


@pytest.mark.parametrize("method", ["interior-point", "sweep"])
@pytest.mark.parametrize("norm", ["axis", "euclidean"])
@pytest.mark.parametrize(("name", "points", "v", "a"), CASES)
def test_exact_velocity_bound_holds_densely(method, norm, name, points, v, a):
    traj = knotshift.plan(
        points, v, a, exact_velocity=True, norm=norm, method=method, remove_knots=False
    )
    check_trajectory(traj, points, v, a, norm, label=f"{name} {method} {norm}")


def test_exact_velocity_uses_what_the_polygon_gives_away():
    # Sparse points: the control polygon overestimates the speed, so the exact bound lets the
    # motion be faster, and its polygon bound 3 |x^(1)| <= V is then exceeded somewhere.
    pts, v, a = ex.circle(12), 0.5, 20.0
    poly = knotshift.plan(pts, v, a, remove_knots=False)
    exact = knotshift.plan(pts, v, a, remove_knots=False, exact_velocity=True)
    assert exact.duration < poly.duration * 0.99, (exact.duration, poly.duration)
    x1 = exact.derivative_control_points()[0]
    assert float(np.max(np.abs(3.0 * x1))) > v * 1.001
    assert exact.verify().ok and exact.verify().velocity_ratio > 1 - 1e-6


def test_exact_velocity_flag_is_validated_and_batched():
    pts = ex.circle(12)
    (b,) = knotshift.plan_many([pts], 0.5, 20.0, exact_velocity=True)
    assert b == knotshift.plan(pts, 0.5, 20.0, exact_velocity=True)
    with pytest.raises(knotshift.ParameterError, match="exact_velocity"):
        knotshift.plan(pts, 0.5, 20.0, exact_velocity=np.array([1, 2]))
