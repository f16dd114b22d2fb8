"""knotshift.BSpline against scipy and against closed forms: evaluation and derivatives,
the paper's derivative control points (5), (6) and their normalisation, Greville abscissae and
linear precision, round trips (scipy, pickle) and the shapes of ``__call__``."""

from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.interpolate import BSpline as ScipyBSpline

import knotshift
from knotshift import BSpline

REL = 1e-12  # agreement with scipy / closed forms, relative to max |value| over the sample


# --------------------------------------------------------------------------------------------
# Random clamped splines
# --------------------------------------------------------------------------------------------


def random_knots(rng: np.random.Generator, p: int, distinct: int, max_mult: int) -> np.ndarray:
    """Clamped knots of degree ``p`` on a random interval with ``distinct`` random non-uniform
    interior knots, each of random multiplicity ``1..max_mult`` (``max_mult <= p``)."""
    a = rng.uniform(-5.0, 5.0)
    length = rng.uniform(0.5, 10.0)
    gaps = rng.uniform(0.05, 1.0, distinct + 1)
    interior = a + length * np.cumsum(gaps)[:-1] / gaps.sum()
    mults = rng.integers(1, max_mult + 1, distinct) if distinct else np.zeros(0, int)
    if distinct and max_mult > 1:
        # Make sure the highest multiplicity allowed really occurs at least once.
        mults[rng.integers(distinct)] = max_mult
    b = a + length
    return np.r_[np.full(p + 1, a), np.repeat(interior, mults), np.full(p + 1, b)]


def random_spline(seed: int, p: int = 3, d: int | None = None, max_mult: int | None = None):
    """(knots, control points, degree) of a seeded random clamped spline."""
    rng = np.random.default_rng(seed)
    if d is None:
        d = 1 + seed % 6
    if max_mult is None:
        max_mult = min(p, 1 + seed % 3)  # cubic: simple, double and triple interior knots
    distinct = int(rng.integers(0, 9))
    knots = random_knots(rng, p, distinct, max_mult)
    n = len(knots) - p - 1
    cps = rng.normal(size=(n, d)) * rng.uniform(0.1, 10.0)
    return knots, cps, p


def sample_times(knots: np.ndarray, p: int, seed: int = 0, n: int = 300) -> np.ndarray:
    """Uniform and random times in the domain, every knot (with its repeats) and both ends."""
    rng = np.random.default_rng(seed + 10_000)
    a, b = knots[p], knots[-p - 1]
    return np.r_[a, np.linspace(a, b, n), rng.uniform(a, b, n), knots, b]


def rel_err(got: np.ndarray, want: np.ndarray) -> float:
    scale = float(np.max(np.abs(want))) if want.size else 0.0
    err = float(np.max(np.abs(got - want))) if want.size else 0.0
    return err / scale if scale > 0 else err


def make(knots, cps, p, scalar: bool = False) -> BSpline:
    return BSpline(knots, cps[:, 0] if scalar else cps, p)


# --------------------------------------------------------------------------------------------
# Evaluation against scipy
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(36))
def test_cubic_matches_scipy_all_derivatives(seed):
    knots, cps, p = random_spline(seed)
    scalar = cps.shape[1] == 1 and seed % 2 == 0  # some 1-D control point arrays too
    spl = make(knots, cps, p, scalar)
    ref = ScipyBSpline(knots, cps[:, 0] if scalar else cps, p, extrapolate=False)
    t = sample_times(knots, p, seed)
    mults = np.unique(knots[p + 1 : -p - 1], return_counts=True)[1]
    for nu in range(0, 4):
        got = spl(t, nu)
        want = ref(t, nu)
        assert got.shape == want.shape, f"seed={seed} nu={nu}: shape {got.shape} != {want.shape}"
        assert np.all(np.isfinite(got)), f"seed={seed} nu={nu}: non-finite values"
        err = rel_err(got, want)
        assert err <= REL, (
            f"seed={seed} nu={nu} d={cps.shape[1]} interior multiplicities={mults.tolist()}: "
            f"relative error {err:.3e} against scipy"
        )


