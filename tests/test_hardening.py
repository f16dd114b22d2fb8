"""Nasty inputs (issue 7): near-duplicate points, collinear runs, sharp reversals, tiny and huge
scales, bounds differing by 1e6 between axes, very small eta, 1 to 7 dimensions. For each: a
motion within its bounds by dense evaluation, at rest at both ends, verified, or a typed error;
never a hang (every loop has a cap), never a panic, never NaN."""

from __future__ import annotations

import os
import threading
import time

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import knotshift

from checks import check_trajectory

EXAMPLES = int(os.environ.get("KNOTSHIFT_HYPOTHESIS_EXAMPLES", "60"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))


@st.composite
def nasty_paths(draw):
    d = draw(st.integers(1, 7))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    m = draw(st.integers(2, 60))
    kind = draw(st.sampled_from(["walk", "near_duplicates", "collinear", "reversal", "mixed"]))
    pts = np.cumsum(rng.normal(size=(m, d)), axis=0)
    if kind in ("near_duplicates", "mixed"):
        # Points 1e-12 apart (relative to the path's size), not exactly equal.
        for k in rng.choice(m, size=max(1, m // 4)):
            if k + 1 < m:
                pts[k + 1] = pts[k] + 1e-12 * rng.normal(size=d)
    if kind in ("collinear", "mixed"):
        a, b = rng.integers(0, m, size=2)
        lo, hi = min(a, b), max(a, b)
        if hi > lo + 1:
            direction = rng.normal(size=d)
            pts[lo : hi + 1] = pts[lo] + np.outer(np.linspace(0, 1, hi - lo + 1), direction)
    if kind in ("reversal", "mixed") and m >= 3:
        k = int(rng.integers(1, m - 1))
        pts[k + 1] = pts[k - 1]  # a point and straight back
    scale = draw(st.sampled_from([1e-6, 1e-3, 1.0, 1e3, 1e6]))
    pts = pts * scale
    spread = draw(st.sampled_from([1.0, 1e3, 1e6]))  # bounds differing by up to 1e6 between axes
    axis_factor = np.exp(rng.uniform(0, np.log(spread), size=d))
    vmax = scale * rng.uniform(0.5, 2.0) * axis_factor
    amax = scale * rng.uniform(1.0, 10.0) * axis_factor
    eta = draw(st.sampled_from([1e-6, 1e-4, 5e-3]))
    return pts, vmax, amax, eta, kind


@SETTINGS
@given(nasty_paths(), st.booleans())
def test_nasty_paths_plan_within_bounds_or_raise_typed_errors(problem, remove):
    pts, vmax, amax, eta, kind = problem
    label = f"{kind} d={pts.shape[1]} m={len(pts)} eta={eta} vmax={vmax} amax={amax}"
    try:
        traj = knotshift.plan(pts, vmax, amax, eta=eta, remove_knots=remove, max_sweeps=200)
    except knotshift.KnotshiftError as e:
        # The only refusals allowed for these inputs: no motion at all, or a motion too long for
        # its knot intervals in double precision.
        assert "identical" in str(e) or "double precision" in str(e), (str(e), label)
        return
    assert np.all(np.isfinite(traj.knots)) and np.all(np.isfinite(traj.control_points)), label
    assert traj.stats.sweeps <= 200
    check_trajectory(traj, pts, vmax, amax, label=label)


def test_two_threads_plan_different_paths_at_once():
    # The GIL is released: both threads' results equal the sequential ones.
    from knotshift import examples as ex

    paths = [ex.cam_like(20_000), ex.random_smooth(5_000, 6, 1)]
    bounds = [(100.0, 1000.0), (1.0, 2.0)]
    sequential = [knotshift.plan(p, *b) for p, b in zip(paths, bounds)]
    results = [None, None]

    def work(k):
        results[k] = knotshift.plan(paths[k], *bounds[k])

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert time.perf_counter() - t0 < 60
    for a, b in zip(results, sequential):
        assert a == b


def test_online_planner_refuses_concurrent_use_cleanly():
    # One OnlinePlanner is not shareable across threads: PyO3's borrow check turns concurrent
    # use into a RuntimeError instead of corrupting the plan (documented on the class).
    planner = knotshift.OnlinePlanner(1.0, 2.0, dim=2)
    errors = []
    pts = np.cumsum(np.random.default_rng(0).normal(size=(4000, 2)) * 0.05, axis=0)

    def feed(chunk):
        try:
            for row in chunk:
                planner.push(row)
        except RuntimeError as e:
            errors.append(e)

    threads = [threading.Thread(target=feed, args=(pts[k::2],)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for e in errors:
        assert "borrow" in str(e).lower()
    prov = planner.provisional()
    if prov is not None:
        assert prov.verify().ok


@SETTINGS
@given(
    nasty_paths(),
    st.sampled_from(["interior-point", "sweep"]),
    st.integers(1, 7),
)
def test_nasty_streams_stay_within_bounds_or_raise_typed_errors(problem, method, chunk):
    # The online planner on the same nasty inputs, pushed in chunks: every provisional plan and
    # the final motion within the bounds by dense evaluation, or a typed error.
    pts, vmax, amax, eta, kind = problem
    d = pts.shape[1]
    label = (
        f"online {method} chunk={chunk} {kind} d={d} m={len(pts)} eta={eta} vmax={vmax} amax={amax}"
    )
    on = knotshift.OnlinePlanner(vmax, amax, dim=d, eta=eta, method=method, max_sweeps=200)
    try:
        for i in range(0, len(pts), chunk):
            on.push(pts[i : i + chunk])
            prov = on.provisional()
            if prov is not None:
                assert np.all(np.isfinite(prov.knots)), label
                check_trajectory(prov, pts[: i + chunk], vmax, amax, label=f"{label} after {i}")
        on.finish()
    except knotshift.KnotshiftError as e:
        assert "identical" in str(e) or "double precision" in str(e) or "at least 2" in str(e), (
            str(e),
            label,
        )
        return
    check_trajectory(on.committed, pts, vmax, amax, label=label)


def test_every_returned_knot_difference_is_at_least_eta_exactly():
    # The stress run: with a small eta the absolute knots' rounding put differences up to
    # 2.5e-9 of eta below it (23 of these 80 plans before knot_after raised such a knot by an
    # ulp). Online, the committed knots keep the same rule.
    below = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        d, m = int(rng.integers(1, 7)), int(rng.integers(20, 200))
        pts = np.cumsum(rng.normal(size=(m, d)), axis=0) * 10 ** rng.uniform(-2, 0)
        eta = float(10 ** rng.uniform(-7, -4))
        v, a = 10 ** rng.uniform(0, 1), 10 ** rng.uniform(0, 1)
        norm = ("axis", "euclidean")[seed % 2]
        for method in ("sweep", "interior-point"):
            try:
                tr = knotshift.plan(pts, v, a, eta=eta, method=method, norm=norm)
            except knotshift.ParameterError as e:
                assert "too long for intervals" in str(e), e
                continue
            dt = np.diff(tr.knots)[3:-3]
            if dt.min() < eta:
                below.append((seed, method, eta, dt.min()))
            assert tr.knots[-1] == tr.stats.duration
        if seed % 4 == 0:
            on = knotshift.OnlinePlanner(v, a, dim=d, eta=eta, norm=norm)
            try:
                for row in pts:
                    on.push(row)
                on.finish()
            except knotshift.ParameterError as e:
                assert "too long for intervals" in str(e), e
                continue
            dt = np.diff(on.committed.knots)[3:-3]
            if dt.min() < eta:
                below.append((seed, "online", eta, dt.min()))
    assert not below, below
