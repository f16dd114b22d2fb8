"""Parity of the interior-point method (``method="interior-point"``, the default): the Rust core
(``optimize.rs``, ``plan.rs`` ``improve_jointly``) against the NumPy reference
(``knotshift.reference.optimize_intervals`` / ``improve_jointly``), plus the dense checks and
"never longer than the sweep" for both.

Tolerances. The reference repeats optimize.rs operation by operation in Rust's order (band
Cholesky and the logarithms of running products included), and against the core of commit
3959c5a (barrier with tau x100 and the tangent step, constant constraints left out; regula
falsi in the polishing sweeps; no barrier where the sweeps reach (N - 2) eta) the two agreed bit
for bit on every case here, Newton step counts included. The barrier's rounding is not part of
the contract, though: a faster evaluation or solve in Rust moves the Newton iterates by
rounding. To measure how far that goes, the reference was run with three reorderings of its
arithmetic (a dense LAPACK Cholesky; the derivatives and value by divisions and one logarithm
per product; both) on all cases below and compared with the core:

- durations differed by at most 5.8e-9 relative (seed 28; the barrier then stopped at a gap of
  1e-8 T, now 1e-6 T, then the polishing sweeps push the bounds to equality; with the reference
  in Rust's order the two are bit for bit equal at both gaps, Newton step counts included);
- knots differed by at most 1.9e-7 T. With the previous barrier (tau x30, no tangent step) the
  same experiment gave up to 3.0e-5 T at unchanged durations (seed 51: intervals 18 and 19
  traded 9e-5 s with their sum fixed, neither constraint binding on the split): the optimum is
  flat along such directions, so where the barrier stops on that set depends on rounding;
- removed points, knot counts and the choice between the barrier's and the sweeps' result
  (seeds 16, 36, 42, 55 keep the sweeps'; it is decided by margins of at least 1.1 %) were
  always equal; Newton step counts differed in at most 2 of 85 cases (3 of 80, by up to 11
  steps, with the previous barrier).

So durations are held to DURATION_RTOL (17x the worst measured), knots
loosely to KNOT_TOL (30x the worst seen on the flat set), removals and the fallback exactly,
and Newton step counts over all cases (at most 10 % of the cases differing, the total to
5 %): they reveal a reference whose schedule drifted from Rust's, which durations and knots,
converging to the same optimum, do not.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import knotshift
from knotshift import examples as ex
from knotshift import reference as ref

from checks import REL, check_trajectory, dense_eval, norm_of, random_case

#: |T_rust - T_ref| <= DURATION_RTOL * T (measured: 5.8e-9 at worst under reordered arithmetic).
DURATION_RTOL = 1e-7
#: max |t_rust - t_ref| <= KNOT_TOL * T (measured: 1.9e-7, and 3.0e-5 with the previous barrier,
#: where the optimum is flat).
KNOT_TOL = 1e-3

ARM = knotshift.TwoLinkArm(1.0, 0.8)


def _random_cases() -> dict:
    # Seeds 0..59 cover 1 to 6 dimensions, both norms, remove_knots on and off and the contour
    # tolerance on and off (tests/checks.py: random_case), and four fallbacks to the sweep.
    # Rarer paths: 168, 336 run a second barrier round with intervals frozen next to guarded
    # pieces (a removal under the tolerance); 468 skips the barrier (the sweeps reach (N-2) eta).
    out = {}
    for seed in [*range(60), 168, 336, 468]:
        case = random_case(seed)
        out[f"seed{seed}"] = case | {"label": f"seed {seed}"}
    return out


def _named_cases() -> dict:
    out = {}
    for name, pts, tols in [
        ("triangle", ex.triangle(30), (None, 5e-3)),
        ("circle", ex.circle(60), (None, 5e-3)),
        # The reference's contour checks make figure_eight(120) with a tolerance take 30 s.
        ("figure_eight", ex.figure_eight(120), (None,)),
        ("figure_eight60", ex.figure_eight(60), (5e-3,)),
        ("zigzag", ex.zigzag(400), (None, 5e-3)),
        ("random_smooth", ex.random_smooth(60, 6, 2), (None, 5e-3)),
    ]:
        v, a = ex.DEFAULT_BOUNDS[name.removesuffix("60")]
        for tol in tols:
            for norm in ("axis", "euclidean"):
                label = f"{name}-tol{tol}-{norm}"
                opts = {"tolerance": tol, "norm": norm}
                out[label] = {"points": pts, "vmax": v, "amax": a, "opts": opts, "label": label}
    return out


def _arm_cases() -> dict:
    # The joint-space cases of tests/test_kinematics.py (Cartesian contour tolerance).
    c = (
        knotshift.Contour((-0.6, 0.8))
        .line_to((-0.2, 0.8))
        .arc_to((-0.2, 1.2), center=(-0.2, 1.0))
        .line_to((-0.6, 0.8))
    )
    out = {}
    for n, tol, norm, vmax, amax in [
        (30, 1e-3, "axis", 3.0, 10.0),
        (30, 5e-3, "axis", 3.0, 10.0),
        (40, 5e-3, "euclidean", 3.0, 10.0),
        (50, 1e-3, "axis", [1.0, 1.5], [20.0, 15.0]),
    ]:
        label = f"arm-n{n}-tol{tol}-{norm}"
        out[label] = {
            "points": ARM.inverse(c.sample(n)),
            "vmax": vmax,
            "amax": amax,
            "opts": {"tolerance": tol, "norm": norm, "arm": ARM},
            "label": label,
        }
    return out


CASES = _random_cases() | _named_cases() | _arm_cases()


def describe(case: dict) -> str:
    p = case["points"]
    return (
        f"{case['label']}: points shape {p.shape}, vmax={case['vmax']!r}, "
        f"amax={case['amax']!r}, opts={case['opts']!r}, "
        f"points={np.array2string(p, precision=17, threshold=10_000)}"
    )


def check_reference_plan(spec: ref.ReferencePlan, case: dict, info: str) -> None:
    """The dense checks of tests/checks.py on a reference plan (without ``verify()``, which
    needs a native Trajectory), plus the exact re-check of (8) on the returned knots."""
    norm = case["opts"]["norm"]
    d = spec.control_points.shape[1]
    t, x, v, a = dense_eval(spec.knots, spec.control_points)
    v_lim = np.broadcast_to(np.asarray(case["vmax"], float), (d if norm == "axis" else 1,))
    a_lim = np.broadcast_to(np.asarray(case["amax"], float), (d if norm == "axis" else 1,))
    worst_v = float(np.max(norm_of(v, norm) / v_lim))
    worst_a = float(np.max(norm_of(a, norm) / a_lim))
    assert worst_v <= 1 + REL, f"reference velocity {worst_v!r}: {info}"
    assert worst_a <= 1 + REL, f"reference acceleration {worst_a!r}: {info}"
    for end in (0, -1):
        assert np.all(np.abs(v[end]) <= 1e-12) and np.all(np.abs(a[end]) <= 1e-12), info
    pts = np.asarray(case["points"], float)
    scale = max(1.0, float(np.max(np.abs(pts))))
    assert np.allclose(x[0], pts[0], rtol=0, atol=1e-12 * scale), info
    assert np.allclose(x[-1], pts[-1], rtol=0, atol=1e-12 * scale), info
    assert np.all(np.diff(spec.knots[3:-3]) > 0), f"a repeated interior knot: {info}"
    assert spec.duration <= spec.stats["initial_duration"] * (1 + 1e-12), info
    # Exactly, by the control points of (5) and (6) on the returned absolute knots.
    limits = ref.Limits.make(case["vmax"], case["amax"], norm, d)
    rv, ra = ref.all_ratios(list(spec.control_points), np.diff(spec.knots).tolist(), limits)
    assert rv <= 1.0 and ra <= 1.0, f"reference ratios {rv!r}, {ra!r}: {info}"


@functools.cache
def plans(name: str) -> tuple:
    """Rust and reference plans of case ``name``, interior-point and sweep (computed once)."""
    case = CASES[name]
    args = (case["points"], case["vmax"], case["amax"])
    return (
        knotshift.plan(*args, method="interior-point", **case["opts"]),
        ref.plan(*args, method="interior-point", **case["opts"]),
        knotshift.plan(*args, method="sweep", **case["opts"]),
        ref.plan(*args, method="sweep", **case["opts"]),
    )


@pytest.mark.parametrize("name", list(CASES))
def test_interior_point_rust_matches_the_reference(name):
    case = CASES[name]
    pts, vmax, amax, opts = case["points"], case["vmax"], case["amax"], case["opts"]
    info = describe(case)
    rust, spec, rust_sweep, spec_sweep = plans(name)

    # Both are feasible everywhere (dense) and never longer than their sweep.
    check_trajectory(rust, pts, vmax, amax, opts["norm"], label=info)
    check_reference_plan(spec, case, info)
    assert rust.duration <= rust_sweep.duration, (rust.duration, rust_sweep.duration, info)
    assert spec.duration <= spec_sweep.duration, (spec.duration, spec_sweep.duration, info)

    # Rust against the reference (tolerances: module docstring).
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
    # The barrier runs unless the sweeps reach (N - 2) eta, below which it cannot go.
    floor = (len(pts) - len(spec.merged_points) + 1) * opts.get("eta", 0.005)
    skipped = spec_sweep.stats["duration"] <= floor
    assert (rust.stats.newton_steps == 0) == skipped, (rust.stats.newton_steps, skipped, info)
    assert (spec.stats["newton_steps"] == 0) == skipped, (spec.stats["newton_steps"], info)
    # Both keep the sweeps' result in the same cases (then equal to it).
    fell_back = np.array_equal(spec.knots, spec_sweep.knots)
    assert np.array_equal(rust.knots, rust_sweep.knots) == fell_back, info


def test_newton_steps_agree_over_all_cases():
    # Durations and knots converge to the same optimum whatever the barrier's schedule, so they
    # cannot tell a reference that drifted from optimize.rs (e.g. another tau growth): the
    # Newton step counts can. Rounding alone changed the count in 3 of 80 cases (the total by
    # 0.5 %) in the experiment of the module docstring; a tau growth of 30 instead of 100 in
    # the reference changes it in 79 of 84 cases (the total by 7 %).
    rust = spec = 0
    differing = []
    for name in CASES:
        r, s, _, _ = plans(name)
        rust += r.stats.newton_steps
        spec += s.stats["newton_steps"]
        if r.stats.newton_steps != s.stats["newton_steps"]:
            differing.append((name, r.stats.newton_steps, s.stats["newton_steps"]))
    assert abs(rust - spec) <= 0.05 * spec, (rust, spec, differing)
    assert len(differing) <= 0.1 * len(CASES), differing


@pytest.mark.parametrize(("seed", "improves"), [(16, True), (36, True), (42, False), (55, True)])
def test_where_the_sweep_wins_the_barrier_also_runs_from_its_result(seed, improves):
    # Where the sweep removes knots, the barrier's rounds from the uniform start can end longer
    # (by 1.6 % to 27 % on these seeds, measured with the reference); both then run the barrier
    # from the sweeps' result too and keep the best: shorter than the sweep on seeds 16, 36 and
    # 55 (by 11 %, 7 % and 3.6 %), the sweep's own result on seed 42.
    rust, spec, rust_sweep, spec_sweep = plans(f"seed{seed}")
    for got, sweep in (
        (rust.duration, rust_sweep.duration),
        (spec.stats["duration"], spec_sweep.stats["duration"]),
    ):
        assert got <= sweep, seed
        assert (got < sweep * (1 - 1e-3)) == improves, (seed, got, sweep)
    assert spec.stats["knots_removed"] == rust.stats.knots_removed > 0, seed
    assert spec.stats["sweeps"] == rust.stats.sweeps, seed
    assert spec.stats["newton_steps"] == rust.stats.newton_steps > 0, seed
    if not improves:
        assert np.array_equal(spec.knots, spec_sweep.knots), seed
        assert np.array_equal(rust.knots, rust_sweep.knots), seed


def test_interior_point_is_the_reference_default():
    case = random_case(8)
    args = (case["points"], case["vmax"], case["amax"])
    default = ref.plan(*args, **case["opts"])
    ip = ref.plan(*args, method="interior-point", **case["opts"])
    sweep = ref.plan(*args, method="sweep", **case["opts"])
    assert np.array_equal(default.knots, ip.knots)
    assert default.stats["newton_steps"] == ip.stats["newton_steps"] > 0
    assert sweep.stats["newton_steps"] == 0
    assert ip.duration < sweep.duration


@pytest.mark.parametrize("method", ["newton", "Sweep", "interior_point", "", None, 3])
def test_bad_method_is_the_same_parameter_error(method):
    pts = ex.circle(10)
    with pytest.raises(knotshift.ParameterError) as rust:
        knotshift.plan(pts, 1.0, 2.0, method=method)
    with pytest.raises(knotshift.ParameterError) as spec:
        ref.plan(pts, 1.0, 2.0, method=method)
    assert str(spec.value) == str(rust.value)
    assert f"method = {method!r}" in str(spec.value)
    assert "'interior-point'" in str(spec.value) and "'sweep'" in str(spec.value)
