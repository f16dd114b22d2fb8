"""The interior-point method (the default): problem (8) in all knot intervals jointly.

Every result is checked densely (tests/checks.py). Beyond feasibility the method promises two
things, both tested here: it is never longer than the paper's sweep, and it reaches the optimum
of (8) that a general NLP solver (scipy's SLSQP, started from the sweep's result) finds.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize

import knotshift
from knotshift import examples as ex

from checks import check_trajectory, random_case, streamed_end

NAMED = {
    "triangle": (ex.triangle(30), 0.5, 2.0),
    "circle": (ex.circle(60), 1.0, 2.0),
    "figure_eight": (ex.figure_eight(120), 1.0, 2.0),
    "zigzag": (ex.zigzag(400), 1.0, 2.0),
    "random_smooth 6-D": (ex.random_smooth(200, 6, 0), 1.0, 2.0),
    "cam_like": (ex.cam_like(2000), 100.0, 1000.0),
}


@pytest.mark.parametrize("name", list(NAMED))
@pytest.mark.parametrize("remove_knots", [True, False])
def test_named_paths_are_feasible_and_no_longer_than_the_sweep(name, remove_knots):
    points, v, a = NAMED[name]
    ip = knotshift.plan(points, v, a, remove_knots=remove_knots)
    sweep = knotshift.plan(points, v, a, remove_knots=remove_knots, method="sweep")
    check_trajectory(ip, points, v, a, label=name)
    assert ip.duration <= sweep.duration, (name, ip.duration, sweep.duration)
    assert ip.stats.converged, (name, ip.stats)
    assert ip.stats.newton_steps > 0 and sweep.stats.newton_steps == 0


@pytest.mark.parametrize("seed", range(40))
def test_seeded_random_cases(seed):
    case = random_case(seed)
    opts = case["opts"]
    label = f"seed={seed} opts={opts}"
    ip = knotshift.plan(case["points"], case["vmax"], case["amax"], **opts)
    sweep = knotshift.plan(case["points"], case["vmax"], case["amax"], method="sweep", **opts)
    check_trajectory(ip, case["points"], case["vmax"], case["amax"], opts["norm"], label=label)
    assert ip.duration <= sweep.duration, label


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    d=st.integers(1, 4),
    m=st.integers(2, 40),
    seed=st.integers(0, 2**32 - 1),
    euclidean=st.booleans(),
    scale=st.sampled_from([1e-3, 1.0, 1e3]),
)
def test_random_walks_hold_their_bounds(d, m, seed, euclidean, scale):
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(size=(m, d)), axis=0) * scale
    if np.all(points == points[0]):
        return
    norm = "euclidean" if euclidean else "axis"
    v = float(rng.uniform(0.2, 3.0)) * scale
    a = float(rng.uniform(0.5, 10.0)) * scale
    try:
        ip = knotshift.plan(points, v, a, norm=norm)
    except knotshift.ShapeError as e:  # all points merged into one
        assert "identical" in str(e)
        return
    check_trajectory(ip, points, v, a, norm, label=f"d={d} m={m} seed={seed} {norm}")
    assert ip.duration <= knotshift.plan(points, v, a, norm=norm, method="sweep").duration


def _slsqp_duration(traj_sweep, vmax, amax, eta):
    """SLSQP on problem (8) with the sweep's control points, started from the sweep's knots."""
    x = traj_sweep.control_points
    h0 = np.diff(traj_sweep.knots)[3:-3]
    n = x.shape[0] - 1  # N
    d = x.shape[1]
    dx = np.diff(x, axis=0)  # D_k = x_k - x_{k-1}, k = 1..N (row k-1)

    def full(hv):
        h = np.zeros(n + 4)
        h[3 : n + 1] = hv
        return h

    def cons(hv):
        h = full(hv)
        s = np.array([h[k] + h[k + 1] + h[k + 2] for k in range(1, n + 1)])
        x1 = dx / s[:, None]  # x^(1)_k, k = 1..N
        p = np.array([h[k] + h[k + 1] for k in range(2, n + 1)])
        x2 = (x1[1:] - x1[:-1]) / p[:, None]  # x^(2)_k, k = 2..N
        return np.concatenate(
            [
                (1.0 - np.abs(3.0 * x1) / vmax).ravel(),
                (1.0 - np.abs(6.0 * x2) / amax).ravel(),
            ]
        )

    res = minimize(
        lambda hv: hv.sum(),
        h0,
        jac=lambda hv: np.ones_like(hv),
        method="SLSQP",
        bounds=[(eta, None)] * h0.size,
        constraints=[{"type": "ineq", "fun": cons}],
        options={"maxiter": 2000, "ftol": 1e-12},
    )
    assert d == x.shape[1]
    return res


@pytest.mark.parametrize(
    ("name", "points", "v", "a"),
    [
        ("triangle", ex.triangle(16), 0.5, 2.0),
        ("circle", ex.circle(20), 1.0, 2.0),
        ("figure_eight", ex.figure_eight(24), 1.0, 2.0),
        ("random 3-D", ex.random_smooth(18, 3, 5), 1.0, 2.0),
    ],
)
def test_reaches_the_optimum_slsqp_finds(name, points, v, a):
    eta = 0.005
    ip = knotshift.plan(points, v, a, remove_knots=False, eta=eta)
    sweep = knotshift.plan(points, v, a, remove_knots=False, eta=eta, method="sweep")
    res = _slsqp_duration(sweep, v, a, eta)
    assert res.success, (name, res.message)
    # SLSQP's point may violate its constraints by its tolerance; it is still the yardstick.
    assert ip.duration <= res.fun * (1 + 1e-6), (name, ip.duration, res.fun, sweep.duration)
    assert ip.duration < sweep.duration or sweep.duration <= res.fun * (1 + 1e-6)


def test_euclidean_norm_binds_on_a_circle():
    points = ex.circle(60)
    ip = knotshift.plan(points, 1.0, 2.0, norm="euclidean")
    check_trajectory(ip, points, 1.0, 2.0, "euclidean")
    sweep = knotshift.plan(points, 1.0, 2.0, norm="euclidean", method="sweep")
    assert ip.duration <= sweep.duration
    # Optimal means a bound is active almost everywhere: the acceleration's maximum is at A.
    assert ip.max_acceleration() >= 2.0 * (1 - 1e-3)


@pytest.mark.parametrize("bad", ["newton", "SWEEP", ""])
def test_unknown_method_is_a_typed_error(bad):
    with pytest.raises(knotshift.ParameterError, match=f"method = '{bad}'.*interior-point.*sweep"):
        knotshift.plan(ex.circle(10), 1.0, 2.0, method=bad)


@pytest.mark.parametrize("bad", [None, 3, b"sweep"])
def test_non_string_method_is_a_typed_error(bad):
    with pytest.raises(knotshift.ParameterError, match="method = "):
        knotshift.plan(ex.circle(10), 1.0, 2.0, method=bad)


def test_plan_many_takes_the_method():
    paths = [ex.circle(30), ex.triangle(20)]
    both = knotshift.plan_many(paths, 1.0, 2.0)
    sweep = knotshift.plan_many(paths, 1.0, 2.0, method="sweep")
    for p, b, s in zip(paths, both, sweep, strict=True):
        assert b == knotshift.plan(p, 1.0, 2.0)
        assert s == knotshift.plan(p, 1.0, 2.0, method="sweep")
        assert b.duration <= s.duration


def test_an_iterate_an_ulp_outside_the_exact_check_falls_back_to_a_centre():
    # A 6,574-point 2-D stream with low per-axis accelerations (bench_online_hard.py's `long`
    # seed 19). The barrier's last iterate (19.10 s) kept every term positive by its own
    # rounding but had an acceleration ratio of 1 + 2e-16 by the exact check; the whole result
    # was dropped and the plan fell back to the sweep and a barrier run from it: 92.5 s, 4.8x
    # what the online planner streaming the same points reached (19.13 s).
    points = ex.random_smooth(6574, 2, 929)
    v = np.array([0.7457748420901065, 2.8735573212855323])
    a = np.array([0.2438804027277029, 2.813656402971861])
    kw = {"eta": 0.0004338010680357822, "remove_knots": False}
    plan = knotshift.plan(points, v, a, **kw)
    check_trajectory(plan, points, v, a, label="long stream 19")
    end = streamed_end(knotshift.OnlinePlanner(v, a, dim=2, keep_history=False, **kw), points)
    assert plan.duration <= end * 1.001, (plan.duration, end)
