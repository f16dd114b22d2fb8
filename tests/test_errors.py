"""Every bad input raises the right KnotshiftError subclass (a ValueError) whose message names
the argument, the index where there is one, the value and the rule; never a panic. Identical
consecutive points are merged, not rejected. The planner releases the GIL."""

from __future__ import annotations

import re
import threading
import time

import numpy as np
import pytest

import knotshift
from knotshift import (
    BoundError,
    BSpline,
    DomainError,
    KnotError,
    KnotshiftError,
    NonFiniteError,
    ParameterError,
    ShapeError,
)
from knotshift import examples as ex

# A small valid planar path and a valid cubic spline to perturb.
P = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 0.5]])
KNOTS = np.array([0.0, 0, 0, 0, 1, 2, 3, 3, 3, 3])
CPS = np.arange(12.0).reshape(6, 2)

SUBCLASSES = [ShapeError, NonFiniteError, BoundError, ParameterError, KnotError, DomainError]


def value_str(v: float) -> str:
    """How the core prints a float in a message (Rust's ``{:?}``: ``0.0``, ``-1.0``, ``1e308``,
    ``1e-7``, ``NaN``, ``inf``)."""
    if np.isnan(v):
        return "NaN"
    if np.isinf(v):
        return "inf" if v > 0 else "-inf"
    text = repr(float(v))
    if "e" in text:
        mant, exp = text.split("e")
        text = f"{mant.removesuffix('.0')}e{int(exp)}"
    return text


def check(cls, fn, *args, match: str, **kwargs) -> KnotshiftError:
    """``fn(*args, **kwargs)`` raises exactly ``cls`` (a KnotshiftError and a ValueError, not a
    panic) with a message matching ``match`` (a regular expression, searched)."""
    with pytest.raises(cls, match=match) as info:
        fn(*args, **kwargs)
    e = info.value
    assert type(e) is cls, f"expected {cls.__name__}, got {type(e).__name__}: {e}"
    assert isinstance(e, KnotshiftError) and isinstance(e, ValueError)
    assert type(e).__name__ != "PanicException"
    return e


# --------------------------------------------------------------------------------------------
# The hierarchy
# --------------------------------------------------------------------------------------------


def test_exception_hierarchy():
    assert issubclass(KnotshiftError, ValueError)
    for cls in SUBCLASSES:
        assert issubclass(cls, KnotshiftError) and issubclass(cls, ValueError)
        assert cls is getattr(knotshift, cls.__name__)
    assert len(set(SUBCLASSES)) == 6
    # Catchable as ValueError, as users of a ValueError-raising API expect.
    with pytest.raises(ValueError):
        knotshift.plan(P, 0.0, 1.0)


# --------------------------------------------------------------------------------------------
# plan: points
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "row, col, value",
    [
        (0, 0, np.nan),
        (1, 1, np.nan),
        (4, 1, np.nan),
        (0, 1, np.inf),
        (2, 0, np.inf),
        (4, 0, np.inf),
        (0, 0, -np.inf),
        (3, 1, -np.inf),
        (4, 1, -np.inf),
    ],
)
@pytest.mark.parametrize("planner", ["plan", "plan_quadratic"])
def test_nonfinite_points_named_with_index_and_value(planner, row, col, value):
    pts = P.copy()
    pts[row, col] = value
    fn = getattr(knotshift, planner)
    args = (pts, 1.0, 2.0) if planner == "plan" else (pts, 1.0)
    e = check(
        NonFiniteError,
        fn,
        *args,
        match=re.escape(f"points[{row}, {col}] = {value_str(value)}") + r".*must be finite",
    )
    assert "NaN and inf are not allowed" in str(e)


def test_first_nonfinite_point_in_row_major_order_is_reported():
    pts = np.zeros((6, 3))
    pts[:, 0] = np.arange(6.0)
    pts[4, 0] = np.nan
    pts[2, 2] = -np.inf
    pts[2, 1] = np.inf
    check(NonFiniteError, knotshift.plan, pts, 1.0, 1.0, match=re.escape("points[2, 1] = inf"))


def test_nonfinite_point_in_high_dimension():
    pts = ex.random_smooth(30, 6, 0).copy()
    pts[17, 5] = np.nan
    check(NonFiniteError, knotshift.plan, pts, 1.0, 2.0, match=re.escape("points[17, 5] = NaN"))


POINT_SHAPE_CASES = {
    "1-D": (
        np.zeros(3),
        r"points: must be a 2-D array of shape \(M, d\), got shape \(3,\).*reshape\(-1, 1\)",
    ),
    "3-D": (np.zeros((4, 2, 2)), r"points: must be a 2-D array.*got shape \(4, 2, 2\)"),
    "0-D": (np.float64(1.0), r"points: must be a 2-D array.*got shape \(\)"),
    "empty list": ([], r"points: must be a 2-D array.*got shape \(0,\)"),
    "no rows": (np.zeros((0, 2)), r"points: has 0 rows; at least 2 points are needed"),
    "no columns": (np.zeros((3, 0)), r"points: must have at least one column"),
    "one row": ([[1.0, 2.0]], r"points: has 1 rows?; at least 2 points are needed"),
    "ragged": ([[0.0, 0.0], [1.0]], r"points: cannot be read as an array of floats"),
    "ragged deep": ([[0.0, 0.0], [1.0, [2.0]]], r"points: cannot be read as an array of floats"),
    "string": ("abc", r"points = 'abc': strings and bytes are not numbers"),
    "strings": ([["a", "b"], ["c", "d"]], r"points \(dtype <U1\): strings and bytes are not"),
    "None in rows": ([[0.0, None], [1.0, 2.0]], r"points\b"),
    "dict": ({"a": 1}, r"points: cannot be read as an array of floats"),
    "all identical": ([[1.0, 2.0]] * 4, r"points: all 4 points are identical; there is no motion"),
    "two identical": ([[3.0], [3.0]], r"points: all 2 points are identical"),
}