def test_random_cases_include_double_and_triple_knots():
    """The seeds above really exercise interior knots of multiplicity 2 and 3 (and 1..6 dims)."""
    seen_mult, seen_dim = set(), set()
    for seed in range(36):
        knots, cps, p = random_spline(seed)
        seen_mult.update(np.unique(knots[p + 1 : -p - 1], return_counts=True)[1].tolist())
        seen_dim.add(cps.shape[1])
    assert {1, 2, 3} <= seen_mult
    assert seen_dim == {1, 2, 3, 4, 5, 6}


@pytest.mark.parametrize("p", [1, 2, 4, 5, 7])
@pytest.mark.parametrize("seed", range(6))
def test_other_degrees_match_scipy(p, seed):
    knots, cps, _ = random_spline(
        1000 * p + seed, p=p, d=1 + seed % 4, max_mult=min(p, 1 + seed % 4)
    )
    spl = BSpline(knots, cps, p)
    ref = ScipyBSpline(knots, cps, p, extrapolate=False)
    t = sample_times(knots, p, seed)
    for nu in range(0, p + 1):
        err = rel_err(spl(t, nu), ref(t, nu))
        assert err <= REL, f"degree={p} seed={1000 * p + seed} nu={nu}: relative error {err:.3e}"
    # Beyond the degree every derivative vanishes.
    assert np.array_equal(spl(t, p + 1), np.zeros((t.size, cps.shape[1])))


def test_single_segment_is_a_bezier_curve():
    """With no interior knot a clamped cubic is the Bezier curve: Bernstein polynomials."""
    cps = np.array([[0.0, 1.0], [3.0, 2.0], [4.0, -1.0], [5.0, 0.5]])
    spl = BSpline([1.0] * 4 + [3.0] * 4, cps)
    t = np.linspace(1.0, 3.0, 41)
    u = ((t - 1.0) / 2.0)[:, None]
    want = (
        (1 - u) ** 3 * cps[0]
        + 3 * u * (1 - u) ** 2 * cps[1]
        + 3 * u**2 * (1 - u) * cps[2]
        + u**3 * cps[3]
    )
    assert rel_err(spl(t), want) <= REL


def test_clamped_ends_interpolate_first_and_last_control_point():
    for seed in range(10):
        knots, cps, p = random_spline(seed)
        spl = BSpline(knots, cps, p)
        a, b = spl.domain
        assert np.allclose(spl(a), cps[0], rtol=0, atol=1e-13 * np.max(np.abs(cps))), seed
        assert np.allclose(spl(b), cps[-1], rtol=0, atol=1e-13 * np.max(np.abs(cps))), seed


def test_input_layouts_and_dtypes_give_the_same_spline():
    knots, cps, p = random_spline(3, d=3)
    ref = BSpline(knots, cps, p)
    t = sample_times(knots, p)
    want = ref(t, 1)
    fortran = np.asfortranarray(cps)
    strided = np.repeat(cps, 2, axis=0)[::2]
    for variant in (fortran, strided, cps.tolist()):
        assert np.array_equal(BSpline(knots, variant, p)(t, 1), want)
    assert np.array_equal(BSpline(knots.tolist(), cps, p)(t, 1), want)
    assert np.array_equal(BSpline(np.repeat(knots, 2)[::2], cps, p)(t, 1), want)
    assert np.array_equal(ref(t[::-1].copy()[::-1], 1), want)
    ints = BSpline([0, 0, 0, 0, 1, 2, 2, 2, 2], [[0], [1], [3], [2], [5]])
    floats = BSpline([0.0, 0, 0, 0, 1, 2, 2, 2, 2], [[0.0], [1.0], [3.0], [2.0], [5.0]])
    assert np.array_equal(ints(np.linspace(0, 2, 9)), floats(np.linspace(0, 2, 9)))


# --------------------------------------------------------------------------------------------
# The paper's derivative control points (5), (6) and their normalisation
# --------------------------------------------------------------------------------------------


def paper_derivative_points(knots: np.ndarray, cps: np.ndarray, p: int) -> list[np.ndarray]:
    """Closed form: x^(m)_j = (x^(m-1)_j - x^(m-1)_{j-1}) / (t_{j+p+1-m} - t_j), j = m..N,
    zero where the denominator vanishes. Entry m - 1 has row r = x^(m)_{m+r}."""
    n = cps.shape[0]
    out, prev = [], cps.astype(float)
    for m in range(1, p + 1):
        j = np.arange(m, n)
        den = knots[j + p + 1 - m] - knots[j]
        diff = prev[1:] - prev[:-1]  # prev row r is x^(m-1)_{m-1+r}
        safe = np.where(den > 0, den, 1.0)[:, None]
        cur = np.where((den > 0)[:, None], diff / safe, 0.0)
        out.append(cur)
        prev = cur
    return out


