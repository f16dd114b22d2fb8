"""Contours of lines and arcs (``knotshift.Contour``): geometry, exact nearest points, sampling
within the chord tolerance, and the Hausdorff contour error of planned motions against dense
brute-force evaluation."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
from scipy.spatial import cKDTree

import knotshift
from knotshift.contour import Arc, Contour, Line, deviation

ARM = knotshift.TwoLinkArm(1.0, 0.8)
TRIANGLE = Contour.polygon([(-0.7, 0.7), (-0.1, 0.8), (-0.5, 1.3)])


def shape() -> Contour:
    """Lines and arcs of both directions, a short and a long R arc."""
    return (
        Contour((-0.6, 0.8))
        .line_to((-0.2, 0.8))
        .arc_to((-0.2, 1.2), center=(-0.2, 1.0))
        .arc_to((-0.4, 1.0), radius=-0.25, clockwise=True)
        .line_to((-0.6, 0.8))
    )


def _dense(contour: Contour, n: int = 200_001) -> tuple[np.ndarray, np.ndarray]:
    s = np.linspace(0.0, contour.length, n)
    return s, contour.point(s)


# ------------------------------------------------------------------------------------------
# geometry


def test_builders_and_lengths() -> None:
    c = Contour((0, 0)).line_to((1, 0)).arc_to((1, 1), center=(1, 0.5))
    assert len(c) == 2 and c.start == (0.0, 0.0) and c.end == (1.0, 1.0)
    assert c.length == pytest.approx(1 + 0.5 * math.pi, rel=1e-15)
    np.testing.assert_allclose(c.breaks, [0.0, 1.0, 1 + 0.5 * math.pi])
    assert not c.is_closed and TRIANGLE.is_closed
    circle = Contour.circle((2, 3), 0.5)
    assert circle.is_closed and circle.length == pytest.approx(math.pi, rel=1e-15)
    assert Contour.polyline([(0, 0), (0, 0), (1, 0)]).elements == (Line((0.0, 0.0), (1.0, 0.0)),)
    assert pickle.loads(pickle.dumps(shape())) == shape()


def test_points_lie_on_their_elements() -> None:
    c = shape()
    s, pts = _dense(c, 2001)
    for k, el in enumerate(c.elements):
        inside = (s >= c.breaks[k]) & (s <= c.breaks[k + 1])
        if isinstance(el, Arc):
            np.testing.assert_allclose(np.hypot(*(pts[inside] - el.center).T), el.radius)
        # Unit speed in arc length: points ds apart are a chord of ds apart (arcs: slightly
        # less, by kappa^2 ds^3 / 24).
        step = np.hypot(*np.diff(pts[inside], axis=0).T)
        assert np.all(step <= s[1] * (1 + 1e-12))
        assert np.all(step >= s[1] * (1 - (el.curvature * s[1]) ** 2 / 24 - 1e-12))
    np.testing.assert_allclose(c.point(c.breaks), [c.start, *(e.end for e in c.elements)])


def test_arc_directions_and_radius_form() -> None:
    short = Arc.with_radius((0, 0), (10, 10), 10, clockwise=True)
    long = Arc.with_radius((0, 0), (10, 10), -10, clockwise=False)
    np.testing.assert_allclose(short.center, (10, 0), atol=1e-12)
    np.testing.assert_allclose(long.center, (10, 0), atol=1e-12)
    assert short.sweep == pytest.approx(-math.pi / 2) and long.sweep == pytest.approx(1.5 * math.pi)
    half = Arc.with_radius((0, 0), (2, 0), 1.0, clockwise=False)
    np.testing.assert_allclose(half.center, (1, 0), atol=1e-12)
    with pytest.raises(knotshift.ParameterError, match="longer than the diameter"):
        Arc.with_radius((0, 0), (3, 0), 1.0, clockwise=False)
    with pytest.raises(knotshift.ParameterError, match="full circle cannot be given by its radius"):
        Arc.with_radius((0, 0), (0, 0), 1.0, clockwise=False)


def test_arc_end_off_the_circle() -> None:
    # Within the tolerance the center moves onto the chord's bisector; beyond it, an error.
    arc = Arc.through((0, 0), (2.0 + 1e-10, 0), (1, 0), False)
    assert math.dist(arc.start, arc.center) == pytest.approx(math.dist(arc.end, arc.center))
    with pytest.raises(knotshift.ParameterError, match=r"the radii differ by 0\.5"):
        Arc.through((0, 0), (2.5, 0), (1, 0), False)
    with pytest.raises(knotshift.ParameterError, match="positive radius"):
        Arc.through((1, 1), (2, 2), (1, 1), False)


def test_disconnected_or_empty_contours_are_rejected() -> None:
    with pytest.raises(knotshift.ParameterError, match="must be connected"):
        Contour((0, 0), [Line((0.0, 0.0), (1.0, 0.0)), Line((2.0, 0.0), (3.0, 0.0))])
    with pytest.raises(knotshift.ParameterError, match="zero length"):
        Contour((0, 0), [Line((0.0, 0.0), (0.0, 0.0))])
    with pytest.raises(knotshift.ParameterError, match="no elements"):
        Contour((0, 0)).sample(5)
    with pytest.raises(knotshift.ShapeError, match="start"):
        Contour((0, 0, 0))


# ------------------------------------------------------------------------------------------
# nearest points


@pytest.mark.parametrize("contour", [TRIANGLE, shape(), Contour.circle((0, 0), 1.0)])
def test_closest_is_exact(contour: Contour) -> None:
    rng = np.random.default_rng(5)
    lo = np.min(contour.sample(200), axis=0) - 0.3
    hi = np.max(contour.sample(200), axis=0) + 0.3
    q = rng.uniform(lo, hi, size=(3000, 2))
    d, s, k = contour.closest(q)
    # The reported arc length is the nearest point, and on the reported element.
    np.testing.assert_allclose(np.hypot(*(contour.point(s) - q).T), d, atol=1e-12)
    assert np.all((s >= contour.breaks[k] - 1e-12) & (s <= contour.breaks[k + 1] + 1e-12))
    # Nothing on a dense sampling of the contour is nearer (to its spacing).
    _, dense = _dense(contour, 400_001)
    brute = cKDTree(dense).query(q)[0]
    spacing = contour.length / 400_000
    assert np.all(d <= brute + 1e-12) and np.all(d >= brute - spacing)


def test_closest_with_many_elements_uses_the_grid_and_stays_exact() -> None:
    # A 400-element zig-zag polyline: the grid path of ``closest``.
    x = np.linspace(0, 40, 401)
    pts = np.c_[x, 0.3 * np.sin(1.7 * x) + (np.arange(401) % 2) * 0.1]
    c = Contour.polyline(pts)
    rng = np.random.default_rng(6)
    q = rng.uniform([-1, -1], [41, 1.5], size=(2000, 2))
    d, s, k = c.closest(q)
    d_all, _, _ = c.closest(q, cell=1e6)  # one cell: every element is a candidate
    np.testing.assert_allclose(d, d_all, rtol=0, atol=1e-12)
    from knotshift.contour import _closest_all

    np.testing.assert_allclose(d, _closest_all(q, c._arr())[0], rtol=0, atol=1e-12)


def test_closest_on_overlapping_elements_stays_exact() -> None:
    # A polyline back and forth over one line, 60 passes with slightly different turning points
    # (the stress run's contour_error took 15 s there): every element overlaps the others, the
    # grid keeps one sample per element and cell, and the nearest distances stay exact, within
    # 1e-12 of the all-element search.
    turns = 1.0 + 0.01 * np.random.default_rng(8).random(61)
    pts = np.c_[np.where(np.arange(61) % 2 == 0, 0.0, turns), 0.25 * np.ones(61)]
    c = Contour.polyline(pts)
    q = np.random.default_rng(9).uniform([-0.2, -0.1], [1.2, 0.6], size=(3000, 2))
    from knotshift.contour import _closest_all

    d, _, _ = c.closest(q)
    d_all, _, _ = _closest_all(q, c._arr())
    np.testing.assert_allclose(d, d_all, rtol=0, atol=1e-12)
    # Off-line points above the line: their nearest is the segment, at the same distance.
    assert np.allclose(
        d[(q[:, 0] > 0) & (q[:, 0] < 1)], np.abs(q[(q[:, 0] > 0) & (q[:, 0] < 1), 1] - 0.25)
    )


# ------------------------------------------------------------------------------------------
# sampling


def _max_chord_error(contour: Contour, s: np.ndarray) -> float:
    """Largest distance of the contour between consecutive samples from their chord."""
    worst = 0.0
    for a, b in zip(s[:-1], s[1:]):
        u = np.linspace(a, b, 201)
        pts = contour.point(u)
        p, q = pts[0], pts[-1]
        d = q - p
        w = pts - p
        tau = np.clip(w @ d / (d @ d), 0, 1)
        worst = max(worst, float(np.max(np.hypot(*(w - tau[:, None] * d).T))))
    return worst


@pytest.mark.parametrize("adaptive", [False, True])
@pytest.mark.parametrize("tol", [1e-3, 1e-5])
def test_arcs_are_sampled_within_the_chord_tolerance(adaptive: bool, tol: float) -> None:
    c = shape()
    s = c.sample_s(tolerance=tol, adaptive=adaptive)
    pts = c.sample(tolerance=tol, adaptive=adaptive)
    np.testing.assert_allclose(pts, c.point(s), atol=1e-15)
    assert _max_chord_error(c, s) <= tol
    # Bound (4) for the initial spline: kappa h^2 / 6 <= tol on every arc, with steps no
    # smaller than needed (each element's count is the smallest that meets its spacing).
    for k, el in enumerate(c.elements):
        inside = s[(s >= c.breaks[k]) & (s <= c.breaks[k + 1])]
        h = float(np.max(np.diff(inside)))
        if isinstance(el, Arc):
            assert el.curvature * h * h / 6 <= tol * (1 + 1e-9)
    # Corners (element junctions) are always programmed points.
    assert np.all(np.isin(c.breaks, s))


def test_adaptive_sampling_is_denser_where_curvature_is_high() -> None:
    c = Contour((0, 0)).arc_to((2, 0), center=(1, 0)).arc_to((2.2, 0), center=(2.1, 0))
    s = c.sample_s(tolerance=1e-4, adaptive=True)
    big = np.diff(s[s <= c.breaks[1]])
    small = np.diff(s[s >= c.breaks[1]])
    # Spacing ~ sqrt(r): radius 1 against radius 0.1.
    assert np.mean(big) / np.mean(small) == pytest.approx(math.sqrt(10), rel=0.1)
    eq = np.diff(c.sample_s(tolerance=1e-4))
    assert np.ptp(eq) <= 0.05 * np.mean(eq)  # equidistant: one spacing everywhere
    # With n: the same totals, the adaptive one puts more on the tight arc.
    n_eq = np.sum(c.sample_s(200) > c.breaks[1])
    n_ad = np.sum(c.sample_s(200, adaptive=True) > c.breaks[1])
    assert n_ad > 2 * n_eq


def test_sampling_by_number_of_points() -> None:
    pts = TRIANGLE.sample(30)
    assert pts.shape == (30, 2)
    np.testing.assert_array_equal(pts[0], pts[-1])
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert np.ptp(steps) <= 0.1 * np.mean(steps)  # nearly equal spacing, corners included
    for corner in [(-0.7, 0.7), (-0.1, 0.8), (-0.5, 1.3)]:
        assert np.any(np.all(pts == corner, axis=1))
    lines = Contour.polyline([(0, 0), (1, 0), (1, 1)])
    np.testing.assert_array_equal(lines.sample(tolerance=1e-3), [(0, 0), (1, 0), (1, 1)])
    assert lines.sample(tolerance=1e-3, max_spacing=0.1).shape == (21, 2)
    with pytest.raises(knotshift.ParameterError, match="exactly one of n"):
        TRIANGLE.sample(10, tolerance=1e-3)
    with pytest.raises(knotshift.ParameterError, match="n = 3: must be at least 4"):
        TRIANGLE.sample(3)
    with pytest.raises(knotshift.ParameterError, match="tolerance = -1.0"):
        TRIANGLE.sample(tolerance=-1.0)


# ------------------------------------------------------------------------------------------
# contour error


def _brute_hausdorff(traj, contour: Contour, arm) -> tuple[float, float]:
    t = np.linspace(0.0, traj.duration, 400_001)
    pos = traj(t) if arm is None else arm.forward(traj(t))
    p2c = float(np.max(contour.distance(pos)))
    s, q = _dense(contour, 200_001)
    c2p = float(np.max(cKDTree(pos).query(np.vstack([q, contour.point(contour.breaks)]))[0]))
    return p2c, c2p


@pytest.mark.parametrize(
    ("contour", "n", "arm", "tol"),
    [
        (TRIANGLE, 30, ARM, None),
        (TRIANGLE, 30, ARM, 1e-3),
        (shape(), 40, ARM, None),
        (shape(), 60, None, 1e-3),
    ],
)
def test_deviation_matches_dense_evaluation(contour, n, arm, tol) -> None:
    pts = contour.sample(n)
    if arm is None:
        traj = knotshift.plan(pts, 0.5, 2.0, tolerance=tol)
    else:
        traj = knotshift.plan(arm.inverse(pts), 3.0, 10.0, tolerance=tol, arm=arm)
    dev = deviation(traj, contour, arm)
    p2c, c2p = _brute_hausdorff(traj, contour, arm)
    # Dense samples can only miss a maximum (by their spacing), never exceed it.
    speed = float(np.max(traj.path_velocity(arm)[1]))
    slack = speed * traj.duration / 4e5 + contour.length / 2e5
    assert p2c - dev.atol <= dev.path_to_contour <= p2c + slack
    assert c2p - dev.atol <= dev.contour_to_path <= c2p + slack
    assert dev.hausdorff == max(dev.path_to_contour, dev.contour_to_path)
    assert dev.hausdorff <= dev.bound <= dev.hausdorff + dev.atol
    assert traj.contour_error(contour, arm) == dev.hausdorff


def test_deviation_of_a_corner_cut_is_the_corner_to_path_distance() -> None:
    traj = knotshift.plan(ARM.inverse(TRIANGLE.sample(30)), 3.0, 10.0, arm=ARM)
    dev = deviation(traj, TRIANGLE)
    # The farthest contour point is a corner (the path cuts it); the Hausdorff distance is the
    # corner's distance from the path, larger than the path's distance from the triangle.
    assert np.min(np.abs(TRIANGLE.breaks - dev.s_worst)) < 1e-9
    assert dev.contour_to_path > 1.5 * dev.path_to_contour
    corner = TRIANGLE.point(dev.s_worst)
    t = np.linspace(0, traj.duration, 400_001)
    nearest = float(np.min(np.hypot(*(ARM.forward(traj(t)) - corner).T)))
    assert dev.contour_to_path == pytest.approx(nearest, abs=1e-9)


def test_contour_error_defaults_to_the_programmed_polyline() -> None:
    pts = TRIANGLE.sample(30)
    traj = knotshift.plan(ARM.inverse(pts), 3.0, 10.0, arm=ARM)
    # The polyline through the programmed points is the triangle itself (corners are points).
    assert traj.contour_error() == pytest.approx(traj.contour_error(TRIANGLE), abs=1e-9)
    assert traj.contour_error(pts) == pytest.approx(traj.contour_error(TRIANGLE), abs=1e-9)
    cart = knotshift.plan(pts, 0.5, 2.0)
    assert cart.contour_error() == pytest.approx(cart.contour_error(TRIANGLE), abs=1e-9)
    with pytest.raises(knotshift.ParameterError, match="atol"):
        cart.contour_error(atol=0.0)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("closed", [False, True])
def test_polyline_equals_its_line_to_chain(seed, closed):
    # Contour.polyline builds the elements in one pass; it must be the chain of line_to calls
    # it replaced (repeated points skipped, the closing segment only if it has length).
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-2.0, 2.0, size=(int(rng.integers(1, 40)), 2))
    if len(pts) > 3:
        pts[2] = pts[1]  # a repeated point
    chain = Contour(pts[0])
    for p in pts[1:]:
        chain = chain.line_to(p)
    if closed:
        chain = chain.line_to(pts[0])
    fast = Contour.polyline(pts, closed=closed)
    assert fast.elements == chain.elements, seed


@pytest.mark.parametrize("seed", range(6))
def test_point_matches_each_element_on_mixed_contours(seed):
    # Contour.point evaluates every line at once and arcs element by element: each result must
    # be what the element's own point gives at the arc length within it.
    rng = np.random.default_rng(100 + seed)
    c = Contour((0.0, 0.0))
    for _ in range(int(rng.integers(3, 30))):
        end = np.asarray(c.end) + rng.uniform(-1.0, 1.0, size=2)
        if rng.uniform() < 0.4:
            c = c.arc_to(end, radius=float(rng.uniform(1.5, 3.0)), clockwise=bool(rng.integers(2)))
        else:
            c = c.line_to(end)
    s = np.concatenate([rng.uniform(-0.5, c.length + 0.5, size=500), c.breaks])
    got = c.point(s)
    breaks = c.breaks
    for k, sk in enumerate(np.clip(s, 0.0, c.length)):
        e = min(int(np.searchsorted(breaks, sk, side="right")) - 1, len(c.elements) - 1)
        el = c.elements[e]
        want = el.point(np.array([min(sk - breaks[e], el.length)]))[0]
        assert np.array_equal(got[k], want), (seed, k, sk, got[k], want)