@pytest.mark.parametrize("name", sorted(POINT_SHAPE_CASES))
@pytest.mark.parametrize("planner", ["plan", "plan_quadratic"])
def test_bad_point_shapes(planner, name):
    pts, pattern = POINT_SHAPE_CASES[name]
    fn = getattr(knotshift, planner)
    args = (pts, 1.0, 2.0) if planner == "plan" else (pts, 1.0)
    if name == "None in rows":
        # None becomes NaN under float conversion: a NonFiniteError naming the entry.
        check(NonFiniteError, fn, *args, match=re.escape("points[0, 1] = NaN"))
    else:
        check(ShapeError, fn, *args, match=pattern)


# --------------------------------------------------------------------------------------------
# plan: bounds
# --------------------------------------------------------------------------------------------

BAD_BOUND_VALUES = [0.0, -0.0, -1.0, -2.5, np.nan, np.inf, -np.inf]


@pytest.mark.parametrize("value", BAD_BOUND_VALUES, ids=value_str)
@pytest.mark.parametrize("arg", ["vmax", "amax"])
def test_bad_scalar_bound(arg, value):
    kwargs = {"vmax": 1.0, "amax": 2.0, arg: value}
    e = check(
        BoundError,
        knotshift.plan,
        P,
        kwargs["vmax"],
        kwargs["amax"],
        match=re.escape(f"{arg}[0] = {value_str(value)}: ")
        + "bounds must be positive finite numbers",
    )
    assert str(e).startswith(arg)


@pytest.mark.parametrize("value", BAD_BOUND_VALUES, ids=value_str)
@pytest.mark.parametrize("arg", ["vmax", "amax"])
@pytest.mark.parametrize("index", [0, 2])
def test_bad_per_axis_bound_names_its_index(arg, value, index):
    pts = ex.random_smooth(20, 3, 1)
    bound = np.array([1.0, 1.5, 2.0])
    bound[index] = value
    kwargs = {"vmax": [1.0, 1.0, 1.0], "amax": [2.0, 2.0, 2.0], arg: bound}
    check(
        BoundError,
        knotshift.plan,
        pts,
        kwargs["vmax"],
        kwargs["amax"],
        match=re.escape(f"{arg}[{index}] = {value_str(value)}: bounds must be positive finite"),
    )


def test_euclidean_bad_bound_value():
    check(
        BoundError, knotshift.plan, P, -1.0, 1.0, norm="euclidean", match=re.escape("vmax[0] = -1")
    )
    check(
        BoundError,
        knotshift.plan,
        P,
        1.0,
        np.nan,
        norm="euclidean",
        match=re.escape("amax[0] = NaN"),
    )


@pytest.mark.parametrize("arg", ["vmax", "amax"])
@pytest.mark.parametrize("length", [0, 3, 5])
def test_bound_of_wrong_length_for_axis_norm(arg, length):
    bound = np.ones(length)
    kwargs = {"vmax": 1.0, "amax": 2.0, arg: bound}
    check(
        ShapeError,
        knotshift.plan,
        P,
        kwargs["vmax"],
        kwargs["amax"],
        match=re.escape(
            f"{arg}: has length {length}; with norm='axis' it must be a scalar or have one "
            "entry per axis (d = 2)"
        ),
    )


@pytest.mark.parametrize("arg", ["vmax", "amax"])
@pytest.mark.parametrize("bound", [[1.0, 1.0], [1.0, 2.0, 3.0], []], ids=["len2", "len3", "len0"])
def test_array_bound_for_euclidean_norm(arg, bound):
    kwargs = {"vmax": 1.0, "amax": 2.0, arg: np.asarray(bound, float)}
    check(
        ShapeError,
        knotshift.plan,
        P,
        kwargs["vmax"],
        kwargs["amax"],
        norm="euclidean",
        match=re.escape(
            f"{arg}: has length {len(bound)}; with norm='euclidean' it must be a scalar"
        ),
    )


@pytest.mark.parametrize("arg", ["vmax", "amax"])
def test_bound_of_wrong_rank_or_type(arg):
    for bad, pattern in [
        ([[1.0, 1.0]], rf"{arg}: must be a scalar or a 1-D array, got shape \(1, 2\)"),
        (np.ones((2, 2, 1)), rf"{arg}: must be a scalar or a 1-D array"),
        ("fast", rf"{arg} = 'fast': strings and bytes are not numbers"),
        ([1.0, [2.0]], rf"{arg}: cannot be read as an array of floats"),
    ]:
        kwargs = {"vmax": 1.0, "amax": 2.0, arg: bad}
        check(ShapeError, knotshift.plan, P, kwargs["vmax"], kwargs["amax"], match=pattern)


NONE_AND_BOOLEAN_BOUNDS = [
    (None, r"= None: must be a positive finite number"),
    (True, r"= True: must be a positive finite number, not a boolean"),
    (np.bool_(True), r"= np.True_: must be a positive finite number, not a boolean"),
    ([True, False], r"= \[True, False\]: must be a positive finite number, not a boolean"),
]


@pytest.mark.parametrize(
    "arg, bad, pattern",
    [(arg, bad, pat) for arg in ("vmax", "amax") for bad, pat in NONE_AND_BOOLEAN_BOUNDS]
    # jmax=None means no jerk bound.
    + [("jmax", bad, pat) for bad, pat in NONE_AND_BOOLEAN_BOUNDS if bad is not None],
    ids=repr,
)
def test_none_and_boolean_bounds_are_refused(arg, bad, pattern):
    # NumPy reads None as NaN and True as 1.0: the message names what the caller passed.
    kwargs = {"vmax": 1.0, "amax": 2.0, arg: bad}
    check(BoundError, knotshift.plan, P, match=f"{arg} {pattern}", **kwargs)
    if arg != "jmax":
        with pytest.raises(BoundError, match=f"{arg} {pattern}"):
            knotshift.OnlinePlanner(kwargs["vmax"], kwargs["amax"], dim=2)


@pytest.mark.parametrize("eta", [float("nan"), -1.0, 0.0, float("inf")], ids=repr)
def test_verify_refuses_a_bad_eta(eta):
    traj = knotshift.plan(P, 1.0, 2.0)
    with pytest.raises(ParameterError, match=r"eta = .*: must be a positive finite number"):
        traj.verify(eta=eta)
    assert traj.verify(eta=0.005).ok