@pytest.mark.parametrize("seed", range(12))
def test_derivative_control_points_closed_form_cubic(seed):
    knots, cps, p = random_spline(seed)
    spl = BSpline(knots, cps, p)
    got = spl.derivative_control_points()
    want = paper_derivative_points(knots, cps, p)
    assert isinstance(got, list) and len(got) == 3
    n = cps.shape[0]
    for m, (g, w) in enumerate(zip(got, want), start=1):
        assert g.shape == (n - m, cps.shape[1]), f"seed={seed} m={m}: shape {g.shape}"
        assert rel_err(g, w) <= REL, f"seed={seed} m={m}: relative error {rel_err(g, w):.3e}"

    # Normalisation of the paper: velocity = 3 sum x1_j N^2_j on t_1..t_{N+p},
    # acceleration = 6 sum x2_j N^1_j on t_2..t_{N+p-1}, jerk = 6 x3_j on [t_j, t_{j+1}).
    x1, x2, x3 = got
    t = sample_times(knots, p, seed)
    vel = ScipyBSpline(knots[1:-1], 3.0 * x1, 2, extrapolate=False)(t)
    acc = ScipyBSpline(knots[2:-2], 6.0 * x2, 1, extrapolate=False)(t)
    ref = ScipyBSpline(knots, cps, p, extrapolate=False)
    assert rel_err(vel, ref(t, 1)) <= REL, f"seed={seed}: 3 sum x1 N^2 is not the velocity"
    assert rel_err(vel, spl(t, 1)) <= REL, f"seed={seed}: 3 sum x1 N^2 != spl(t, 1)"
    assert rel_err(acc, ref(t, 2)) <= REL, f"seed={seed}: 6 sum x2 N^1 is not the acceleration"
    assert rel_err(acc, spl(t, 2)) <= REL, f"seed={seed}: 6 sum x2 N^1 != spl(t, 2)"
    jerk = spl(t, 3)
    for r in range(x3.shape[0]):
        j = 3 + r
        lo, hi = knots[j], knots[j + 1]
        if hi > lo:
            inside = (t >= lo) & (t < hi)
            assert np.allclose(
                jerk[inside], 6.0 * x3[r], rtol=1e-12, atol=1e-12 * np.max(np.abs(jerk))
            ), f"seed={seed} j={j}: jerk != 6 x3_j on [t_j, t_(j+1))"
        else:
            assert np.all(x3[r] == 0.0), f"seed={seed} j={j}: empty span must give a zero row"


@pytest.mark.parametrize("p", [1, 2, 4, 5])
def test_derivative_control_points_closed_form_other_degrees(p):
    for seed in range(4):
        knots, cps, _ = random_spline(50 * p + seed, p=p, d=2, max_mult=p)
        spl = BSpline(knots, cps, p)
        got = spl.derivative_control_points()
        want = paper_derivative_points(knots, cps, p)
        assert len(got) == p
        t = sample_times(knots, p, seed)
        for m in range(1, p + 1):
            assert rel_err(got[m - 1], want[m - 1]) <= REL, f"p={p} seed={seed} m={m}"
            # x^(m) = p!/(p-m)! sum x^(m)_j N^(p-m)_j on t_m..t_{N+p+1-m}.
            factor = math.factorial(p) / math.factorial(p - m)
            deriv = ScipyBSpline(knots[m:-m], factor * got[m - 1], p - m, extrapolate=False)(t)
            assert rel_err(deriv, spl(t, m)) <= REL, f"p={p} seed={seed} m={m}: normalisation"


def test_derivative_control_points_of_scalar_spline_are_1d():
    knots, cps, p = random_spline(7, d=1)
    spl = BSpline(knots, cps[:, 0], p)
    got = spl.derivative_control_points()
    want = paper_derivative_points(knots, cps, p)
    for m, (g, w) in enumerate(zip(got, want), start=1):
        assert g.shape == (cps.shape[0] - m,)
        assert rel_err(g, w[:, 0]) <= REL


