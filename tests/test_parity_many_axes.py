"""Parity with the NumPy reference on paths of 7 to 10 axes.

The core's per-axis passes (the barrier's tables, value and derivative passes, the fast ratio
check) run fixed-size kernels for up to 6 or 8 axes and a general loop beyond; the parity suites
(tests/test_parity*.py) draw 1 to 6 axes. These seeded cases hold the general loops (and the
8-axis kernels of the ratio check) to the reference, interior-point and sweep, with and without
a jerk bound, by the tolerances of tests/test_parity_interior_point.py, and check every plan by
dense evaluation.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import knotshift
from knotshift import reference as ref

from checks import check_trajectory

#: The tolerances of tests/test_parity_interior_point.py (its docstring says what they rest on).
DURATION_RTOL = 1e-7
KNOT_TOL = 1e-3


def many_axes_case(seed: int) -> dict:
    """A seeded random walk of random walks in 7 to 10 axes (8 to 30 points), random bounds
    and options; every fourth case with the Euclidean norm, every third with a jerk bound."""
    rng = np.random.default_rng(4000 + seed)
    d = 7 + seed % 4
    m = int(rng.integers(8, 31))
    steps = np.cumsum(rng.normal(size=(m, d)) * rng.uniform(0.02, 0.5), axis=0)
    points = np.cumsum(steps, axis=0) * rng.uniform(0.01, 0.3)
    norm = "euclidean" if seed % 4 == 3 else "axis"
    if norm == "axis":
        vmax = rng.uniform(0.3, 3.0, size=d)
        amax = rng.uniform(0.5, 10.0, size=d)
    else:
        vmax, amax = float(rng.uniform(0.3, 3.0)), float(rng.uniform(0.5, 10.0))
    opts = {
        "eta": float(rng.choice([0.001, 0.005, 0.02])),
        "remove_knots": bool(seed % 5 != 4),
        "norm": norm,
    }
    if seed % 3 == 0:
        j = float(rng.uniform(5.0, 40.0))
        opts["jmax"] = j if norm == "euclidean" else np.full(d, j)
    return {"points": points, "vmax": vmax, "amax": amax, "opts": opts, "label": f"seed {seed}"}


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