# --------------------------------------------------------------------------------------------
# plan: scalar options
# --------------------------------------------------------------------------------------------

PARAMETER_CASES = [
    # (keyword, value, message pattern)
    ("eta", 0.0, r"eta = 0: must be a positive finite number \(seconds\)"),
    ("eta", -0.0, r"eta = -0: must be a positive finite number"),
    ("eta", -0.005, r"eta = -0\.005: must be a positive finite number"),
    ("eta", np.nan, r"eta = NaN: must be a positive finite number"),
    ("eta", np.inf, r"eta = inf: must be a positive finite number"),
    ("eta", "0.005", r"eta = '0\.005': must be a real number"),
    ("eta", None, r"eta = None: must be a real number"),
    ("eta", True, r"eta = True: must be a real number"),
    ("eta", 1j, r"eta = 1j: must be a real number"),
    ("eps", 0.0, r"eps = 0: must lie in the open interval \(0, 1\)"),
    ("eps", 1.0, r"eps = 1: must lie in the open interval \(0, 1\)"),
    ("eps", -1e-6, r"eps = -0\.000001: must lie in the open interval \(0, 1\)"),
    ("eps", 1.5, r"eps = 1\.5: must lie in the open interval \(0, 1\)"),
    ("eps", np.nan, r"eps = NaN: must lie in the open interval \(0, 1\)"),
    ("eps", np.inf, r"eps = inf: must lie in the open interval \(0, 1\)"),
    ("eps", "small", r"eps = 'small': must be a real number"),
    ("tolerance", 0.0, r"tolerance = 0: must be a positive finite number or None"),
    ("tolerance", -0.1, r"tolerance = -0\.1: must be a positive finite number or None"),
    ("tolerance", np.nan, r"tolerance = NaN: must be a positive finite number or None"),
    ("tolerance", np.inf, r"tolerance = inf: must be a positive finite number or None"),
    ("tolerance", "1mm", r"tolerance = '1mm': must be a real number"),
    ("max_sweeps", 0, r"max_sweeps = 0: must be at least 1"),
    ("max_sweeps", -5, r"max_sweeps = -5: must be at least 1"),
    ("max_sweeps", 1.5, r"max_sweeps = 1\.5: must be an integer"),
    ("max_sweeps", 10.0, r"max_sweeps = 10\.0: must be an integer"),
    ("max_sweeps", "10", r"max_sweeps = '10': must be an integer"),
    ("max_sweeps", None, r"max_sweeps = None: must be an integer"),
    ("max_sweeps", True, r"max_sweeps = True: must be an integer"),
    (
        "norm",
        "l2",
        r"norm = 'l2': unknown norm; expected 'axis' \(per-axis limits\) or 'euclidean'",
    ),
    ("norm", "AXIS", r"norm = 'AXIS': unknown norm"),
    ("norm", "", r"norm = '': unknown norm"),
    ("norm", "euclidean ", r"norm = 'euclidean ': unknown norm"),
    ("norm", 2, r"norm = 2: must be 'axis' or 'euclidean'"),
    ("norm", None, r"norm = None: must be 'axis' or 'euclidean'"),
    ("norm", b"axis", r"norm = b'axis': must be 'axis' or 'euclidean'"),
    ("norm", ["axis"], r"norm = \['axis'\]: must be 'axis' or 'euclidean'"),
]


@pytest.mark.parametrize("key, value, pattern", PARAMETER_CASES, ids=lambda x: repr(x)[:20])
def test_bad_plan_options(key, value, pattern):
    check(ParameterError, knotshift.plan, P, 1.0, 2.0, match=pattern, **{key: value})


@pytest.mark.parametrize(
    "value, pattern", [(c[1], c[2]) for c in PARAMETER_CASES if c[0] == "norm"]
)
def test_bad_norm_plan_quadratic(value, pattern):
    check(ParameterError, knotshift.plan_quadratic, P, 1.0, norm=value, match=pattern)


def test_numpy_scalar_options_are_accepted():
    base = knotshift.plan(P, 1.0, 2.0, eta=0.01, eps=1e-6, max_sweeps=50)
    other = knotshift.plan(
        P,
        np.float32(1.0),
        np.float64(2.0),
        eta=np.float64(0.01),
        eps=np.float64(1e-6),
        max_sweeps=np.int64(50),
    )
    assert np.array_equal(base.knots, other.knots)


@pytest.mark.parametrize("flag", ["yes", 1, 2.5, np.bool_(True), [1], (0,), {"a"}], ids=repr)
def test_remove_knots_truthy_values_mean_true(flag):
    pts, (vmax, amax) = ex.cam_like(500), ex.DEFAULT_BOUNDS["cam_like"]
    want = knotshift.plan(pts, vmax, amax, remove_knots=True, method="sweep")
    assert want.stats.knots_removed > 0  # the case actually exercises removal
    got = knotshift.plan(pts, vmax, amax, remove_knots=flag, method="sweep")
    assert np.array_equal(got.knots, want.knots)
    assert got.stats.knots_removed == want.stats.knots_removed


@pytest.mark.parametrize("flag", [0, "", None, [], np.bool_(False), 0.0], ids=repr)
def test_remove_knots_falsy_values_mean_false(flag):
    pts, (vmax, amax) = ex.cam_like(500), ex.DEFAULT_BOUNDS["cam_like"]
    want = knotshift.plan(pts, vmax, amax, remove_knots=False)
    got = knotshift.plan(pts, vmax, amax, remove_knots=flag)
    assert np.array_equal(got.knots, want.knots)
    assert got.stats.knots_removed == 0


def test_valid_extreme_options_are_accepted():
    knotshift.plan(P, 1.0, 2.0, eps=1e-15)
    knotshift.plan(P, 1.0, 2.0, eps=1 - 1e-12)
    knotshift.plan(P, 1.0, 2.0, eta=1e-9)
    knotshift.plan(P, 1.0, 2.0, tolerance=1e-9)
    knotshift.plan(P, 1.0, 2.0, tolerance=None)
    knotshift.plan(P, 1.0, 2.0, max_sweeps=1)
    knotshift.plan(P, [1.0, 2.0], [2.0, 3.0])
    knotshift.plan(P, np.array([1.0]), 2.0, norm="euclidean")