def test_paper_fig_example_acceleration_at_knots():
    """At a simple knot t_{j+1} the hat function N^1_j is 1: acceleration = 6 x2_j there."""
    knots = np.array([0.0, 0, 0, 0, 0.4, 0.9, 1.6, 2.0, 2, 2, 2])
    cps = np.cos(0.9 * np.arange(7.0))
    spl = BSpline(knots, cps)
    x2 = spl.derivative_control_points()[1]
    for r, v in enumerate(x2):
        j = 2 + r
        assert abs(spl(knots[j + 1], 2) - 6.0 * v) <= 1e-12 * max(1.0, abs(v)), j


# --------------------------------------------------------------------------------------------
# Finite differences
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_derivatives_match_central_differences(seed):
    knots, cps, p = random_spline(seed + 500)
    spl = BSpline(knots, cps, p)
    a, b = spl.domain
    h = 1e-6 * (b - a)
    rng = np.random.default_rng(seed)
    t = rng.uniform(a, b, 400)
    # Stay away from the knots: the difference quotient must not straddle a piece boundary.
    dist = np.min(np.abs(t[:, None] - knots[None, :]), axis=1)
    t = t[dist > 3 * h]
    assert t.size > 100
    for nu in range(1, 4):
        lower = spl(np.r_[t + h, t - h], nu - 1)
        fd = (lower[: t.size] - lower[t.size :]) / (2 * h)
        exact = spl(t, nu)
        scale_nu = float(np.max(np.abs(exact)))
        scale_lower = float(np.max(np.abs(lower)))
        # Truncation O(h^2 |x^(nu+2)|) is tiny here; round-off is about eps |x^(nu-1)| / h.
        tol = 1e-6 * scale_nu + 100 * np.finfo(float).eps * scale_lower / h
        err = float(np.max(np.abs(fd - exact)))
        assert err <= tol, f"seed={seed + 500} nu={nu}: |fd - exact| = {err:.3e} > {tol:.3e}"


# --------------------------------------------------------------------------------------------
# Greville abscissae and linear precision
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("p", [1, 2, 3, 4, 5])
def test_greville_formula_and_linear_precision(p):
    for seed in range(5):
        knots, _, _ = random_spline(700 + 10 * p + seed, p=p, d=1, max_mult=p)
        n = len(knots) - p - 1
        spl0 = BSpline(knots, np.zeros(n), p)
        g = spl0.greville()
        want = np.array([knots[j + 1 : j + p + 1].sum() / p for j in range(n)])
        assert g.shape == (n,)
        assert np.allclose(g, want, rtol=0, atol=1e-14 * np.max(np.abs(knots))), (p, seed)
        assert g[0] == knots[0] and abs(g[-1] - knots[-1]) <= 1e-14 * abs(knots[-1]) + 1e-15
        assert np.all(np.diff(g) >= 0)
        # Linear precision: control points x_j = xi_j give x(t) = t.
        line = BSpline(knots, g, p)
        t = sample_times(knots, p, seed)
        scale = max(1.0, float(np.max(np.abs(knots))))
        assert np.allclose(line(t), t, rtol=0, atol=1e-12 * scale), (p, seed)
        assert np.allclose(line(t, 1), 1.0, rtol=0, atol=1e-11), (p, seed)
        if p >= 2:
            span = float(np.min(np.diff(np.unique(knots))))
            assert np.allclose(line(t, 2), 0.0, rtol=0, atol=1e-10 / span), (p, seed)


def test_greville_of_uniform_clamped_cubic():
    spl = BSpline([0.0, 0, 0, 0, 1, 2, 2, 2, 2], np.zeros(5))
    assert np.allclose(spl.greville(), [0.0, 1 / 3, 1.0, 5 / 3, 2.0], rtol=0, atol=1e-15)


def test_greville_of_a_planned_trajectory():
    from knotshift import examples

    traj = knotshift.plan(examples.circle(20), 1.0, 2.0)
    k = traj.knots
    want = np.array([k[j + 1 : j + 4].sum() / 3 for j in range(traj.control_points.shape[0])])
    assert np.allclose(traj.greville(), want, rtol=0, atol=1e-14 * traj.duration)


# --------------------------------------------------------------------------------------------
# Round trips and shapes
# --------------------------------------------------------------------------------------------


