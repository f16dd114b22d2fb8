"""Parity of the jerk bound (``jmax``) and the exact velocity bound (``exact_velocity``): the
Rust core (constraints.rs ``jerk_ratio_in``, ``exact_velocity_in``; shift.rs ``ratio_with``;
removal.rs; plan.rs ``initial_intervals`` and the sweeps; optimize.rs's jerk barrier and
stretched start) against the NumPy reference (``knotshift.reference``), on seeded random paths
(1 to 4 dimensions, 5 to 40 points, both norms, with and without knot removal and a contour
tolerance), the named example paths and two joint-space (arm) cases, each with ``jmax`` only,
``exact_velocity`` only and both, with both methods.

- ``method="sweep"``: bit for bit: knots, control points, removed and merged points and every
  stat but ``wall_time`` (``constraint_evaluations`` too: the reference counts what Rust's
  shortened later sweeps evaluate, ``reference.sweep_to_fixpoint``).
- ``method="interior-point"``: the tolerances of tests/test_parity_interior_point.py
  (durations ``1e-7`` relative, knots ``1e-3 T``, removals, control points and the fallback to
  the sweeps' result exactly, Newton step counts in aggregate). Measured on all 150 cases here
  against the core of this commit: no difference at all (knots, control points, durations,
  Newton steps and constraint evaluations bit-identical, as for the sweep), so the tolerances
  only leave room for reordered arithmetic in either implementation, as there.

Both results are also checked densely: velocity and acceleration on 20,001 samples plus the
knots (tests/checks.py ``check_trajectory``), the jerk by scipy's third derivative at three
points inside every span (it is constant there; tests/test_jerk.py), and the exact ratios on
the returned knots (``reference.all_ratios`` with the jerk and exact velocity bounds).

The cube root of the initial stretch (``lambda = max(rv, sqrt(ra), cbrt(rj), eta)``) is the
one place where libraries differ: Rust's ``f64::cbrt`` is compiler-builtins' correctly rounded
CORE-MATH port, glibc's (``math.cbrt``) is not (it differs in about half of random arguments),
so the reference rounds its cube root correctly (``reference.cbrt``).
"""

from __future__ import annotations

import functools
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.interpolate import BSpline as ScipyBSpline

import knotshift
from knotshift import examples as ex
from knotshift import reference as ref

from checks import REL, check_trajectory, norm_of

#: Interior-point tolerances, as in tests/test_parity_interior_point.py (reasons there).
DURATION_RTOL = 1e-7
KNOT_TOL = 1e-3

VARIANTS = ("jerk", "exact", "both")
ARM = knotshift.TwoLinkArm(1.0, 0.8)


def _free_jerk(points, vmax, amax, norm, opts) -> np.ndarray:
    """Largest jerk per axis (or Euclidean) of the plan without a jerk bound."""
    traj = knotshift.plan(points, vmax, amax, norm=norm, method="sweep", **opts)
    return np.max(dense_jerk(traj.knots, traj.control_points, norm), axis=0)


def _with_variant(base: dict, variant: str, rng: np.random.Generator) -> dict:
    """``base`` with ``jmax`` (between 0.3 and 0.8 of the jerk the unbounded plan has, so that
    it binds), ``exact_velocity`` or both. With the exact velocity bound ``amax`` is 4 times
    larger, so that the velocity binds more often (``test_the_cases_exercise_both_options``)."""
    opts = dict(base["opts"])
    if variant in ("exact", "both"):
        base = base | {"amax": 4.0 * np.asarray(base["amax"], float)}
        if np.ndim(base["amax"]) == 0:
            base["amax"] = float(base["amax"])
    if variant in ("jerk", "both"):
        o = {k: v for k, v in opts.items() if k != "norm"}
        free = _free_jerk(base["points"], base["vmax"], base["amax"], opts["norm"], o)
        frac = rng.uniform(0.3, 0.8, size=free.shape)
        jmax = np.maximum(frac * free, 1e-3)
        opts["jmax"] = float(jmax[0]) if opts["norm"] == "euclidean" else jmax
    if variant in ("exact", "both"):
        opts["exact_velocity"] = True
    return base | {"opts": opts, "label": f"{base['label']}-{variant}"}