def test_eta_too_small_for_the_motion_in_double_precision():
    # 1e-12 s intervals in a motion of seconds: the knot times would round by 2% of an
    # interval, so the bounds could not be guaranteed on the returned knots.
    check(ParameterError, knotshift.plan, P, 1.0, 2.0, eta=1e-12, match=r"eta = 1e-12: .*double")


def test_bounds_outside_the_representable_range_are_refused():
    for bad in (1e-320, 1e-300, 1e300):
        check(BoundError, knotshift.plan, P, bad, 1.0, match=r"vmax\[0\] = .*between 1e-290")
        check(BoundError, knotshift.plan, P, 1.0, bad, match=r"amax\[0\] = .*between 1e-290")


def test_unscalable_problem_names_points():
    # A vmax so small that the motion would last 1e280 s: named, typed, no inf or NaN returned.
    check(ParameterError, knotshift.plan, P, 1e-280, 1.0, match=r"eta = .*too long for intervals")
    check(
        ParameterError,
        knotshift.plan,
        np.array([[0.0], [1e308], [-1e308]]),
        1.0,
        1.0,
        match=r"points",
    )


def test_a_motion_too_long_for_double_precision_names_the_points_and_bound_that_set_it():
    # The refusal names eta (the remedy), and also the constraint whose uniform stretch makes
    # the motion that long: the rows it reads and its bound.
    pts = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    check(
        ParameterError,
        knotshift.plan,
        pts,
        1e-200,
        1.0,
        match=r"^eta = .*velocity through points \[0, 1\] against vmax",
    )
    check(
        ParameterError,
        knotshift.plan,
        pts,
        1.0,
        1e-200,
        match=r"acceleration through points \[0, 1, 2\] against amax",
    )
    far = np.array([[0.0, 0.0], [1.0, 1.0], [-1e308, 2.0]])
    check(ParameterError, knotshift.plan, far, 1.0, 1.0, match=r"through points \[1, 2\]")
    online = knotshift.OnlinePlanner(1e-200, 1.0, dim=2)
    check(ParameterError, online.push, pts, match=r"velocity through points \[0, 1\] against vmax")


def test_points_without_columns_name_points_whatever_the_bounds():
    # With per-axis bounds the bounds were matched to d = 0 axes first, blaming vmax.
    for v, a in [(np.ones(7), np.ones(7)), (1.0, 1.0)]:
        check(ShapeError, knotshift.plan, np.zeros((16, 0)), v, a, match=r"^points: .*column")


def test_online_eta_whose_defaults_overflow_names_eta():
    # The default horizon and lead grow with eta (10 eta): at 1e308 they overflowed and the
    # error named `horizon`, which the caller never passed.
    check(
        ParameterError,
        knotshift.OnlinePlanner,
        1.0,
        2.0,
        dim=3,
        eta=1e308,
        match=r"^eta = 1e308: too large: the default horizon",
    )


def test_eta_too_long_for_double_precision_names_eta():
    check(ParameterError, knotshift.plan, P, 1.0, 1.0, eta=1e308, match=r"^eta = ")


# --------------------------------------------------------------------------------------------
# plan_quadratic: bounds
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("value", BAD_BOUND_VALUES, ids=value_str)
def test_plan_quadratic_bad_bound(value):
    check(
        BoundError,
        knotshift.plan_quadratic,
        P,
        value,
        match=re.escape(f"vmax[0] = {value_str(value)}: bounds must be positive finite numbers"),
    )
    check(
        BoundError,
        knotshift.plan_quadratic,
        P,
        [1.0, value],
        match=re.escape(f"vmax[1] = {value_str(value)}: bounds must be positive finite numbers"),
    )


def test_plan_quadratic_bound_shapes():
    check(
        ShapeError,
        knotshift.plan_quadratic,
        P,
        [1.0, 1.0, 1.0],
        match=re.escape("vmax: has length 3; with norm='axis'"),
    )
    check(ShapeError, knotshift.plan_quadratic, P, [], match=re.escape("vmax: has length 0"))
    check(
        ShapeError,
        knotshift.plan_quadratic,
        P,
        [1.0, 1.0],
        norm="euclidean",
        match=re.escape("vmax: has length 2; with norm='euclidean' it must be a scalar"),
    )
    check(
        ShapeError,
        knotshift.plan_quadratic,
        P,
        [[1.0]],
        match=r"vmax: must be a scalar or a 1-D array",
    )


def test_plan_quadratic_overflowing_knots_name_a_user_argument():
    """BUG (at the time of writing): a bound so small (or a path so long) that the knots of (12)
    overflow is reported as ``NonFiniteError: knots[3] = inf``, naming a ``knots`` array the
    caller never passed. ``plan`` reports the same situation as a ParameterError naming
    ``points`` (no finite stretch); ``plan_quadratic`` should name ``vmax`` or ``points``."""
    for args in [(P, 1e-320), (np.array([[0.0], [1e308], [-1e308]]), 1.0)]:
        with pytest.raises(KnotshiftError) as info:
            knotshift.plan_quadratic(*args)
        msg = str(info.value)
        assert re.match(r"(vmax|points)\b", msg), (
            f"plan_quadratic{args!r:.60}: message names no argument of the call: {msg!r}"
        )


# --------------------------------------------------------------------------------------------
# Identical consecutive points are merged
# --------------------------------------------------------------------------------------------


def test_duplicated_row_is_merged_and_plan_equals_deduplicated_plan():
    base = ex.circle(30)
    dup = np.insert(base, 7, base[6], axis=0)  # row 7 repeats row 6
    traj = knotshift.plan(dup, 1.0, 2.0)
    assert traj.merged_points == (7,)
    assert traj.points.shape == dup.shape and np.array_equal(traj.points, dup)
    ref = knotshift.plan(base, 1.0, 2.0)
    assert ref.merged_points == ()
    assert traj.knots.shape == ref.knots.shape
    np.testing.assert_allclose(traj.knots, ref.knots, rtol=0, atol=1e-15 * max(1.0, ref.duration))
    np.testing.assert_array_equal(traj.control_points, ref.control_points)
    assert traj.duration == pytest.approx(ref.duration, rel=1e-15)


