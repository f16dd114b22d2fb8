"""Parity: the Rust core against the NumPy reference (``knotshift.reference``), the
specification it is held to, for the paper's sweep (``method="sweep"``, bit for bit). The
interior-point method has its own parity tests (tests/test_parity_interior_point.py)."""

from __future__ import annotations

import numpy as np
import pytest

import knotshift
from knotshift import examples as ex
from knotshift import reference as ref

from checks import random_case


def named_cases() -> dict:
    out = {}
    for name, pts in [
        ("triangle", ex.triangle(30)),
        ("circle", ex.circle(60)),
        ("figure_eight", ex.figure_eight(120)),
        ("random_smooth", ex.random_smooth(60, 6, 2)),
    ]:
        v, a = ex.DEFAULT_BOUNDS[name]
        for tol in (None, 5e-3):
            out[f"{name}-tol{tol}"] = {
                "points": pts,
                "vmax": v,
                "amax": a,
                "opts": {"tolerance": tol},
            }
    return out


CASES = {f"seed{s}": random_case(s) for s in range(60)} | named_cases()


def describe(case: dict) -> str:
    p = case["points"]
    return (
        f"points shape {p.shape}, vmax={case['vmax']!r}, amax={case['amax']!r}, "
        f"opts={case['opts']!r}, points={np.array2string(p, precision=17, threshold=10_000)}"
    )


@pytest.mark.parametrize("name", sorted(CASES))
def test_rust_core_equals_the_reference(name):
    case = CASES[name]
    rust = knotshift.plan(
        case["points"], case["vmax"], case["amax"], method="sweep", **case["opts"]
    )
    spec = ref.plan(case["points"], case["vmax"], case["amax"], method="sweep", **case["opts"])
    info = f"{name}: {describe(case)}"
    T = spec.duration
    assert abs(rust.duration - T) <= 1e-9 * T, info
    assert rust.knots.shape == spec.knots.shape, info
    assert np.max(np.abs(rust.knots - spec.knots)) <= 1e-9 * T, info
    assert list(rust.removed_points) == spec.removed_points, info
    assert list(rust.merged_points) == spec.merged_points, info
    assert np.array_equal(rust.control_points, spec.control_points), info
    for key in ("initial_duration", "sweeps", "knots_removed", "converged", "newton_steps"):
        assert getattr(rust.stats, key) == pytest.approx(spec.stats[key], rel=1e-9), (key, info)
    # Derivative control points (5), (6) and the jerk coefficients, to 1e-12.
    for m, (a, b) in enumerate(
        zip(
            rust.derivative_control_points(),
            ref.derivative_control_points(rust.knots, rust.control_points),
        ),
        start=1,
    ):
        scale = max(1.0, float(np.max(np.abs(b))))
        assert np.max(np.abs(a - b)) <= 1e-12 * scale, (m, info)


@pytest.mark.parametrize("seed", range(0, 60, 7))
def test_evaluation_and_greville_equal_the_reference(seed):
    case = CASES[f"seed{seed}"]
    traj = knotshift.plan(case["points"], case["vmax"], case["amax"], **case["opts"])
    t = np.linspace(0, traj.duration, 257)
    for nu in range(4):
        want = ref.evaluate(traj.knots, traj.control_points, t, nu)
        got = traj(t, nu)
        scale = max(1.0, float(np.max(np.abs(want))))
        assert np.max(np.abs(got - want)) <= 1e-12 * scale, (seed, nu)
    assert np.allclose(traj.greville(), ref.greville(traj.knots), rtol=1e-15, atol=0)


@pytest.mark.parametrize("seed", range(12))
def test_plan_quadratic_equals_the_reference(seed):
    case = CASES[f"seed{seed}"]
    norm = case["opts"]["norm"]
    rust = knotshift.plan_quadratic(case["points"], case["vmax"], norm=norm)
    knots, cps = ref.plan_quadratic(case["points"], case["vmax"], norm=norm)
    assert np.array_equal(rust.control_points, cps)
    assert np.max(np.abs(rust.knots - knots)) <= 1e-12 * knots[-1]