def test_to_scipy_round_trip():
    for seed in range(6):
        knots, cps, p = random_spline(seed + 100)
        for scalar in (False, True):
            spl = make(knots, cps, p, scalar)
            sp = spl.to_scipy()
            assert isinstance(sp, ScipyBSpline)
            assert sp.k == p
            assert np.array_equal(sp.t, knots)
            assert np.array_equal(sp.c, cps[:, 0] if scalar else cps)
            t = sample_times(knots, p, seed)
            for nu in range(4):
                assert rel_err(sp(t, nu), spl(t, nu)) <= REL, (seed, scalar, nu)
            back = BSpline(sp.t, sp.c, sp.k)
            assert back == spl
            assert np.array_equal(back(t), spl(t))


def test_to_scipy_of_trajectory():
    from knotshift import examples

    traj = knotshift.plan(examples.triangle(30), 0.5, 2.0)
    sp = traj.to_scipy()
    t = np.linspace(0.0, traj.duration, 501)
    for nu in range(3):
        assert rel_err(sp(t, nu), traj(t, nu)) <= REL, nu


@pytest.mark.parametrize("scalar", [False, True])
def test_pickle_and_copy_round_trip(scalar):
    knots, cps, p = random_spline(11, d=1 if scalar else 3)
    spl = make(knots, cps, p, scalar)
    t = sample_times(knots, p)
    for proto in range(pickle.HIGHEST_PROTOCOL + 1):
        back = pickle.loads(pickle.dumps(spl, protocol=proto))
        assert type(back) is BSpline
        assert back == spl
        assert back.degree == spl.degree and back.dim == spl.dim
        assert back.control_points.shape == spl.control_points.shape
        for nu in range(4):
            assert np.array_equal(back(t, nu), spl(t, nu))
    for dup in (copy.copy(spl), copy.deepcopy(spl)):
        assert dup == spl and np.array_equal(dup(t), spl(t))


def test_equality_semantics():
    knots, cps, p = random_spline(12, d=2)
    a = BSpline(knots, cps, p)
    assert a == BSpline(knots.copy(), cps.copy(), p)
    assert a != BSpline(knots, cps + 1.0, p)
    other = cps.copy()
    other[0, 0] += 1e-300 if other[0, 0] == 0 else abs(other[0, 0]) * 1e-15
    assert a != BSpline(knots, other, p)
    assert (a == 3) is False
    with pytest.raises(TypeError):
        hash(a)


def test_properties_are_copies_and_describe_the_spline():
    knots, cps, p = random_spline(13, d=4)
    spl = BSpline(knots, cps, p)
    assert spl.degree == 3 and spl.dim == 4
    assert spl.domain == (knots[3], knots[-1])
    assert isinstance(spl.domain[0], float)
    k = spl.knots
    c = spl.control_points
    assert np.array_equal(k, knots) and np.array_equal(c, cps)
    assert k.dtype == np.float64 and c.dtype == np.float64 and c.shape == cps.shape
    t = sample_times(knots, p)
    before = spl(t)
    k[:] = 0.0
    c[:] = 0.0
    assert np.array_equal(spl.knots, knots) and np.array_equal(spl.control_points, cps)
    assert np.array_equal(spl(t), before)
    # Mutating the arrays passed in does not change the spline either.
    kk, cc = knots.copy(), cps.copy()
    spl2 = BSpline(kk, cc, p)
    kk[-4:] = 1e9
    cc[:] = 0.0
    assert np.array_equal(spl2(t), before)
    assert "BSpline(degree=3, dim=4" in repr(spl)


def test_call_shapes_vector_valued():
    knots, cps, p = random_spline(14, d=3)
    spl = BSpline(knots, cps, p)
    a, b = spl.domain
    m = 0.5 * (a + b)
    for nu in range(5):
        assert spl(m, nu).shape == (3,)
        assert spl(np.float64(m), nu).shape == (3,)
        assert spl(np.array(m), nu).shape == (3,)
        assert spl([m], nu).shape == (1, 3)
        assert spl(np.linspace(a, b, 7), nu).shape == (7, 3)
        assert spl(np.full((2, 5), m), nu).shape == (2, 5, 3)
        assert spl(np.full((2, 1, 4), m), nu).shape == (2, 1, 4, 3)
        assert spl(np.zeros(0), nu).shape == (0, 3)
        assert spl(np.zeros((2, 0)), nu).shape == (2, 0, 3)
    grid = np.linspace(a, b, 12).reshape(3, 4)
    assert np.array_equal(spl(grid, 1), spl(grid.ravel(), 1).reshape(3, 4, 3))
    assert np.array_equal(spl(m), spl([m])[0])
    assert np.array_equal(spl(grid.T), spl(np.ascontiguousarray(grid.T)))