def test_several_duplicates_merge_and_removed_points_use_input_indices():
    base = ex.cam_like(500)  # dense: knot removal happens
    vmax, amax = ex.DEFAULT_BOUNDS["cam_like"]
    # Row 0 repeated, a triple at 100, a pair at 250 and the last row repeated.
    dup = np.concatenate(
        [base[:1], base[:101], base[100:101], base[100:251], base[250:], base[-1:]]
    )
    traj = knotshift.plan(dup, vmax, amax, method="sweep")
    expected_merged = (1, 102, 103, 254, len(dup) - 1)
    assert traj.merged_points == expected_merged
    for i in expected_merged:
        assert np.array_equal(dup[i], dup[i - 1])
    ref = knotshift.plan(base, vmax, amax, method="sweep")
    np.testing.assert_allclose(traj.knots, ref.knots, rtol=0, atol=1e-15 * max(1.0, ref.duration))
    np.testing.assert_array_equal(traj.control_points, ref.control_points)
    # removed_points index the rows of the input as given, i.e. skip the merged rows.
    assert ref.stats.knots_removed > 0
    kept = [i for i in range(len(dup)) if i not in set(expected_merged)]
    assert len(kept) == len(base)
    assert traj.removed_points == tuple(kept[r] for r in ref.removed_points)


def test_non_consecutive_repeats_are_not_merged():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [1.0, 0.0]])
    traj = knotshift.plan(pts, 1.0, 2.0)
    assert traj.merged_points == ()


def test_plan_quadratic_merges_duplicates():
    base = ex.circle(20)
    dup = np.insert(base, 5, base[4], axis=0)
    a, b = knotshift.plan_quadratic(dup, 1.0), knotshift.plan_quadratic(base, 1.0)
    np.testing.assert_allclose(a.knots, b.knots, rtol=0, atol=1e-15 * max(1.0, b.duration))
    np.testing.assert_array_equal(a.control_points, b.control_points)


# --------------------------------------------------------------------------------------------
# BSpline construction
# --------------------------------------------------------------------------------------------


def test_non_increasing_knots_named_with_index():
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 2, 1, 3, 3, 3, 3],
        CPS,
        match=re.escape("knots[5] = 1.0: knots must be non-decreasing, but knots[4] = 2.0"),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 1, 2, 3, 3, 3, 2.5],
        CPS,
        match=re.escape("knots[9] = 2.5: knots must be non-decreasing, but knots[8] = 3.0"),
    )
    check(
        KnotError,
        BSpline,
        [3.0, 3, 3, 3, 2, 1, 0, 0, 0, 0],
        CPS,
        match=re.escape("knots[4] = 2.0: knots must be non-decreasing"),
    )


def test_interior_multiplicity_above_degree():
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 1, 1, 1, 1, 3, 3, 3, 3],
        np.zeros((8, 2)),
        match=re.escape("knots[7] = 1.0: interior knot multiplicity must be at most p = 3"),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 1, 2, 2, 2, 3, 3, 3],
        np.zeros(7),
        degree=2,
        match=re.escape("knots[6] = 2.0: interior knot multiplicity must be at most p = 2"),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0.5, 0.5, 1, 1],
        np.zeros(4),
        degree=1,
        match=re.escape("knots[3] = 0.5: interior knot multiplicity must be at most p = 1"),
    )
    # Multiplicity exactly p is fine.
    BSpline([0.0, 0, 0, 0, 1, 1, 1, 3, 3, 3, 3], np.zeros((7, 2)))


def test_end_knots_not_clamped():
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0.5, 1, 2, 3, 3, 3, 3],
        CPS,
        match=re.escape(
            "knots[3] = 0.5: the first p + 1 = 4 knots must be equal (clamped start) "
            "to knots[0] = 0"
        ),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 1, 2, 2.5, 3, 3, 3],
        CPS,
        match=re.escape(
            "knots[6] = 2.5: the last p + 1 = 4 knots must be equal (clamped end) to knots[9] = 3.0"
        ),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 1, 2, 3, 3, 3, 3.5],
        CPS,
        match=re.escape(
            "knots[8] = 3.0: the last p + 1 = 4 knots must be equal (clamped end) to knots[9] = 3.5"
        ),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 0, 3, 3, 3, 3],
        np.zeros(5),
        match=re.escape("knots[4] = 0.0: the start knot may appear at most p + 1 = 4 times"),
    )
    check(
        KnotError,
        BSpline,
        [0.0, 0, 0, 0, 3, 3, 3, 3, 3],
        np.zeros(5),
        match=re.escape("knots[4] = 3.0: the end knot may appear at most p + 1 = 4 times"),
    )
    check(
        KnotError, BSpline, [1.0] * 10, CPS, match=r"knots\[4\] = 1\.0: .*at most p \+ 1 = 4 times"
    )


def test_knot_count_mismatch_is_shape_error():
    check(
        ShapeError,
        BSpline,
        KNOTS[:-1],
        CPS,
        match=re.escape(
            "knots: has length 9; 6 control points of degree 3 need n + p + 1 = 10 knots"
        ),
    )
    check(
        ShapeError,
        BSpline,
        np.r_[KNOTS, 3.0],
        CPS,
        match=re.escape(
            "knots: has length 11; 6 control points of degree 3 need n + p + 1 = 10 knots"
        ),
    )
    check(
        ShapeError,
        BSpline,
        KNOTS,
        CPS[:5],
        match=re.escape("knots: has length 10; 5 control points"),
    )
    check(
        ShapeError,
        BSpline,
        KNOTS,
        CPS,
        degree=2,
        match=re.escape("6 control points of degree 2 need n + p + 1 = 9 knots"),
    )
    check(
        ShapeError,
        BSpline,
        [0.0, 0, 0, 3, 3, 3],
        np.zeros(3),
        match=re.escape(
            "control_points: has 3 rows; a clamped spline of degree 3 needs at least 4"
        ),
    )
    check(ShapeError, BSpline, [], [], match=r"control_points: has 0 rows")


