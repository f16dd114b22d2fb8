"""The planned motion itself: bounds by dense evaluation, rest, continuity, Theorem 1 (10)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import knotshift
from knotshift import examples as ex

from checks import check_trajectory, dense_eval, norm_of, random_case

CASES = {
    "triangle-fig2": (ex.triangle(30), 0.5, 2.0, "axis"),
    "triangle-euclidean": (ex.triangle(30), 0.5, 2.0, "euclidean"),
    "circle": (ex.circle(60), 1.0, 2.0, "axis"),
    "circle-velocity-bound": (ex.circle(60), 0.3, 20.0, "axis"),
    "figure-eight": (ex.figure_eight(120), 1.0, 2.0, "euclidean"),
    "zigzag-straight-runs": (ex.zigzag(400), 1.0, 2.0, "axis"),
    "dense-straight-line": (np.linspace([0.0, 0.0], [1.0, 0.5], 200), 1.0, 2.0, "axis"),
    **{
        f"random-6d-{seed}": (
            ex.random_smooth(80, 6, seed),
            [1.0, 1.2, 0.8, 2.0, 2.0, 2.5],
            [2.0, 3.0, 2.5, 5.0, 5.0, 6.0],
            "axis",
        )
        for seed in range(4)
    },
}


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("remove_knots", [True, False])
def test_plan_holds_every_property(name, remove_knots):
    points, vmax, amax, norm = CASES[name]
    traj = knotshift.plan(points, vmax, amax, norm=norm, remove_knots=remove_knots)
    check_trajectory(traj, points, vmax, amax, norm, label=f"{name} remove={remove_knots}")
    assert traj.stats.converged, f"{name}: {traj.stats}"
    assert traj.duration < traj.stats.initial_duration
    if not remove_knots:
        assert traj.stats.knots_removed == 0
        assert traj.control_points.shape[0] == len(points) + 4


def theorem1_slack(traj, eta):
    """For every interval above eta, the largest ratio among the constraints it touches
    (x^(2)_k, k = i-2..i+1, and x^(1)_k, k = i-2..i): (10) says one of them is active."""
    knots, cps = traj.knots, traj.control_points
    d = cps.shape[1]
    vlim = np.broadcast_to(traj.vmax, (d,)) / 3 if traj.norm == "axis" else traj.vmax / 3
    alim = np.broadcast_to(traj.amax, (d,)) / 6 if traj.norm == "axis" else traj.amax / 6
    n = cps.shape[0] - 1
    x1 = {k: (cps[k] - cps[k - 1]) / (knots[k + 3] - knots[k]) for k in range(1, n + 1)}
    x2 = {k: (x1[k] - x1[k - 1]) / (knots[k + 2] - knots[k]) for k in range(2, n + 1)}

    def ratio(v, lim):
        return float(np.max(norm_of(v, traj.norm) / lim))

    worst = 1.0
    for i in range(3, n + 1):
        if knots[i + 1] - knots[i] <= eta * (1 + 1e-9):
            continue
        acc = [ratio(x2[k], alim) for k in range(max(i - 2, 2), min(i + 1, n) + 1)]
        vel = [ratio(x1[k], vlim) for k in range(max(i - 2, 1), min(i, n) + 1)]
        worst = min(worst, max(acc + vel))
    return worst


@pytest.mark.parametrize("name", sorted(CASES))
def test_theorem1_property_10_at_the_fixpoint(name):
    points, vmax, amax, norm = CASES[name]
    eps = 1e-6
    traj = knotshift.plan(points, vmax, amax, norm=norm, eps=eps)
    assert traj.stats.converged
    # Every interval above eta has a touched constraint within (about) eps of its bound.
    assert theorem1_slack(traj, 0.005) >= 1 - 10 * eps, name


def test_acceleration_bound_is_reached_and_velocity_respected_exactly():
    traj = knotshift.plan(ex.triangle(30), 0.5, 2.0)
    amax = traj.max_acceleration()
    assert np.max(amax / 2.0) > 1 - 1e-5  # the bound is used
    _, _, v, a = dense_eval(traj.knots, traj.control_points, 100_001)
    dense_v = np.max(np.abs(v), axis=0)
    exact_v = traj.max_velocity()
    assert np.all(exact_v >= dense_v - 1e-12)
    assert np.all(exact_v - dense_v < 1e-8)
    assert np.allclose(traj.max_acceleration(), np.max(np.abs(a), axis=0), rtol=1e-12, atol=0)


def test_euclidean_maxima_are_exact():
    traj = knotshift.plan(ex.figure_eight(120), 1.0, 2.0, norm="euclidean")
    _, _, v, a = dense_eval(traj.knots, traj.control_points, 200_001)
    dense_v = float(np.max(np.linalg.norm(v, axis=1)))
    assert dense_v - 1e-12 <= traj.max_velocity() <= dense_v + 1e-8
    assert traj.max_velocity() <= 1.0 * (1 + 1e-12)
    assert traj.max_acceleration() == pytest.approx(
        float(np.max(np.linalg.norm(a, axis=1))), rel=1e-9
    )


def polyline_distance(points, x):
    """Distance from each row of ``x`` to the polyline through ``points`` (dense, exact)."""
    a, b = points[:-1], points[1:]
    ab = b - a
    w = x[:, None, :] - a[None]
    tau = np.clip((w * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    return np.min(np.linalg.norm(w - tau[..., None] * ab, axis=-1), axis=1)


def removal_spans(traj):
    """Time spans of the curve pieces changed by each removal: with the removed point between
    control points ``j - 1`` and ``j`` of the result, pieces ``s = j-3..j+2``."""
    cps, knots, pts = traj.control_points, traj.knots, traj.points
    n = cps.shape[0] - 1
    kept = [i for i in range(len(pts)) if i not in set(traj.removed_points)]
    spans = []
    for r in traj.removed_points:
        nxt = next(i for i in kept if i > r)  # the kept programmed point after r
        j = kept.index(nxt) + 2  # control point index of that point (two extra start copies)
        for s in range(max(j - 3, 3), min(j + 2, n) + 1):
            spans.append((knots[s], knots[s + 1]))
    return spans


@pytest.mark.parametrize(
    ("name", "tolerance"),
    [("figure-eight", 5e-3), ("figure-eight", 2e-3), ("random-2d", 1e-2), ("random-2d", 5e-3),
     ("random-2d", 2e-2), ("triangle", 1e-2)],
)  # fmt: skip
def test_knot_removal_keeps_the_changed_curve_within_tolerance(name, tolerance):
    points = {
        "figure-eight": ex.figure_eight(120),
        "random-2d": ex.random_smooth(100, 2, 3),
        "triangle": ex.triangle(30),
    }[name]
    traj = knotshift.plan(points, 1.0, 2.0, tolerance=tolerance, method="sweep")
    check_trajectory(traj, points, 1.0, 2.0, label=name)
    spans = removal_spans(traj)
    assert traj.stats.knots_removed > 0 and spans, "the case must exercise removal"
    t = np.concatenate([np.linspace(a, b, 2001) for a, b in spans])
    dev = polyline_distance(points, traj(t))
    assert float(np.max(dev)) <= tolerance * (1 + 1e-6), (name, tolerance, float(np.max(dev)))
    free = knotshift.plan(points, 1.0, 2.0, method="sweep")
    assert traj.stats.knots_removed <= free.stats.knots_removed


def test_knot_removal_without_tolerance_can_leave_the_contour():
    # Why the tolerance exists: unlimited removal on this path moves the curve further from the
    # polyline than any tolerance-limited plan may.
    points = ex.random_smooth(100, 2, 3)
    free = knotshift.plan(points, 1.0, 2.0, method="sweep")
    dev = polyline_distance(points, free(np.linspace(0, free.duration, 50001)))
    assert float(np.max(dev)) > 1e-2


def test_no_removal_without_tolerance_can_leave_the_contour_but_stays_feasible():
    points = ex.circle(60)
    traj = knotshift.plan(points, 1.0, 2.0, method="sweep")
    assert traj.stats.knots_removed == len(traj.removed_points) > 0
    assert all(0 < i < len(points) - 1 for i in traj.removed_points)
    check_trajectory(traj, points, 1.0, 2.0)


def test_duplicate_points_are_merged():
    pts = ex.triangle(30)
    dup = np.insert(pts, 5, pts[4], axis=0)
    a = knotshift.plan(dup, 0.5, 2.0)
    b = knotshift.plan(pts, 0.5, 2.0)
    assert a.merged_points == (5,)
    assert np.array_equal(a.knots, b.knots)
    assert np.array_equal(a.control_points, b.control_points)


def test_two_points_is_a_straight_rest_to_rest_move():
    traj = knotshift.plan([[0.0, 0.0], [1.0, 2.0]], [1.0, 1.0], [1.0, 1.0])
    check_trajectory(traj, [[0.0, 0.0], [1.0, 2.0]], 1.0, 1.0)
    # The y axis has twice the distance: it bounds the motion. A rest-to-rest move of distance
    # 2 at |a| <= 1 takes at least 2 sqrt(2) (bang-bang), and no C2 motion beats that.
    assert traj.duration >= 2 * np.sqrt(2) - 1e-12


def test_max_sweeps_caps_and_reports():
    traj = knotshift.plan(ex.random_smooth(80, 6, 1), 1.0, 2.0, max_sweeps=1, method="sweep")
    assert traj.stats.sweeps == 1
    assert not traj.stats.converged
    check_trajectory(traj, ex.random_smooth(80, 6, 1), 1.0, 2.0)


def test_sample_includes_the_end_and_matches_evaluation():
    traj = knotshift.plan(ex.triangle(30), 0.5, 2.0)
    t, x, v, a = traj.sample(0.01)
    assert t[0] == 0.0 and t[-1] == traj.duration
    assert np.all(np.diff(t) > 0) and np.allclose(np.diff(t)[:-1], 0.01)
    assert x.shape == v.shape == a.shape == (t.size, 2)
    assert np.allclose(x, traj(t), atol=0, rtol=0)
    assert np.array_equal(x[-1], traj.points[-1])
    with pytest.raises(knotshift.ParameterError, match="dt"):
        traj.sample(0.0)


def test_trajectory_holds_rest_outside_its_duration():
    traj = knotshift.plan(ex.triangle(30), 0.5, 2.0)
    outside = np.array([-1.0, traj.duration + 1.0])
    assert np.array_equal(traj(outside), traj.points[[0, -1]])
    assert np.array_equal(traj(outside, 1), np.zeros((2, 2)))


def test_trajectory_pickles_and_reprs():
    traj = knotshift.plan(ex.circle(60), 1.0, 2.0)
    back = pickle.loads(pickle.dumps(traj))
    assert back == traj
    assert back.stats == traj.stats
    assert back.removed_points == traj.removed_points
    assert np.array_equal(
        back(np.linspace(0, traj.duration, 50)), traj(np.linspace(0, traj.duration, 50))
    )
    r = repr(traj)
    assert "duration=" in r and "knots_removed=" in r and "sweeps=" in r


def test_to_scipy_is_the_same_curve():
    traj = knotshift.plan(ex.circle(60), 1.0, 2.0)
    s = traj.to_scipy()
    t = np.linspace(0, traj.duration, 1001)
    assert np.allclose(s(t), traj(t), rtol=0, atol=1e-12)


def test_plan_quadratic_closed_form_12():
    pts = ex.random_smooth(40, 3, 5)
    vmax = np.array([1.0, 0.5, 2.0])
    traj = knotshift.plan_quadratic(pts, vmax)
    k, c = traj.knots, traj.control_points
    assert traj.degree == 2
    # Every velocity coefficient is within its bound, and every knot is as small as (12) allows:
    # either tight on its constraint or equal to its predecessor (a double knot).
    coef = 2 * (c[1:] - c[:-1]) / (k[3:-1] - k[1:-3])[:, None]
    ratio = np.max(np.abs(coef) / vmax, axis=1)
    assert np.all(ratio <= 1 + 1e-12)
    n = c.shape[0] - 1
    for j in range(1, n - 1):
        tight = ratio[j - 1] >= 1 - 1e-12
        assert tight or k[j + 2] == k[j + 1], j
    # Dense evaluation within bounds, and a straight line at full speed takes distance / V.
    from scipy.interpolate import BSpline as S

    v = S(k, c, 2).derivative()(np.linspace(k[0], k[-1], 20001))
    assert np.all(np.abs(v) <= vmax * (1 + 1e-12))
    # Evenly spaced control points on a line: constant full speed, distance / V.
    line = knotshift.plan_quadratic([[0.0], [1.0], [2.0]], 2.0)
    assert line.duration == pytest.approx(1.0, rel=1e-15)
    assert np.allclose(line(np.linspace(0, 1, 11), 1), 2.0, rtol=1e-14)


@pytest.mark.parametrize("seed", range(60))
def test_seeded_random_paths_hold_every_property(seed):
    case = random_case(seed)
    traj = knotshift.plan(case["points"], case["vmax"], case["amax"], **case["opts"])
    label = f"seed {seed}: {case!r}"
    check_trajectory(traj, case["points"], case["vmax"], case["amax"], case["opts"]["norm"], label)
    assert traj.stats.converged, label
    if case["opts"]["tolerance"] is None:  # a guarded piece may stop a shrink instead
        assert theorem1_slack(traj, case["opts"]["eta"]) >= 1 - 10 * case["opts"]["eps"], label