def test_call_shapes_scalar_valued():
    knots, cps, p = random_spline(15, d=1)
    spl = BSpline(knots, cps[:, 0], p)
    assert spl.dim == 1
    assert spl.control_points.shape == (cps.shape[0],)
    a, b = spl.domain
    m = 0.5 * (a + b)
    for nu in range(5):
        out = spl(m, nu)
        assert isinstance(out, np.ndarray) and out.shape == ()
        assert spl([m], nu).shape == (1,)
        assert spl(np.linspace(a, b, 7), nu).shape == (7,)
        assert spl(np.full((2, 5), m), nu).shape == (2, 5)
        assert spl(np.zeros(0), nu).shape == (0,)
    vec = BSpline(knots, cps, p)
    t = np.linspace(a, b, 9).reshape(3, 3)
    for nu in range(4):
        assert np.array_equal(spl(t, nu), vec(t, nu)[..., 0])


def test_partition_of_unity_fixed_cases():
    for p in (1, 2, 3, 4, 5, 6, 7):
        for seed in range(3):
            knots, _, _ = random_spline(900 + 7 * p + seed, p=p, d=1, max_mult=p)
            n = len(knots) - p - 1
            ones = BSpline(knots, np.ones(n), p)
            t = sample_times(knots, p, seed)
            assert np.allclose(ones(t), 1.0, rtol=0, atol=1e-12), (p, seed)
            assert np.allclose(ones(t, 1), 0.0, rtol=0, atol=1e-9), (p, seed)


# --------------------------------------------------------------------------------------------
# Hypothesis: random valid knot vectors and control points
# --------------------------------------------------------------------------------------------


@st.composite
def clamped_splines(draw):
    p = draw(st.integers(1, 5))
    distinct = draw(st.integers(0, 10))
    gaps = draw(st.lists(st.floats(0.02, 1.0), min_size=distinct + 1, max_size=distinct + 1))
    start = draw(st.floats(-100.0, 100.0))
    length = draw(st.floats(0.1, 50.0))
    mults = draw(st.lists(st.integers(1, p), min_size=distinct, max_size=distinct))
    g = np.asarray(gaps)
    interior = start + length * np.cumsum(g)[:-1] / g.sum()
    end = start + length
    knots = np.r_[
        np.full(p + 1, start), np.repeat(interior, np.asarray(mults, int)), np.full(p + 1, end)
    ]
    n = len(knots) - p - 1
    d = draw(st.integers(1, 4))
    coords = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False, width=64)
    cps = draw(arrays(np.float64, (n, d), elements=coords))
    ts = draw(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=40))
    t = np.clip(start + length * np.asarray(ts), start, end)
    t = np.r_[t, knots, start, end]
    return knots, cps, p, t


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(clamped_splines())
def test_hypothesis_partition_of_unity_and_scipy_agreement(case):
    knots, cps, p, t = case
    n = cps.shape[0]
    ones = BSpline(knots, np.ones(n), p)
    assert np.allclose(ones(t), 1.0, rtol=0, atol=1e-12)
    spl = BSpline(knots, cps, p)
    ref = ScipyBSpline(knots, cps, p, extrapolate=False)
    for nu in range(p + 1):
        got, want = spl(t, nu), ref(t, nu)
        assert got.shape == want.shape
        # Absolute floor for all-zero control points and derivatives that vanish identically.
        scale = max(float(np.max(np.abs(want))), 1e-300)
        err = float(np.max(np.abs(got - want)))
        # ... or, where the derivative is a small difference of large terms, relative to the
        # size of those terms, max |x_j| / (shortest span)^nu.
        span = float(np.min(np.diff(np.unique(knots))))
        cscale = float(np.max(np.abs(cps))) / span**nu
        assert err <= REL * scale or err <= REL * cscale, (
            f"p={p} nu={nu}: err={err:.3e} scale={scale:.3e}"
        )
