"""Floor decimation: ``plan(..., decimate=True)`` (the default; removal.rs
``decimate_floor_runs``, plan.rs ``improve_jointly``).

Where the programmed points are so dense that the knot intervals sit at the floor ``eta``, the
motion is bounded by ``(M + 1) eta`` however the intervals are optimised; single knot removals
stop there. Decimation halves long runs of floor intervals and solves again. These tests hold:
the bounds by dense evaluation after decimation, the motion below the programmed points'
floor, never longer than without decimation, no effect where it does not apply, and parity
with the NumPy reference.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.interpolate import BSpline as ScipyBSpline

import knotshift
from knotshift import examples as ex
from knotshift import reference as ref

from checks import REL, check_trajectory, norm_of

ETA = 0.005

#: Paths whose plan without decimation sits at the floor (M + 1) eta.
DENSE = {
    "cam_like 3000": (ex.cam_like(3000), 100.0, 1000.0),
    "fast circle 300": (ex.circle(300), 10.0, 200.0),
    "random_smooth 8000 3-D": (ex.random_smooth(8000, 3, 1), 1.0, 2.0),
    "zigzag 3000": (ex.zigzag(3000), 1.0, 2.0),
}


def _kept_rows(traj) -> int:
    # Control points: the programmed points less removed and merged ones, the ends tripled.
    return len(traj.points) - len(traj.removed_points) - len(traj.merged_points) + 4


@pytest.mark.parametrize("name", sorted(DENSE))
def test_decimation_goes_below_the_floor_of_the_programmed_points(name):
    points, v, a = DENSE[name]
    with_ = knotshift.plan(points, v, a)
    without = knotshift.plan(points, v, a, decimate=False)
    floor = (len(points) + 1) * ETA
    check_trajectory(with_, points, v, a, label=f"{name}, decimated")
    assert without.duration >= 0.99 * floor, (name, without.duration, floor)
    assert with_.duration < 0.95 * floor, (name, with_.duration, floor)
    assert with_.stats.knots_removed > without.stats.knots_removed
    assert len(with_.control_points) == _kept_rows(with_)
    h = np.diff(with_.knots)[3:-3]
    assert np.min(h) >= ETA * (1 - 1e-9), (name, np.min(h))
    assert with_.verify(eta=ETA).ok


@pytest.mark.parametrize("name", ["triangle", "circle", "figure_eight", "zigzag", "random_smooth"])
def test_paths_without_long_floor_runs_plan_the_same(name):
    points = getattr(ex, name)()
    v, a = ex.DEFAULT_BOUNDS[name]
    with_ = knotshift.plan(points, v, a)
    without = knotshift.plan(points, v, a, decimate=False)
    assert np.array_equal(with_.knots, without.knots), name
    assert np.array_equal(with_.control_points, without.control_points), name


@pytest.mark.parametrize(
    "option",
    [{"tolerance": 0.05}, {"method": "sweep"}, {"remove_knots": False}],
    ids=["tolerance", "sweep", "no removal"],
)
def test_decimation_applies_only_to_the_interior_point_method_with_free_removal(option):
    points, v, a = DENSE["fast circle 300"]
    with_ = knotshift.plan(points, v, a, **option)
    without = knotshift.plan(points, v, a, decimate=False, **option)
    assert np.array_equal(with_.knots, without.knots)
    assert np.array_equal(with_.control_points, without.control_points)


def _dense_jerk_ratio(traj, jmax, norm) -> float:
    knots = traj.knots
    spl = ScipyBSpline(knots, traj.control_points, 3).derivative(3)
    a, b = knots[3:-4], knots[4:-3]
    t = np.concatenate([a + f * (b - a) for f in (0.25, 0.5, 0.75)])
    return float(np.max(norm_of(spl(t), norm) / jmax))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    m=st.integers(150, 900),
    d=st.integers(1, 4),
    seed=st.integers(0, 10_000),
    speed=st.floats(2.0, 30.0),
    curvature=st.floats(0.5, 20.0),
    norm=st.sampled_from(["axis", "euclidean"]),
    jerk=st.booleans(),
    exact=st.booleans(),
)
def test_random_dense_paths_decimate_feasibly_and_never_longer(
    m, d, seed, speed, curvature, norm, jerk, exact
):
    points = ex.random_smooth(m, d, seed)
    v, a = speed, speed * speed * curvature
    jmax = a * a / v if jerk else None
    label = f"random_smooth({m}, {d}, {seed}), v {v}, a {a}, {norm}, jmax {jmax}, exact {exact}"
    kw = {"norm": norm, "jmax": jmax, "exact_velocity": exact}
    with_ = knotshift.plan(points, v, a, **kw)
    without = knotshift.plan(points, v, a, decimate=False, **kw)
    check_trajectory(with_, points, v, a, norm, label=label)
    if jmax is not None:
        assert _dense_jerk_ratio(with_, jmax, norm) <= 1 + REL, label
    assert with_.duration <= without.duration * (1 + 1e-12), (
        label,
        with_.duration,
        without.duration,
    )
    assert with_.verify(eta=ETA).ok, label


@pytest.mark.parametrize(
    "kw",
    [{}, {"jmax": 2e4}, {"exact_velocity": True}, {"norm": "euclidean"}],
    ids=["plain", "jerk", "exact velocity", "euclidean"],
)
@pytest.mark.parametrize("m", [200, 300])
def test_decimation_matches_the_reference(m, kw):
    points, v, a = ex.circle(m), 10.0, 200.0
    core = knotshift.plan(points, v, a, **kw)
    spec = ref.plan(points, v, a, **kw)
    assert core.stats.knots_removed > 50 and spec.stats["knots_removed"] > 50
    assert core.duration == pytest.approx(spec.duration, rel=1e-7, abs=0)
    assert list(core.removed_points) == list(spec.removed_points)
    assert core.stats.newton_steps == spec.stats["newton_steps"]
    assert np.max(np.abs(core.knots - spec.knots)) <= 1e-3 * core.duration
    # The reference without decimation is the reference's own baseline (and longer).
    plain = ref.plan(points, v, a, decimate=False, **kw)
    assert spec.duration < 0.8 * plain.duration


def test_plan_many_passes_the_option():
    points, v, a = DENSE["fast circle 300"]
    for flag in (True, False):
        (batch,) = knotshift.plan_many([points], v, a, decimate=flag)
        single = knotshift.plan(points, v, a, decimate=flag)
        assert np.array_equal(batch.knots, single.knots), flag


def test_a_bad_flag_is_a_parameter_error():
    points, v, a = DENSE["fast circle 300"]
    with pytest.raises(knotshift.ParameterError, match=r"decimate = array.*True or False"):
        knotshift.plan(points, v, a, decimate=np.array([True, False]))
    with pytest.raises(knotshift.ParameterError, match=r"decimate = array.*True or False"):
        knotshift.plan_many([points], v, a, decimate=np.array([True, False]))


@pytest.mark.parametrize(
    "kw",
    [{}, {"jmax": 1e5}, {"norm": "euclidean"}],
    ids=["plain", "jerk", "euclidean"],
)
@pytest.mark.parametrize("m, v, a", [(200, 40.0, 800.0), (300, 30.0, 600.0)])
def test_strided_decimation_matches_the_reference(m, v, a, kw, monkeypatch):
    # Fast circles: at the floor the bounds leave a speed-up of 4-6, so runs are thinned by
    # that stride (not halved); core and reference take the same strides and remove the same
    # points.
    strides = []
    spec_stride = ref.run_stride

    def recorded(*args):
        s = spec_stride(*args)
        strides.append(s)
        return s

    monkeypatch.setattr(ref, "run_stride", recorded)
    points = ex.circle(m)
    core = knotshift.plan(points, v, a, **kw)
    spec = ref.plan(points, v, a, **kw)
    assert max(strides) > 2, strides
    assert core.duration == pytest.approx(spec.duration, rel=1e-7, abs=0)
    assert list(core.removed_points) == list(spec.removed_points)
    assert core.stats.newton_steps == spec.stats["newton_steps"]
    check_trajectory(core, points, v, a, kw.get("norm", "axis"), label=f"{m} {kw}")