def test_bad_array_shapes_for_bspline():
    check(
        ShapeError,
        BSpline,
        KNOTS.reshape(2, 5),
        CPS,
        match=re.escape("knots: must be a 1-D array, got shape (2, 5)"),
    )
    check(
        ShapeError, BSpline, 1.0, CPS, match=re.escape("knots: must be a 1-D array, got shape ()")
    )
    check(
        ShapeError,
        BSpline,
        KNOTS,
        np.zeros((6, 2, 1)),
        match=r"control_points: must be a 2-D array.*\(6, 2, 1\)",
    )
    check(
        ShapeError,
        BSpline,
        KNOTS,
        np.zeros((6, 0)),
        match=r"control_points: must have at least one column",
    )
    check(
        ShapeError,
        BSpline,
        KNOTS,
        "abcdef",
        match=r"control_points = 'abcdef': strings and bytes are not numbers",
    )
    check(
        ShapeError,
        BSpline,
        [0, 0, [0], 0, 1, 2, 3, 3, 3, 3],
        CPS,
        match=r"knots: cannot be read as an array of floats",
    )
    check(
        ShapeError,
        BSpline,
        KNOTS,
        [[0.0, 1.0]] * 5 + [[1.0]],
        match=r"control_points: cannot be read",
    )


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf], ids=value_str)
def test_nonfinite_knots_and_control_points(value):
    k = KNOTS.copy()
    k[4] = value
    check(
        NonFiniteError,
        BSpline,
        k,
        CPS,
        match=re.escape(f"knots[4] = {value_str(value)}: must be finite"),
    )
    k = KNOTS.copy()
    k[0] = value
    check(
        NonFiniteError,
        BSpline,
        k,
        CPS,
        match=re.escape(f"knots[0] = {value_str(value)}: must be finite"),
    )
    c = CPS.copy()
    c[3, 1] = value
    check(
        NonFiniteError,
        BSpline,
        KNOTS,
        c,
        match=re.escape(f"control_points[3, 1] = {value_str(value)}: must be finite"),
    )
    c1 = np.arange(6.0)
    c1[5] = value
    check(
        NonFiniteError,
        BSpline,
        KNOTS,
        c1,
        match=re.escape("control_points[5") + r".*must be finite",
    )


@pytest.mark.parametrize(
    "degree, pattern",
    [
        (0, r"degree = 0: must be at least 1"),
        (-1, r"degree = -1: must be at least 1"),
        (8, r"degree = 8: must be between 1 and 7"),
        (3.0, r"degree = 3\.0: must be an integer"),
        ("3", r"degree = '3': must be an integer"),
        (True, r"degree = True: must be an integer"),
        (None, r"degree = None: must be an integer"),
    ],
)
def test_bad_degree(degree, pattern):
    check(ParameterError, BSpline, KNOTS, CPS, degree=degree, match=pattern)


# --------------------------------------------------------------------------------------------
# BSpline evaluation
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("scalar", [False, True])
def test_evaluation_outside_domain_or_nan(scalar):
    spl = BSpline(KNOTS, CPS[:, 0] if scalar else CPS)
    dom = re.escape("outside the spline's domain [0.0, 3.0]")
    check(DomainError, spl, np.nan, match=re.escape("t[0] = NaN: evaluation times must not be NaN"))
    check(
        DomainError,
        spl,
        [0.0, 1.0, np.nan],
        match=re.escape("t[2] = NaN: evaluation times must not be NaN"),
    )
    check(DomainError, spl, [0.0, 3.5], match=re.escape("t[1] = 3.5: ") + dom)
    check(DomainError, spl, -0.25, match=re.escape("t[0] = -0.25: ") + dom)
    check(DomainError, spl, np.inf, match=re.escape("t[0] = inf: ") + dom)
    check(DomainError, spl, [1.0, 2.0, -np.inf], match=re.escape("t[2] = -inf: ") + dom)
    check(
        DomainError,
        spl,
        np.nextafter(3.0, 4.0),
        match=re.escape("t[0] = 3.0000000000000004: ") + dom,
    )
    check(DomainError, spl, np.nextafter(3.0, 4.0), nu=2, match=r"t\[0\]")
    # The index is that of the flattened array for multi-dimensional t.
    check(DomainError, spl, [[0.0, 1.0], [4.0, 2.0]], match=re.escape("t[2] = 4.0: ") + dom)
    # The first offending time is named, and NaN is named as NaN even after an out-of-domain time.
    check(DomainError, spl, [5.0, np.nan], match=re.escape("t[0] = 5"))
    check(DomainError, spl, [1.0, np.nan, 5.0], match=re.escape("t[1] = NaN"))
    # The ends themselves are inside.
    spl([0.0, 3.0])


def test_bad_nu():
    spl = BSpline(KNOTS, CPS)
    check(ParameterError, spl, 1.0, -1, match=r"nu = -1: must be at least 0")
    check(ParameterError, spl, 1.0, nu=-7, match=r"nu = -7: must be at least 0")
    check(ParameterError, spl, 1.0, nu=1.0, match=r"nu = 1\.0: must be an integer")
    check(ParameterError, spl, 1.0, nu="1", match=r"nu = '1': must be an integer")
    check(ParameterError, spl, 1.0, nu=None, match=r"nu = None: must be an integer")
    assert np.array_equal(spl(1.0, nu=4), np.zeros(2))
    assert np.array_equal(spl(1.0, nu=np.int32(1)), spl(1.0, nu=1))


def test_bad_evaluation_time_types():
    spl = BSpline(KNOTS, CPS)
    check(ShapeError, spl, "one", match=r"t = 'one': strings and bytes are not numbers")
    check(ShapeError, spl, [[1.0], [1.0, 2.0]], match=r"t: cannot be read as an array of floats")
    check(ShapeError, spl, 1 + 1j, match=r"t: complex values are not allowed")


