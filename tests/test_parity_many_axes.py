"""Parity with the NumPy reference on paths of 7 to 10 axes.

The core's per-axis passes (the barrier's tables, value and derivative passes, the fast ratio
check, the sweeps' touched-constraint check) run fixed-size kernels for up to 6 or 8 axes and a
general loop beyond; the parity suites (tests/test_parity*.py) draw 1 to 6 axes. These seeded
cases hold the general loops (and the 7- and 8-axis kernels) to the reference, interior-point
and sweep, with and without a jerk bound and a contour tolerance, by the tolerances of
tests/test_parity_interior_point.py, and check every plan by dense evaluation.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import knotshift
from knotshift import reference as ref

from checks import check_trajectory, random_case

#: The tolerances of tests/test_parity_interior_point.py (its docstring says what they rest on).
DURATION_RTOL = 1e-7
KNOT_TOL = 1e-3


def many_axes_case(seed: int) -> dict:
    """checks.random_case's walk of random walks and options in 7 to 10 axes (8 to 30 points);
    every third case also with a jerk bound."""
    case = random_case(4000 + seed, d=7 + seed % 4, points=(8, 31))
    if seed % 3 == 0:
        d, j = case["points"].shape[1], 5.0 + 35.0 * ((seed * 0.618) % 1.0)
        case["opts"]["jmax"] = j if case["opts"]["norm"] == "euclidean" else np.full(d, j)
    return case | {"label": f"seed {seed}"}


SEEDS = list(range(16))


@functools.cache
def plans(seed: int, method: str) -> tuple:
    case = many_axes_case(seed)
    args = (case["points"], case["vmax"], case["amax"])
    return (
        knotshift.plan(*args, method=method, **case["opts"]),
        ref.plan(*args, method=method, **case["opts"]),
    )


@pytest.mark.parametrize("method", ["interior-point", "sweep"])
@pytest.mark.parametrize("seed", SEEDS)
def test_many_axes_match_the_reference(seed, method):
    case = many_axes_case(seed)
    info = (
        f"{case['label']} ({method}): points {case['points'].shape}, vmax={case['vmax']!r}, "
        f"amax={case['amax']!r}, opts={case['opts']!r}"
    )
    rust, spec = plans(seed, method)
    check_trajectory(
        rust, case["points"], case["vmax"], case["amax"], case["opts"]["norm"], label=info
    )
    T = spec.duration
    assert abs(rust.duration - T) <= DURATION_RTOL * T, (rust.duration, T, info)
    assert rust.knots.shape == spec.knots.shape, info
    assert float(np.max(np.abs(rust.knots - spec.knots))) <= KNOT_TOL * T, info
    assert list(rust.removed_points) == spec.removed_points, info
    assert np.array_equal(rust.control_points, spec.control_points), info
    assert rust.stats.knots_removed == spec.stats["knots_removed"], info
    if method == "sweep":
        # The sweeps are deterministic bisections: the same knots to rounding.
        assert float(np.max(np.abs(rust.knots - spec.knots))) <= 1e-9 * T, info


def test_the_cases_cover_the_general_loops():
    """The suite reaches what it is for: every axis count 7-10, both norms, jerk bounds, and
    interior-point plans that took Newton steps (the barrier's passes ran)."""
    cases = [many_axes_case(s) for s in SEEDS]
    assert {c["points"].shape[1] for c in cases} == {7, 8, 9, 10}
    assert {c["opts"]["norm"] for c in cases} == {"axis", "euclidean"}
    assert any("jmax" in c["opts"] for c in cases)
    steps = [plans(s, "interior-point")[0].stats.newton_steps for s in SEEDS]
    assert sum(1 for n in steps if n > 0) >= len(SEEDS) // 2, steps
