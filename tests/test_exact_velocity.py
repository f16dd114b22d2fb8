"""The exact velocity bound (``exact_velocity=True``): the velocity's true maximum on every span
holds the bound (dense evaluation), where the paper's control-polygon bound would not."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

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


def _walk(seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A sparse random walk (the velocity binds between its points) and per-axis bounds."""
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(10, 28)), int(rng.integers(1, 4))
    pts = np.cumsum(rng.uniform(-1.0, 1.0, (n, d)), axis=0)
    return pts, 10 ** rng.uniform(-0.3, 0.3, d), 10 ** rng.uniform(0.5, 1.5, d)


def _exact_constraints(hf: np.ndarray, x: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """Problem (8) with the exact velocity bound as smooth inequalities ``>= 0`` in the free
    intervals ``h_3..h_N``, written independently of the core: per span and axis the velocity's
    Bezier points ``b0, b1, b2`` over ``V``; the knot values ``1 - b0^2``, ``1 - b2^2`` and, for
    both signs, ``p1 + sqrt(p0 p2)`` of ``p = 1 -+ b`` (a quadratic Bernstein polynomial is
    nonnegative on ``[0, 1]`` exactly when its end coefficients are and that holds); the
    acceleration control points ``1 -+ 6 x2 / A``."""
    big_n = x.shape[0] - 1
    h = np.zeros(big_n + 4)
    h[3 : big_n + 1] = hf
    t = np.concatenate([[0.0], np.cumsum(h)])
    diff = np.zeros_like(x)
    diff[1:] = x[1:] - x[:-1]
    x1 = np.zeros_like(x)
    for k in range(1, big_n + 1):
        span = t[k + 3] - t[k]
        x1[k] = diff[k] / span if span > 0 else 0.0
    out = []
    for k in range(2, big_n + 1):
        x2 = (x1[k] - x1[k - 1]) / (t[k + 2] - t[k])
        out += list(1.0 - 6.0 * x2 / a) + list(1.0 + 6.0 * x2 / a)
    for s in range(3, big_n + 1):
        hl, hs, hr = h[s - 1], h[s], h[s + 1]
        b0 = 3.0 * (hs * x1[s - 2] + hl * x1[s - 1]) / (hl + hs) / v
        b1 = 3.0 * x1[s - 1] / v
        b2 = 3.0 * (hr * x1[s - 1] + hs * x1[s]) / (hs + hr) / v
        out += list(1.0 - b0 * b0) + list(1.0 - b2 * b2)
        for sg in (1.0, -1.0):
            p0, p1, p2 = 1.0 - sg * b0, 1.0 - sg * b1, 1.0 - sg * b2
            out += list(p1 + np.sqrt(np.maximum(p0 * p2, 0.0)))
    return np.array(out)


@pytest.mark.parametrize("seed", range(6))
def test_interior_point_reaches_the_optimum_with_the_exact_bound(seed):
    # The barrier bounds the velocity exactly (per axis): from its result, a general solver
    # (SLSQP) on the same problem finds nothing shorter; before, the barrier used the polygon
    # bound and only the polishing sweeps the exact one, and SLSQP found motions up to 25%
    # shorter on such walks.
    from scipy.optimize import minimize

    pts, v, a = _walk(seed)
    eta = 0.005
    traj = knotshift.plan(pts, v, a, exact_velocity=True, remove_knots=False, eta=eta)
    check_trajectory(traj, pts, v, a, "axis", label=f"walk {seed}")
    x = np.vstack([pts[:1], pts[:1], pts, pts[-1:], pts[-1:]])
    hf = np.diff(traj.knots)[3 : x.shape[0]]
    assert hf.size == x.shape[0] - 3
    assert float(np.min(_exact_constraints(hf, x, v, a))) >= -1e-6
    res = minimize(
        lambda z: z.sum(),
        hf,
        jac=lambda z: np.ones_like(z),
        method="SLSQP",
        bounds=[(eta, None)] * hf.size,
        constraints=[{"type": "ineq", "fun": _exact_constraints, "args": (x, v, a)}],
        options={"maxiter": 300, "ftol": 1e-13},
    )
    worst = float(np.min(_exact_constraints(res.x, x, v, a)))
    info = (
        f"walk {seed}: plan {traj.duration!r}, SLSQP {res.x.sum()!r} ({res.message}, {worst:.1e})"
    )
    if worst >= -1e-9:
        assert res.x.sum() >= traj.duration * (1.0 - 1e-6), info


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    seed=st.integers(0, 2**31 - 1),
    smooth=st.booleans(),
    jerk=st.booleans(),
    removal=st.booleans(),
    norm=st.sampled_from(["axis", "euclidean"]),
    method=st.sampled_from(["interior-point", "sweep"]),
)
def test_the_exact_bound_never_lengthens_the_motion(seed, smooth, jerk, removal, norm, method):
    # The polygon bound's feasible set lies inside the exact one's, and plan keeps the shorter
    # of its result and that of the method on the polygon bound as plan runs it without
    # exact_velocity (the same start and rounding margin, so the same motion), polished by the
    # exact sweeps: never longer, to the last bit (a stress run had found a jerk-bounded plan
    # 9.5e-6 longer while the polygon run took the exact plan's rounding margin). The sweep
    # method likewise keeps the shorter of its sweeps on the exact bound and its sweeps on the
    # polygon bound followed by sweeps on the exact one (alone, the exact sweeps had ended up
    # to 25x longer); and the interior-point method stays no longer than the sweep's.
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(4, 40)), int(rng.integers(1, 4))
    pts = ex.random_smooth(n, d, seed % 1000) if smooth else _walk(seed)[0]
    # Per axis the exact bound is in the barrier; with the Euclidean norm only in the polishing
    # sweeps, but the comparison holds for both.
    k = d if norm == "axis" else 1
    v, a = 10 ** rng.uniform(-0.5, 0.5, k), 10 ** rng.uniform(0.0, 1.5, k)
    kw = {"remove_knots": removal, "norm": norm, "method": method}
    if jerk:
        kw["jmax"] = 10 ** rng.uniform(0.5, 2.5, k)
    poly = knotshift.plan(pts, v, a, **kw)
    exact = knotshift.plan(pts, v, a, exact_velocity=True, **kw)
    info = f"seed {seed} smooth {smooth} {kw}: {exact.duration!r} vs {poly.duration!r}"
    assert exact.duration <= poly.duration, info
    assert exact.verify().ok, info
    if method == "interior-point":
        kw["method"] = "sweep"
        swept = knotshift.plan(pts, v, a, exact_velocity=True, **kw)
        assert exact.duration <= swept.duration, (info, swept.duration)