def test_trajectory_holds_end_states_but_rejects_nan():
    traj = knotshift.plan(P, 1.0, 2.0)
    before, after = traj([-1.0, traj.duration + 1.0]), traj([-1.0, traj.duration + 1.0], 1)
    assert np.array_equal(before[0], P[0]) and np.array_equal(before[1], P[-1])
    assert np.array_equal(after, np.zeros((2, 2)))
    check(
        DomainError,
        traj,
        [0.0, np.nan],
        match=re.escape("t[1] = NaN: evaluation times must not be NaN"),
    )
    for dt in (0.0, -0.01, np.nan, np.inf):
        check(ParameterError, traj.sample, dt, match=r"^dt = ")
    check(ParameterError, traj.sample, "0.01", match=r"dt = '0\.01': must be a real number")
    check(ParameterError, traj.sample, 1e-12, match=r"dt = 1e-12: gives \d+ samples")
    check(ParameterError, traj.max_velocity, "l1", match=r"norm = 'l1': unknown norm")
    check(
        ParameterError, traj.max_acceleration, 3, match=r"norm = 3: must be 'axis' or 'euclidean'"
    )


# --------------------------------------------------------------------------------------------
# No bad input panics
# --------------------------------------------------------------------------------------------

_SPL = BSpline(KNOTS, CPS)
_NANP = P.copy()
_NANP[2, 1] = np.nan

BAD_CALLS = {
    "plan nan point": lambda: knotshift.plan(_NANP, 1, 1),
    "plan inf point": lambda: knotshift.plan(np.where(P == 1, np.inf, P), 1, 1),
    "plan 1-D": lambda: knotshift.plan(np.arange(5.0), 1, 1),
    "plan 3-D": lambda: knotshift.plan(np.zeros((3, 2, 2)), 1, 1),
    "plan empty": lambda: knotshift.plan([], 1, 1),
    "plan empty 2-D": lambda: knotshift.plan(np.zeros((0, 3)), 1, 1),
    "plan zero columns": lambda: knotshift.plan(np.zeros((4, 0)), 1, 1),
    "plan one row": lambda: knotshift.plan([[0.0, 1.0]], 1, 1),
    "plan ragged": lambda: knotshift.plan([[0.0, 1.0], [2.0]], 1, 1),
    "plan string": lambda: knotshift.plan("points", 1, 1),
    "plan identical": lambda: knotshift.plan(np.ones((9, 3)), 1, 1),
    "plan vmax 0": lambda: knotshift.plan(P, 0.0, 1),
    "plan vmax -inf": lambda: knotshift.plan(P, -np.inf, 1),
    "plan amax nan": lambda: knotshift.plan(P, 1, np.nan),
    "plan amax neg axis": lambda: knotshift.plan(P, 1, [1, -1]),
    "plan vmax len 3": lambda: knotshift.plan(P, [1, 1, 1], 1),
    "plan vmax len 0": lambda: knotshift.plan(P, [], 1),
    "plan vmax euclid array": lambda: knotshift.plan(P, [1, 1], 1, norm="euclidean"),
    "plan vmax 2-D": lambda: knotshift.plan(P, [[1, 1]], 1),
    "plan eta 0": lambda: knotshift.plan(P, 1, 1, eta=0),
    "plan eta nan": lambda: knotshift.plan(P, 1, 1, eta=np.nan),
    "plan eta huge": lambda: knotshift.plan(P, 1, 1, eta=1e308),
    "plan eps 0": lambda: knotshift.plan(P, 1, 1, eps=0),
    "plan eps 1": lambda: knotshift.plan(P, 1, 1, eps=1),
    "plan tolerance 0": lambda: knotshift.plan(P, 1, 1, tolerance=0),
    "plan tolerance nan": lambda: knotshift.plan(P, 1, 1, tolerance=np.nan),
    "plan max_sweeps 0": lambda: knotshift.plan(P, 1, 1, max_sweeps=0),
    "plan max_sweeps float": lambda: knotshift.plan(P, 1, 1, max_sweeps=2.5),
    "plan norm unknown": lambda: knotshift.plan(P, 1, 1, norm="manhattan"),
    "plan norm int": lambda: knotshift.plan(P, 1, 1, norm=1),
    "plan tiny vmax": lambda: knotshift.plan(P, 1e-320, 1e-320),
    "plan huge points": lambda: knotshift.plan(P * 1e308, 1, 1),
    "quad nan point": lambda: knotshift.plan_quadratic(_NANP, 1),
    "quad one row": lambda: knotshift.plan_quadratic([[1.0]], 1),
    "quad identical": lambda: knotshift.plan_quadratic([[1.0], [1.0]], 1),
    "quad vmax 0": lambda: knotshift.plan_quadratic(P, 0),
    "quad vmax len": lambda: knotshift.plan_quadratic(P, [1, 2, 3]),
    "quad norm": lambda: knotshift.plan_quadratic(P, 1, norm="max"),
    "quad tiny vmax": lambda: knotshift.plan_quadratic(P, 1e-320),
    "bspline decreasing": lambda: BSpline([0.0, 0, 0, 0, 2, 1, 3, 3, 3, 3], CPS),
    "bspline multiplicity": lambda: BSpline(
        [0.0, 0, 0, 0, 1, 1, 1, 1, 3, 3, 3, 3], np.zeros((8, 1))
    ),
    "bspline unclamped": lambda: BSpline(np.arange(10.0), CPS),
    "bspline too few knots": lambda: BSpline(KNOTS[:-2], CPS),
    "bspline too many knots": lambda: BSpline(np.r_[KNOTS, 3, 3], CPS),
    "bspline too few cps": lambda: BSpline([0.0, 0, 0, 1, 1, 1], np.zeros((2, 2))),
    "bspline no cps": lambda: BSpline([], np.zeros((0, 2))),
    "bspline nan knot": lambda: BSpline(np.where(KNOTS == 2, np.nan, KNOTS), CPS),
    "bspline inf cp": lambda: BSpline(KNOTS, np.where(CPS == 5, np.inf, CPS)),
    "bspline degree 0": lambda: BSpline(KNOTS, CPS, degree=0),
    "bspline degree 99": lambda: BSpline(KNOTS, CPS, degree=99),
    "bspline all knots equal": lambda: BSpline(np.zeros(10), CPS),
    "eval nan": lambda: _SPL(np.nan),
    "eval outside": lambda: _SPL([1.0, 3.5]),
    "eval -inf": lambda: _SPL(-np.inf),
    "eval nu -1": lambda: _SPL(1.0, -1),
    "eval nu float": lambda: _SPL(1.0, 0.5),
    "eval string": lambda: _SPL("t"),
}