def _random_base(seed: int) -> dict:
    rng = np.random.default_rng(7000 + seed)
    d = 1 + seed % 4
    m = int(rng.integers(5, 41))
    steps = np.cumsum(rng.normal(size=(m, d)) * rng.uniform(0.02, 0.5), axis=0)
    points = np.cumsum(steps, axis=0) * rng.uniform(0.01, 0.3)
    norm = "euclidean" if (seed // 4) % 2 else "axis"
    if norm == "axis":
        vmax, amax = rng.uniform(0.3, 3.0, size=d), rng.uniform(0.5, 10.0, size=d)
    else:
        vmax, amax = float(rng.uniform(0.3, 3.0)), float(rng.uniform(0.5, 10.0))
    opts = {
        "eta": float(rng.choice([0.001, 0.005, 0.02])),
        "eps": float(rng.choice([1e-6, 1e-4])),
        "remove_knots": seed % 5 != 4,
        "tolerance": float(rng.uniform(1e-3, 5e-2)) if seed % 3 == 0 else None,
        "norm": norm,
    }
    return {"points": points, "vmax": vmax, "amax": amax, "opts": opts, "label": f"seed{seed}"}


def _named_bases() -> list[dict]:
    out = []
    for name, pts, tol, norm in [
        ("triangle", ex.triangle(30), None, "axis"),
        ("triangle", ex.triangle(20), 5e-3, "euclidean"),
        ("circle", ex.circle(12), None, "axis"),
        ("circle", ex.circle(40), None, "euclidean"),
        ("figure_eight", ex.figure_eight(40), None, "axis"),
        ("zigzag", ex.zigzag(40), 5e-3, "axis"),
        ("random_smooth", ex.random_smooth(30, 3, 2), None, "euclidean"),
        ("random_smooth", ex.random_smooth(25, 4, 5), None, "axis"),
    ]:
        v, a = ex.DEFAULT_BOUNDS[name]
        label = f"{name}{len(pts)}-tol{tol}-{norm}"
        opts = {"tolerance": tol, "norm": norm}
        out.append({"points": pts, "vmax": v, "amax": a, "opts": opts, "label": label})
    return out


def _arm_bases() -> list[dict]:
    # Joint-space plans with the Cartesian contour tolerance (tests/test_kinematics.py).
    c = (
        knotshift.Contour((-0.6, 0.8))
        .line_to((-0.2, 0.8))
        .arc_to((-0.2, 1.2), center=(-0.2, 1.0))
        .line_to((-0.6, 0.8))
    )
    out = []
    for n, norm, vmax, amax in [
        (16, "axis", [1.0, 1.5], [20.0, 15.0]),
        (14, "euclidean", 3.0, 10.0),
    ]:
        out.append(
            {
                "points": ARM.inverse(c.sample(n)),
                "vmax": vmax,
                "amax": amax,
                "opts": {"tolerance": 5e-3, "norm": norm, "arm": ARM},
                "label": f"arm{n}-{norm}",
            }
        )
    return out


RANDOM_SEEDS = range(40)


@functools.cache
def all_cases() -> dict:
    """Every case by label (built lazily: the jerk bounds come from Rust plans)."""
    out = {}
    bases = [_random_base(s) for s in RANDOM_SEEDS] + _named_bases() + _arm_bases()
    for n, base in enumerate(bases):
        for k, variant in enumerate(VARIANTS):
            case = _with_variant(base, variant, np.random.default_rng([n, k]))
            out[case["label"]] = case
    return out


def case_labels() -> list[str]:
    labels = [f"seed{s}-{v}" for s in RANDOM_SEEDS for v in VARIANTS]
    for base in _named_bases() + _arm_bases():
        labels += [f"{base['label']}-{v}" for v in VARIANTS]
    return labels


def describe(case: dict) -> str:
    p = case["points"]
    opts = {k: v for k, v in case["opts"].items() if k != "arm"}
    arm = " arm=TwoLinkArm(1.0, 0.8)" if "arm" in case["opts"] else ""
    return (
        f"{case['label']}: points shape {p.shape}, vmax={case['vmax']!r}, "
        f"amax={case['amax']!r}, opts={opts!r}{arm}, "
        f"points={np.array2string(p, precision=17, threshold=10_000)}"
    )


@functools.cache
def plans(label: str, method: str) -> tuple:
    """Rust and reference plans of one case (computed once)."""
    case = all_cases()[label]
    args = (case["points"], case["vmax"], case["amax"])
    return (
        knotshift.plan(*args, method=method, **case["opts"]),
        ref.plan(*args, method=method, **case["opts"]),
    )


def dense_jerk(knots, cps, norm) -> np.ndarray:
    """Jerk by scipy at three points inside every span (``norm_of`` values)."""
    spl = ScipyBSpline(knots, cps, 3).derivative(3)
    a, b = knots[3:-4], knots[4:-3]
    t = np.concatenate([a + f * (b - a) for f in (0.25, 0.5, 0.75)])
    return norm_of(spl(t), norm)


def _bound(value, d: int, norm: str) -> np.ndarray:
    return np.broadcast_to(np.asarray(value, float), (d if norm == "axis" else 1,))


def check_dense(knots, cps, traj, case: dict, info: str) -> float:
    """The dense checks on one result (``traj``: a Trajectory, or a stand-in for the reference
    without ``verify()``); returns the worst jerk ratio (0 without a jerk bound)."""
    opts = case["opts"]
    norm = opts["norm"]
    check_trajectory(traj, case["points"], case["vmax"], case["amax"], norm, label=info)
    d = cps.shape[1]
    limits = ref.Limits.make(
        case["vmax"], case["amax"], norm, d, opts.get("jmax"), opts.get("exact_velocity", False)
    )
    rv, ra = ref.all_ratios(list(cps), np.diff(knots).tolist(), limits)
    assert rv <= 1.0 and ra <= 1.0, f"exact ratios {rv!r}, {ra!r} on the knots: {info}"
    if opts.get("jmax") is None:
        return 0.0
    worst = float(np.max(dense_jerk(knots, cps, norm) / _bound(opts["jmax"], d, norm)))
    assert worst <= 1 + REL, f"jerk exceeds its bound: max |j|/J = {worst!r}: {info}"
    return worst


def reference_stand_in(spec: ref.ReferencePlan) -> SimpleNamespace:
    """What ``check_trajectory`` reads of a trajectory (``amax=None``: no ``verify()``)."""
    return SimpleNamespace(
        knots=spec.knots,
        control_points=spec.control_points,
        duration=spec.duration,
        stats=SimpleNamespace(initial_duration=spec.stats["initial_duration"]),
        amax=None,
        degree=3,
    )


STAT_KEYS = (
    "initial_duration",
    "duration",
    "sweeps",
    "knots_removed",
    "constraint_evaluations",
    "converged",
    "newton_steps",
)


@pytest.mark.parametrize("label", case_labels())
def test_sweep_is_bit_identical(label):
    case = all_cases()[label]
    info = describe(case)
    rust, spec = plans(label, "sweep")
    assert rust.knots.shape == spec.knots.shape, (rust.knots.shape, spec.knots.shape, info)
    diff = float(np.max(np.abs(rust.knots - spec.knots))) / spec.duration
    assert np.array_equal(rust.knots, spec.knots), f"knots differ by {diff!r} T: {info}"
    assert np.array_equal(rust.control_points, spec.control_points), info
    assert list(rust.removed_points) == spec.removed_points, info
    assert list(rust.merged_points) == spec.merged_points, info
    for key in STAT_KEYS:
        assert getattr(rust.stats, key) == spec.stats[key], (key, info)
    worst = check_dense(rust.knots, rust.control_points, rust, case, f"rust {info}")
    check_dense(spec.knots, spec.control_points, reference_stand_in(spec), case, f"ref {info}")
    if "jmax" in case["opts"]:
        report = rust.verify()
        assert abs(report.jerk_ratio - worst) <= 1e-9 * max(1.0, worst), (report, info)


@pytest.mark.parametrize("label", case_labels())
def test_interior_point_matches_the_reference(label):
    case = all_cases()[label]
    info = describe(case)
    rust, spec = plans(label, "interior-point")
    rust_sweep, spec_sweep = plans(label, "sweep")
    check_dense(rust.knots, rust.control_points, rust, case, f"rust {info}")
    check_dense(spec.knots, spec.control_points, reference_stand_in(spec), case, f"ref {info}")
    assert rust.duration <= rust_sweep.duration, (rust.duration, rust_sweep.duration, info)
    assert spec.duration <= spec_sweep.duration, (spec.duration, spec_sweep.duration, info)
    T = spec.duration
    assert abs(rust.duration - T) <= DURATION_RTOL * T, (rust.duration, T, info)
    assert rust.knots.shape == spec.knots.shape, (rust.knots.shape, spec.knots.shape, info)
    knot_diff = float(np.max(np.abs(rust.knots - spec.knots)))
    assert knot_diff <= KNOT_TOL * T, (knot_diff / T, info)
    assert list(rust.removed_points) == spec.removed_points, info
    assert list(rust.merged_points) == spec.merged_points, info
    assert np.array_equal(rust.control_points, spec.control_points), info
    assert rust.stats.initial_duration == spec.stats["initial_duration"], info
    assert rust.stats.knots_removed == spec.stats["knots_removed"], info
    assert (rust.stats.newton_steps == 0) == (spec.stats["newton_steps"] == 0), info
    # Both keep the sweeps' result in the same cases (then equal to it).
    fell_back = np.array_equal(spec.knots, spec_sweep.knots)
    assert np.array_equal(rust.knots, rust_sweep.knots) == fell_back, info


def test_newton_steps_agree_over_all_cases():
    # As in tests/test_parity_interior_point.py: the step counts reveal a barrier schedule that
    # drifted from optimize.rs, which durations and knots (the same optimum) do not.
    rust_total = spec_total = 0
    differing = []
    for label in case_labels():
        rust, spec = plans(label, "interior-point")
        rust_total += rust.stats.newton_steps
        spec_total += spec.stats["newton_steps"]
        if rust.stats.newton_steps != spec.stats["newton_steps"]:
            differing.append((label, rust.stats.newton_steps, spec.stats["newton_steps"]))
    assert abs(rust_total - spec_total) <= 0.05 * spec_total, (rust_total, spec_total, differing)
    assert len(differing) <= 0.1 * len(case_labels()), differing


def test_the_cases_exercise_both_options():
    # The jerk bound binds (the cases would not test it otherwise), the exact velocity bound
    # lets the polygon bound 3 |x^(1)| <= V go, removals happen under both options, and the
    # barrier's result is kept in most cases. Measured over the 150 cases and both methods:
    # the jerk binds (to 1e-3) in 180 of 200 results with a jerk bound, the polygon bound is
    # exceeded in 116 of 200 with the exact velocity bound, 80 of 300 results remove knots,
    # and the interior-point result is shorter than the sweep's in 146 of 150 cases.
    binds = polygon_exceeded = removing = barrier_kept = 0
    labels = case_labels()
    for label in labels:
        case = all_cases()[label]
        opts = case["opts"]
        norm = opts["norm"]
        for method in ("sweep", "interior-point"):
            rust, _ = plans(label, method)
            d = rust.control_points.shape[1]
            removing += rust.stats.knots_removed > 0
            if "jmax" in opts:
                jerk = dense_jerk(rust.knots, rust.control_points, norm)
                binds += float(np.max(jerk / _bound(opts["jmax"], d, norm))) > 1 - 1e-3
            if opts.get("exact_velocity"):
                x1 = 3.0 * rust.derivative_control_points()[0]
                v = norm_of(x1, norm) / _bound(case["vmax"], d, norm)
                polygon_exceeded += float(np.max(v)) > 1 + 1e-9
        rust_ip, _ = plans(label, "interior-point")
        rust_sw, _ = plans(label, "sweep")
        barrier_kept += rust_ip.duration < rust_sw.duration
    n_jerk = 2 * sum("jmax" in all_cases()[x]["opts"] for x in labels)
    n_exact = 2 * sum(bool(all_cases()[x]["opts"].get("exact_velocity")) for x in labels)
    assert binds >= 0.85 * n_jerk, (binds, n_jerk)
    assert polygon_exceeded >= 0.45 * n_exact, (polygon_exceeded, n_exact)
    assert removing >= 0.15 * 2 * len(labels), (removing, 2 * len(labels))
    assert barrier_kept >= 0.8 * len(labels), (barrier_kept, len(labels))


@pytest.mark.parametrize("norm", ["axis", "euclidean"])
@pytest.mark.parametrize(
    "jmax",
    [0.0, -np.inf, np.nan, [1.0, 2.0, 3.0], [1.0, -2.0], [], "fast", [[1.0]], 1e-300, 1e300, 1j],
)
def test_bad_jerk_bounds_raise_the_same_errors(jmax, norm):
    pts = ex.circle(10)
    with pytest.raises(knotshift.KnotshiftError) as rust:
        knotshift.plan(pts, 1.0, 2.0, jmax=jmax, norm=norm)
    for method in ("sweep", "interior-point"):
        with pytest.raises(knotshift.KnotshiftError) as spec:
            ref.plan(pts, 1.0, 2.0, jmax=jmax, norm=norm, method=method)
        assert type(spec.value) is type(rust.value), (spec.value, rust.value)
        assert str(spec.value) == str(rust.value)


def test_bad_exact_velocity_flag_raises_the_same_error():
    pts = ex.circle(10)
    flag = np.array([1, 2])
    with pytest.raises(knotshift.ParameterError) as rust:
        knotshift.plan(pts, 1.0, 2.0, exact_velocity=flag)
    with pytest.raises(knotshift.ParameterError) as spec:
        ref.plan(pts, 1.0, 2.0, exact_velocity=flag)
    assert str(spec.value) == str(rust.value)


def test_scalar_and_per_axis_jerk_bounds_agree():
    # A scalar applies to every axis (per axis), as in Rust.
    pts = ex.circle(12)
    a = ref.plan(pts, 1.0, 2.0, jmax=3.0, method="sweep")
    b = ref.plan(pts, 1.0, 2.0, jmax=[3.0, 3.0], method="sweep")
    rust = knotshift.plan(pts, 1.0, 2.0, jmax=[3.0, 3.0], method="sweep")
    assert np.array_equal(a.knots, b.knots) and np.array_equal(a.knots, rust.knots)


def test_reference_cube_root_is_correctly_rounded():
    from fractions import Fraction

    rng = np.random.default_rng(5)
    for v in np.concatenate([rng.uniform(0, 10, 200) ** 3, rng.uniform(1e-8, 1e8, 200)]):
        y = ref.cbrt(float(v))
        lo = (Fraction(y) + Fraction(np.nextafter(y, 0.0))) / 2
        hi = (Fraction(y) + Fraction(np.nextafter(y, np.inf))) / 2
        assert lo**3 <= Fraction(float(v)) <= hi**3, v
    assert ref.cbrt(27.0) == 3.0 and ref.cbrt(-8.0) == -2.0 and ref.cbrt(0.0) == 0.0