def test_no_bad_input_panics():
    assert len(BAD_CALLS) >= 40
    problems = []
    for name, call in BAD_CALLS.items():
        try:
            call()
        except BaseException as e:  # noqa: BLE001 - PanicException derives from BaseException
            if type(e).__name__ == "PanicException":
                problems.append(f"{name}: PANIC {e}")
            elif not isinstance(e, KnotshiftError):
                problems.append(f"{name}: {type(e).__name__} (not a KnotshiftError): {e}")
            elif type(e) not in SUBCLASSES:
                problems.append(f"{name}: bare {type(e).__name__}, not a subclass: {e}")
            elif not str(e):
                problems.append(f"{name}: empty message")
        else:
            problems.append(f"{name}: no exception")
    assert not problems, "\n".join(problems)


# Bad inputs that once escaped as something other than a KnotshiftError: integers too large
# for the core's usize (OverflowError), complex arrays (silently cast to real), an ambiguous
# remove_knots (numpy's ValueError).
ESCAPES = {
    "max_sweeps 2**70": lambda: knotshift.plan(P, 1, 1, max_sweeps=2**70),
    "nu 2**70": lambda: _SPL(1.0, nu=2**70),
    "degree 2**70": lambda: BSpline(KNOTS, CPS, degree=2**70),
    "complex points": lambda: knotshift.plan(P + 1j, 1, 1),
    "complex control points": lambda: BSpline(KNOTS, CPS + 1j),
    "remove_knots array": lambda: knotshift.plan(P, 1, 1, remove_knots=np.array([True, False])),
}


@pytest.mark.parametrize("name", list(ESCAPES))
def test_bad_input_never_escapes_as_another_exception(name):
    try:
        ESCAPES[name]()
    except KnotshiftError as e:
        assert type(e) in SUBCLASSES, f"{name}: bare {type(e).__name__}"
    except BaseException as e:  # noqa: BLE001
        pytest.fail(f"{name}: raised {type(e).__name__} (not a KnotshiftError): {e}")
    else:
        pytest.fail(f"{name}: accepted silently (no exception)")


# --------------------------------------------------------------------------------------------
# The GIL is released while planning
# --------------------------------------------------------------------------------------------


def _count_until(stop) -> tuple[int, float]:
    """Spin a pure-Python loop until ``stop()``; return (iterations, seconds)."""
    n = 0
    t0 = time.perf_counter()
    while True:
        for _ in range(256):
            n += 1
        if stop():
            break
    return n, time.perf_counter() - t0


def test_plan_releases_the_gil():
    points = ex.cam_like(40_000)
    vmax, amax = ex.DEFAULT_BOUNDS["cam_like"]
    knotshift.plan(points[:2000], vmax, amax)  # warm up

    # Baseline: the loop's rate with nothing else running.
    end = time.perf_counter() + 0.3
    n_alone, s_alone = _count_until(lambda: time.perf_counter() >= end)
    rate_alone = n_alone / s_alone

    # Plan in a thread (repeatedly, so that it runs for a measurable time whatever the speed of
    # the planner) while the main thread spins.
    done = threading.Event()
    started = threading.Event()
    planning = []
    errors = []

    def work():
        try:
            started.set()
            t0 = time.perf_counter()
            while True:
                c0 = time.perf_counter()
                knotshift.plan(points, vmax, amax)
                planning.append(time.perf_counter() - c0)
                if time.perf_counter() - t0 > 1.0 or len(planning) >= 50:
                    break
        except BaseException as e:  # noqa: BLE001
            errors.append(e)
        finally:
            done.set()

    thread = threading.Thread(target=work, daemon=True)
    thread.start()
    started.wait()
    n_during, s_during = _count_until(done.is_set)
    thread.join(30)
    assert not errors, errors
    rate_during = n_during / s_during
    in_core = sum(planning)
    assert in_core > 0.3, f"planning took only {in_core:.3f} s: too short to measure"
    # With the GIL held during the core's work the main thread would be stalled for nearly all
    # of it (ratio near 0); released, it runs at close to its own speed on a second core. 0.2
    # leaves room for a noisy, shared two-core machine.
    ratio = rate_during / rate_alone
    print(f"GIL test: ratio {ratio:.2f}, {len(planning)} plans, {in_core:.2f} s")
    assert ratio > 0.2, (
        f"main thread ran at {ratio:.2f} of its solo speed while plan ran "
        f"({len(planning)} plans, {in_core:.2f} s): is the GIL held during plan?"
    )


def test_strings_are_refused_as_numbers_and_plan_many_needs_an_iterable():
    # The stress run: NumPy parsed vmax="1" as 1.0, and plan_many(5, ...) escaped as TypeError.
    check(
        ShapeError,
        knotshift.plan,
        P,
        "1",
        2.0,
        match=r"vmax = '1': strings and bytes are not numbers",
    )
    check(
        ShapeError,
        knotshift.plan,
        P,
        1.0,
        b"2",
        match=r"amax = b'2': strings and bytes are not numbers",
    )
    check(ShapeError, knotshift.plan, P, ["1", "2"], 2.0, match=r"vmax \(dtype <U1\): strings")
    check(
        ShapeError,
        knotshift.plan,
        P.astype(str),
        1.0,
        2.0,
        match=r"points \(dtype <U\d+\): strings",
    )
    check(ShapeError, knotshift.plan, P, 1.0, 2.0, jmax="3", match=r"jmax = '3': strings")
    for bad in (5, None, "paths"):
        check(
            ShapeError,
            knotshift.plan_many,
            bad,
            1.0,
            2.0,
            match=r"^paths = .*: must be an iterable",
        )
    assert isinstance(knotshift.plan_many([P], 1.0, 2.0)[0], knotshift.Trajectory)
