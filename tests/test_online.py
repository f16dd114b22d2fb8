"""The online look-ahead planner: its invariants, each a test (issue 3)."""

from __future__ import annotations

import os
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import knotshift
from knotshift import examples as ex

from checks import check_trajectory, streamed_end

#: Hypothesis examples per property test (more for a long local run, as in test_properties.py).
EXAMPLES = int(os.environ.get("KNOTSHIFT_HYPOTHESIS_EXAMPLES", "40"))


def stream(planner, points, chunks, advances=None):
    """Push ``points`` in the given chunk sizes, optionally advancing the clock; returns the
    committed segments and, after each push, (provisional, segments so far)."""
    segs, history = [], []
    i = 0
    for k, size in enumerate(chunks):
        segs += planner.push(points[i : i + size])
        i += size
        if advances is not None and advances[k] is not None:
            segs += planner.advance(advances[k])
        history.append((planner.provisional(), list(segs)))
    assert i == len(points)
    return segs, history


def segment_matches(seg, traj, n=25):
    t = np.linspace(seg.t_start, seg.t_end, n)
    scale = max(1.0, float(np.max(np.abs(traj.control_points))))
    for nu in range(3):
        assert np.max(np.abs(seg(t, nu) - traj(t, nu))) <= 1e-9 * scale * (1 + 10 * nu)


CASES = {
    "triangle": (ex.triangle(30), 0.5, 2.0),
    "circle": (ex.circle(60), 1.0, 2.0),
    "random-6d": (ex.random_smooth(80, 6, 3), 1.0, 2.0),
}


METHODS = ["interior-point", "sweep"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", sorted(CASES))
def test_all_at_once_equals_offline_plan(name, method):
    points, v, a = CASES[name]
    off = knotshift.plan(points, v, a, method=method)
    on = knotshift.OnlinePlanner(v, a, dim=points.shape[1], method=method)
    segs = on.push(points) + on.finish()
    c = on.committed
    assert c.duration == pytest.approx(off.duration, rel=1e-9)
    assert np.max(np.abs(c.knots - off.knots)) <= 1e-9 * off.duration
    assert np.array_equal(c.control_points, off.control_points)
    for s in segs:
        segment_matches(s, off)


@pytest.mark.parametrize("chunk", [1, 10])
def test_a_sweep_stream_that_commits_nothing_finishes_as_plan(chunk):
    # Found by a stress run: in sweep mode each push sweeps on from the last fixpoint, and the
    # sweeps are local: this 300-point 1-axis cosine (its motion within the horizon, so nothing
    # is committed before finish) streamed 2.30 times as long as plan(method="sweep"). With
    # nothing committed, finish now plans every point received offline in sweep mode too and
    # keeps the shorter.
    pts = np.cos(np.linspace(0.0, 2.0 * np.pi * 1.514, 300))[:, None]
    v, a = 91.7519224816878, 53.41844955560814
    off = knotshift.plan(pts, v, a, method="sweep", remove_knots=False)
    on = knotshift.OnlinePlanner(v, a, dim=1, method="sweep", remove_knots=False)
    segs = []
    for i in range(0, len(pts), chunk):
        segs += on.push(pts[i : i + chunk])
    segs += on.finish()
    assert len(segs) == 1
    c = on.committed
    check_trajectory(c, pts, v, a, label=f"chunks of {chunk}")
    assert c.duration == pytest.approx(off.duration, rel=1e-9)
    assert np.array_equal(c.control_points, off.control_points)


@pytest.mark.parametrize("seed", [38, 39])
def test_a_stream_continued_by_sweeps_that_commits_nothing_ends_no_longer_than_plan(seed):
    # Random points in a box (bench_online_hard.py's box suite): offline removal takes most of
    # them out; online the pushes reach the floor and continue by sweeps, and nothing is
    # committed before finish, which kept the streamed window: 5.7 and 3.4 times plan's
    # duration. finish now also plans every point offline, by the method asked for, and keeps
    # the shorter.
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(20, 400)), int(rng.integers(2, 7))
    scale = 10 ** rng.uniform(-1, 1)
    pts = rng.uniform(-1, 1, (n, d)) * scale
    v, a = 10 ** rng.uniform(-0.5, 0.5), 10 ** rng.uniform(-0.5, 1)
    off = knotshift.plan(pts, v, a)
    on = knotshift.OnlinePlanner(v, a, dim=d)
    segs = []
    for p in pts:
        segs += on.push(p)
    segs += on.finish()
    assert on.stats["at_floor"] and len(segs) == 1
    check_trajectory(on.committed, pts, v, a, label=f"box seed {seed}")
    assert on.committed.duration <= off.duration * (1 + 1e-9)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("chunking", ["one", "random", "halves"])
def test_invariants_under_chunking(name, chunking, method):
    points, v, a = CASES[name]
    m = len(points)
    rng = np.random.default_rng(7)
    if chunking == "one":
        chunks = [1] * m
    elif chunking == "halves":
        chunks = [m // 2, m - m // 2]
    else:
        chunks = []
        while sum(chunks) < m:
            chunks.append(int(min(rng.integers(1, 9), m - sum(chunks))))
    on = knotshift.OnlinePlanner(v, a, dim=points.shape[1], method=method)
    segs, history = stream(on, points, chunks)
    # Invariant 2: after every push, committed + provisional is one C2 rest-to-rest motion
    # within the bounds, through the points received so far.
    received = np.cumsum(chunks)
    for (prov, _), upto in zip(history, received):
        if prov is None:
            continue
        check_trajectory(prov, points[:upto], v, a, label=f"{name} after {upto} points")
    segs += on.finish()
    final = on.committed
    # Invariant 3: the committed segments join into one trajectory with the offline checks.
    check_trajectory(final, points, v, a, label=f"{name} final")
    assert segs[0].t_start == 0.0 and segs[-1].t_end == final.duration
    for s0, s1 in zip(segs, segs[1:]):
        assert s0.t_end == s1.t_start
        for nu in range(3):  # position, velocity, acceleration continuous at every joint
            left, right = s0(s0.t_end, nu), s1(s1.t_start, nu)
            assert np.allclose(left, right, rtol=0, atol=1e-9 * (1 + 10 * nu)), (nu, s0, s1)
    # Invariant 1: committed segments never change afterwards.
    for _, segs_then in history:
        for s in segs_then:
            segment_matches(s, final)


@pytest.mark.parametrize("method", METHODS)
def test_starvation_stops_at_the_last_point_and_resumes_from_rest(method):
    points, v, a = CASES["circle"]
    on = knotshift.OnlinePlanner(v, a, dim=2, method=method)
    on.push(points[:30])
    end = on.end_time
    on.advance(end + 1.0)  # the clock ran past the plan: commit the stopping tail
    assert on.committed_until == pytest.approx(end)
    stopped = on.committed
    assert np.allclose(stopped(end, 1), 0.0, atol=1e-12)
    assert np.allclose(stopped(end), points[29], atol=1e-12)
    on.push(points[30:])
    on.finish()
    final = on.committed
    check_trajectory(final, points, v, a)
    assert np.allclose(final(end, 1), 0.0, atol=1e-12)  # at rest at the starved point
    assert on.stats["stop_and_go"] >= 1


def test_sampler_matches_the_committed_motion():
    points, v, a = CASES["random-6d"]
    on = knotshift.OnlinePlanner(v, a, dim=6)
    for row in points:
        on.push(row)
    on.finish()
    c = on.committed
    for t in np.linspace(0, c.duration, 97):
        pos, vel, acc = on.sample(t)
        assert np.allclose(pos, c(t), atol=1e-9)
        assert np.allclose(vel, c(t, 1), atol=1e-9)
        assert np.allclose(acc, c(t, 2), atol=1e-8)
    with pytest.raises(knotshift.DomainError, match="outside the committed motion"):
        on.sample(c.duration + 1.0)


def test_bounded_memory_without_history():
    on = knotshift.OnlinePlanner(100.0, 1000.0, dim=2, keep_history=False)
    pts = ex.cam_like(3000)
    n_segments = 0
    for row in pts:
        n_segments += len(on.push(row))
    n_segments += len(on.finish())
    assert n_segments > 10
    with pytest.raises(knotshift.ParameterError, match="keep_history"):
        _ = on.committed


def test_errors():
    with pytest.raises(knotshift.BoundError, match=r"vmax\[0\]"):
        knotshift.OnlinePlanner(0.0, 1.0, dim=2)
    with pytest.raises(knotshift.ParameterError, match="horizon"):
        knotshift.OnlinePlanner(1.0, 1.0, dim=2, horizon=-1.0)
    with pytest.raises(knotshift.ParameterError, match="method = 'newton'.*'sweep'"):
        knotshift.OnlinePlanner(1.0, 1.0, dim=2, method="newton")
    on = knotshift.OnlinePlanner(1.0, 1.0, dim=2)
    with pytest.raises(knotshift.ShapeError, match=r"shape \(2,\)"):
        on.push([1.0, 2.0, 3.0])
    with pytest.raises(knotshift.NonFiniteError, match="NaN"):
        on.push([[0.0, np.nan]])
    on.push([0.0, 0.0])
    with pytest.raises(knotshift.ShapeError, match="at least 2"):
        on.finish()
    on.push([1.0, 0.0])
    on.finish()
    with pytest.raises(knotshift.ParameterError, match=r"^push = \(after finish\).*finished"):
        on.push([2.0, 0.0])
    with pytest.raises(knotshift.ParameterError, match=r"^finish = \(after finish\).*finished"):
        on.finish()


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 10_000),
    m=st.integers(2, 40),
    d=st.integers(1, 4),
    horizon=st.sampled_from([None, 0.05, 0.3, 2.0]),
    method=st.sampled_from(METHODS),
    data=st.data(),
)
def test_random_streams_chunkings_and_clocks(seed, m, d, horizon, method, data):
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(size=(m, d)) * 0.2, axis=0)
    v, a = rng.uniform(0.5, 2.0, d), rng.uniform(1.0, 5.0, d)
    on = knotshift.OnlinePlanner(v, a, dim=d, horizon=horizon, method=method)
    chunks = []
    while sum(chunks) < m:
        chunks.append(data.draw(st.integers(1, m - sum(chunks))))
    # A clock that sometimes runs ahead of the plan (starvation), sometimes not at all.
    advances = [data.draw(st.one_of(st.none(), st.floats(0.0, 3.0))) for _ in chunks]
    clock = 0.0
    segs, history = [], []
    i = 0
    for size, adv in zip(chunks, advances):
        segs += on.push(points[i : i + size])
        i += size
        if adv is not None:
            clock += adv
            segs += on.advance(clock)
        history.append(list(segs))
        prov = on.provisional()
        if prov is not None:
            check_trajectory(prov, points[:i], v, a, label=f"seed {seed} {method} after {i}")
    if np.all(points == points[0]):
        return
    segs += on.finish()
    final = on.committed
    check_trajectory(final, points, v, a, label=f"seed {seed} {method} final")
    for segs_then in history:
        for s in segs_then:
            segment_matches(s, final)


def _online_over_offline(points, v, a, method="interior-point"):
    off = knotshift.plan(points, v, a, method=method)
    on = knotshift.OnlinePlanner(v, a, dim=points.shape[1], method=method)
    for row in points:
        on.push(row)
    on.finish()
    check_trajectory(on.committed, points, v, a, label="online, one point per push")
    return on.committed.duration / off.duration


@pytest.mark.parametrize("name", ["triangle", "circle", "figure_eight", "random_smooth", "zigzag"])
def test_interior_point_stream_is_within_two_percent_of_offline(name):
    # Issue 3's quality target at the default horizon, one point per push.
    points = getattr(ex, name)()
    v, a = ex.DEFAULT_BOUNDS[name]
    ratio = _online_over_offline(points, v, a)
    assert ratio <= 1.02, f"{name}: online / offline = {ratio:.4f}"


@pytest.mark.parametrize("seed", range(12))
def test_interior_point_random_streams_are_within_two_percent(seed):
    rng = np.random.default_rng(1000 + seed)
    m, d = int(rng.integers(40, 300)), int(rng.integers(2, 7))
    points = ex.random_smooth(m, d, 5000 + seed)
    ratio = _online_over_offline(points, 1.0, 2.0)
    assert ratio <= 1.02, f"random_smooth({m}, {d}, {5000 + seed}): online / offline = {ratio:.4f}"


@pytest.mark.parametrize("seed", range(3))
@pytest.mark.parametrize("horizon", [None, 0.5])
def test_a_sparse_jagged_stream_continues_in_sweep_mode_without_stopping(seed, horizon):
    # Random points in a 3 x 3 box at vmax 1: each knot interval can be longer than the
    # horizon, and committing `horizon` before the plan's end used to take the pieces a
    # continuation needs, so the sweep-mode stream stopped at almost every point (195 stops of
    # 300, twice the offline duration). The last 16 intervals now stay free in both modes.
    rng = np.random.default_rng(40 + seed)
    points = rng.uniform(0.0, 3.0, size=(120, 2))
    off = knotshift.plan(points, 1.0, 2.0, method="sweep", remove_knots=False)
    on = knotshift.OnlinePlanner(
        1.0, 2.0, dim=2, method="sweep", remove_knots=False, horizon=horizon
    )
    for row in points:
        on.push(row)
    on.finish()
    check_trajectory(on.committed, points, 1.0, 2.0, label=f"sparse jagged seed {seed}")
    assert on.stats["stop_and_go"] == 0, on.stats
    ratio = on.committed.duration / off.duration
    assert ratio <= 1.02, f"seed {seed}, horizon {horizon}: online / offline sweep = {ratio:.4f}"


@pytest.mark.parametrize("method", METHODS)
def test_a_tiny_segment_after_a_stop_keeps_every_interval_at_least_eta(method):
    # Found by the nasty-stream property test: a point 2e-18 from the last one, pushed where the
    # plan had to stop (stop-and-go), got intervals far below eta, whose absolute knots then
    # rounded the acceleration 2e-9 over its bound.
    pts = np.array(
        [1.2573022109339328e-07, 1.2573022109317448e-07, 6.340480082453734e-07,
         7.389481253984131e-07, 2.0327875223730219e-07, 5.648738071467869e-07,
         1.8688738522769241e-06, 2.815954815406166e-06, 2.8159548154038406e-06,
         8.467981085531211e-07, 2.235236460157689e-07]
    ).reshape(-1, 1)  # fmt: skip
    v, a, eta = 7.634834309038385e-07, 8.768610301148978e-06, 1e-4
    on = knotshift.OnlinePlanner(v, a, dim=1, eta=eta, method=method)
    for i in range(len(pts)):
        on.push(pts[i])
        prov = on.provisional()
        if prov is None:
            continue
        h = np.diff(prov.knots)[3:-3]
        assert np.min(h) >= eta * (1 - 1e-9), (method, i, np.min(h))
        check_trajectory(prov, pts[: i + 1], v, a, label=f"{method} after {i}")


def test_a_dense_stream_at_the_floor_continues_by_sweeps_as_offline_without_decimation():
    # 100,000 CAM points: every interval at eta, where only knot removal shortens the motion;
    # the barrier cannot remove knots, so without floor decimation (as plan skips its barrier
    # there) the online planner continues by sweeps from the first commit on; against plan
    # without decimation. (With it, the pushes thin the stream: tests/test_online_thinning.py.)
    points = ex.cam_like(100_000)
    v, a = ex.DEFAULT_BOUNDS["cam_like"]
    off = knotshift.plan(points, v, a, decimate=False)
    on = knotshift.OnlinePlanner(v, a, dim=2, keep_history=False, decimate=False)
    end = streamed_end(on, points)
    assert on.stats["at_floor"] and on.stats["knots_removed"] > 10_000
    assert end / off.duration <= 1.02, end / off.duration


def test_a_stream_that_reaches_the_floor_later_switches_to_sweeps_there_without_decimation():
    # The first points of this CAM stream are not at the floor (the first commit keeps the
    # barrier); later ones are, where knot removal shortens the motion. Without floor
    # decimation the commit batches check for that (FLOOR_CHECK_BATCHES) and continue by
    # sweeps: without the check the 40,000-point stream ended 12% above the offline plan, with
    # it 1.4% below; against plan without decimation. (With it, the pushes thin the stream
    # instead: tests/test_online_thinning.py.)
    points = ex.cam_like(40_000)[:3000]
    v, a = ex.DEFAULT_BOUNDS["cam_like"]
    off = knotshift.plan(points, v, a, decimate=False)
    on = knotshift.OnlinePlanner(v, a, dim=2, decimate=False)
    segments_before_switch = None
    for row in points:
        on.push(row)
        if segments_before_switch is None and on.stats["at_floor"]:
            segments_before_switch = on.stats["segments"]
    segs = on.finish()
    assert segments_before_switch is not None and segments_before_switch > 0, (
        "the switch must come after the first commit",
        segments_before_switch,
    )
    assert on.stats["knots_removed"] > 500, on.stats
    final = on.committed
    check_trajectory(final, points, v, a, label="cam stream switched to sweeps")
    assert final.duration / off.duration <= 1.02, final.duration / off.duration
    assert segs[-1].t_end == final.duration


@pytest.mark.parametrize("offset", [0.0, 1e3, 1e6])
def test_segments_evaluate_as_accurately_far_from_the_origin(offset):
    # Found by a randomised campaign: Segment(t, nu) went through the clamped form, whose knot
    # insertion rounds control points to an ulp of the coordinates; far from the origin that
    # was an acceleration error of 0.067 amax (1e3) and 82 amax (1e6) over 1e-4 s pieces. It
    # evaluates the window form now, with differenced control points.
    s = np.linspace(0.0, 2.0 * np.pi, 200)
    points = offset + 1e-3 * np.c_[np.cos(s), np.sin(s)]
    v = a = 1e-3
    on = knotshift.OnlinePlanner(v, a, dim=2, eta=1e-4, method="sweep")
    segs = [g for row in points for g in on.push(row)] + on.finish()
    worst = [0.0, 0.0, 0.0]
    for g in segs:
        t = np.linspace(g.t_start, g.t_end, 9)
        ref = [np.array([on.sample(x)[nu] for x in t]) for nu in range(3)]
        for nu, scale in enumerate((1.0, v, a)):
            got = g(t, nu)
            assert got.shape == (len(t), 2)
            worst[nu] = max(worst[nu], float(np.max(np.abs(got - ref[nu]))) / scale)
        assert np.allclose(g(g.t_start, 1), ref[1][0], rtol=0, atol=1e-9 * v)  # scalar t: (d,)
    ulp = np.spacing(max(offset, 1e-3))
    assert worst[0] <= 8 * ulp, worst
    assert worst[1] <= 1e-9 and worst[2] <= 1e-9, worst


def test_single_points_of_any_layout_and_type_give_the_same_motion():
    """One point per push by the fast path (a float64 ``(d,)`` array, strided or not) and by
    the general one (lists, float32, ``(1, d)``) commit the same segments."""
    points = ex.figure_eight(80).astype(np.float32).astype(np.float64)  # float32-exact
    wide = np.zeros((len(points), 4))
    wide[:, ::2] = points  # rows of a strided view: not contiguous
    inputs = {
        "contiguous": list(points),
        "strided": list(wide[:, ::2]),
        "list": [row.tolist() for row in points],
        "float32": [row.astype(np.float32) for row in points],
        "(1, d)": [row[None, :] for row in points],
    }
    results = {}
    for label, rows in inputs.items():
        planner = knotshift.OnlinePlanner(1.0, 2.0, dim=2)
        segs = [s for row in rows for s in planner.push(row)] + planner.finish()
        results[label] = (
            [(s.first_piece, s.t_start, s.t_end) for s in segs],
            np.concatenate([s.control_points for s in segs]),
        )
        assert not wide[:, ::2].flags.c_contiguous
    base = results["contiguous"]
    for label, (spans, cps) in results.items():
        assert spans == base[0], label
        np.testing.assert_array_equal(cps, base[1], err_msg=label)


def test_interior_point_pushes_commit_in_batches_of_eight_pieces():
    """A push commits only once 8 pieces are due (the last ones stay free longer); `advance`
    and `finish` still commit whatever is needed."""
    points = ex.random_smooth(300, 3, 4)
    planner = knotshift.OnlinePlanner(1.0, 2.0, dim=3)
    pushed = [s for row in points for s in planner.push(row)]
    assert pushed and all(s.pieces >= 8 for s in pushed)
    clock = planner.committed_until + 0.05
    advanced = planner.advance(clock)
    assert advanced and min(s.pieces for s in advanced) < 8
    assert planner.committed_until >= clock
    tail = planner.finish()
    check_trajectory(planner.committed, points, 1.0, 2.0, label="batches")
    assert tail[-1].t_end == planner.committed.duration


def jagged_walk(seed):
    """A random walk with random per-axis bounds and eta (the randomised campaign's kind)."""
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(100, 700)), int(rng.integers(1, 6))
    step = 10 ** rng.uniform(-3, 0)
    pts = np.cumsum(rng.uniform(-step, step, (n, d)), axis=0)
    v, a = 10 ** rng.uniform(-1, 1, d), 10 ** rng.uniform(-1, 1.5, d)
    return pts, v, a, 10 ** rng.uniform(-4, np.log10(5e-3))


@pytest.mark.parametrize("seed", [3, 8, 15, 16])
def test_a_jagged_walk_with_knot_removal_continues_by_sweeps(seed):
    # Offline, the paper's knot removal takes out many of a jagged walk's points; online, the
    # interior-point mode kept them all and ended 1.23-1.53 x the offline duration on these
    # streams. A sweep-mode copy (before the first commit, then replays of 64 pushes) shows
    # where the sweep mode's continuations remove knots, and the planner switches to it.
    pts, v, a, eta = jagged_walk(seed)
    off = knotshift.plan(pts, v, a, eta=eta)
    on = knotshift.OnlinePlanner(v, a, dim=pts.shape[1], eta=eta)
    segs = []
    for row in pts:
        segs += on.push(row)
    segs += on.finish()
    assert on.stats["switched_to_sweeps"], on.stats
    check_trajectory(on.committed, pts, v, a, label=f"jagged walk {seed}")
    for seg in segs:
        segment_matches(seg, on.committed)
    ratio = on.committed.duration / off.duration
    assert ratio <= 1.02, f"seed {seed}: online / offline {ratio:.4f}, {on.stats}"


def test_a_smooth_dense_stream_with_knot_removal_stays_in_interior_point_mode():
    # The sweep-mode trials run on every stream with knot removal; on smooth points the sweep
    # mode is slower, and its replays must give up without switching.
    pts = ex.random_smooth(1500, 6, 0)
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=6)
    for row in pts:
        on.push(row)
    on.finish()
    assert not on.stats["switched_to_sweeps"] and not on.stats["at_floor"], on.stats
    ratio = on.committed.duration / knotshift.plan(pts, 1.0, 2.0).duration
    assert ratio <= 1.02, ratio


@settings(
    max_examples=EXAMPLES // 2,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 10_000),
    m=st.integers(90, 260),
    d=st.integers(1, 3),
    tolerance=st.sampled_from([None, None, 0.05]),
    data=st.data(),
)
def test_long_jagged_streams_through_the_sweep_mode_trials(seed, m, d, tolerance, data):
    # Streams long enough for the sweep-mode copy before the first commit and the replays
    # after it (64 pushes each) to run and, on jagged points, to switch: invariants 1-3 with
    # small chunks and a clock that sometimes starves the plan.
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.uniform(-0.1, 0.1, size=(m, d)), axis=0)
    v, a = rng.uniform(0.3, 2.0, d), rng.uniform(0.5, 5.0, d)
    eta = float(10 ** rng.uniform(-4, -2.5))
    on = knotshift.OnlinePlanner(v, a, dim=d, eta=eta, tolerance=tolerance)
    segs, history = [], []
    i, clock, k = 0, 0.0, 0
    while i < m:
        size = data.draw(st.integers(1, 3))
        segs += on.push(points[i : i + size])
        i = min(m, i + size)
        if data.draw(st.integers(0, 9)) == 0:
            clock = max(clock, on.committed.duration if on.committed is not None else 0.0)
            clock += data.draw(st.floats(0.0, 0.5))
            segs += on.advance(clock)
        history.append(list(segs))
        k += 1
        if k % 20 == 0 and on.provisional() is not None:
            check_trajectory(on.provisional(), points[:i], v, a, label=f"seed {seed} after {i}")
    segs += on.finish()
    final = on.committed
    check_trajectory(final, points, v, a, label=f"seed {seed} final {on.stats}")
    for segs_then in history[::10] + [history[-1]]:
        for s in segs_then:
            segment_matches(s, final)


# --------------------------------------------------------------------------------------------
# Found by a randomised stress run of the online planner (each a minimised stream)
# --------------------------------------------------------------------------------------------


def polyline_distance(x, poly):
    """Distance of each row of ``x`` to the polyline through the rows of ``poly``."""
    best = np.full(len(x), np.inf)
    for a, b in zip(poly[:-1], poly[1:]):
        v = b - a
        vv = float(v @ v)
        t = np.clip((x - a) @ v / vv, 0.0, 1.0) if vv > 0 else np.zeros(len(x))
        best = np.minimum(best, np.linalg.norm(x - a - t[:, None] * v, axis=1))
    return best


@pytest.mark.parametrize("method", ["sweep", "interior-point"])
def test_a_continuation_keeps_removed_pieces_within_the_tolerance(method):
    # A knot removed near the old end (while the curve still headed into its stop) passed the
    # tolerance; the next point's continuation moved those pieces without a new check: the
    # curve ended 13.96 from the polyline, 56 times the tolerance (0.055 without removal).
    pts = np.array([[0, 0], [400, -400], [400, -399.9], [400.05, -399.95], [800, 400]], float)
    tol = 0.25
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=2, method=method, norm="euclidean", tolerance=tol)
    for p in pts:
        on.push(p)
    on.finish()
    traj = on.committed
    check_trajectory(traj, pts, 1.0, 2.0, norm="euclidean", label=method)
    x = traj(np.linspace(0.0, traj.duration, 20001))
    worst = float(polyline_distance(x, pts).max())
    assert worst <= tol, f"{method}: {worst / tol:.3f} x the tolerance ({on.stats})"


def test_a_push_far_away_keeps_every_bound():
    # The bounds' rounding margin was raised after a push, for the next one: a push whose
    # points lie far away (the motion grows from seconds to 5e5 s) broke the acceleration
    # bound by 2.1e-7 of it.
    x = [0.411, 0.473, 0.507, 0.505, 0.530, 0.469, 0.544, 0.583, 0.599, 0.582, 0.519, 0.611]
    x += [0.632, 2054.862, 2054.827, 2054.815, -9533.563, -9533.530, -9533.507, -14472.058]
    x += [-14472.083, -10517.861, -10517.919, -10517.897, -10517.921, -10517.933, -10517.941]
    x += [-10517.952, -10517.980, -10518.014, -10518.123, -10518.116, -10518.031, -10518.026]
    pts = np.array(x).reshape(-1, 1)
    v, a = 0.18724301424890843, 0.4342618234898702
    on = knotshift.OnlinePlanner(v, a, dim=1, eta=1e-4, method="sweep", remove_knots=False)
    on.push(pts[:2])
    on.push(pts[2:])
    report = on.provisional().verify()
    assert report.ok, report.problems
    check_trajectory(on.provisional(), pts, v, a, label="provisional")
    on.finish()
    check_trajectory(on.committed, pts, v, a, label="finished")


def test_a_refused_push_leaves_the_planner_as_it_was():
    on = knotshift.OnlinePlanner(1.0, 1.0, dim=1, eta=1e-4)
    on.push([0.0])
    with pytest.raises(knotshift.ParameterError, match=r"eta = 0.0001: .*too long"):
        on.push([1e7])  # a motion of 3e7 s: too long for intervals of 1e-4 s
    assert on.stats["points"] == 1 and on.stats["pushes"] == 1
    on.push([1.0])
    assert on.stats["points"] == 2
    on.finish()
    check_trajectory(on.committed, np.array([[0.0], [1.0]]), 1.0, 1.0, label="after refusal")


def test_a_push_near_the_longest_motion_is_planned_or_refused_whole():
    # Found by a stress run: a check after the push (twice the end time against the largest
    # rounding margin) refused pushes it had already planned: their points stayed, a batch's
    # committed segments were lost, and a first push that `plan` accepts (a 1.6e6 s motion at
    # eta = 1e-4) was refused while its plan was kept.
    first = np.array(
        [
            [43095.020040083204, -79462.5994071976, -19553.582927020216, 13159.22271241387],
            [105789.90567223019, -258108.75982402964, -71565.04978175434, -12252.983454491648],
            [216928.21604310276, -373734.60490405944, -163933.70693249642, 128588.58176221875],
        ]
    )
    first = np.c_[first, [-7829.547373771293, -3821.5984989915587, -3392.879294104466]]
    kw = dict(eta=1e-4, norm="euclidean")
    v, a = 0.44338252255999544, 9.016669387415902
    off = knotshift.plan(first, v, a, **kw)
    assert 32 * np.finfo(float).eps * off.duration / 1e-4 > 1e-4  # twice it is too long
    on = knotshift.OnlinePlanner(v, a, dim=5, **kw)
    assert on.push(first) == []
    on.finish()
    assert on.committed.duration == off.duration
    # A batch whose end lies within reach: planned, and every committed segment returned.
    on = knotshift.OnlinePlanner(1.0, 0.5, dim=2, eta=1e-4, remove_knots=False)
    start = np.c_[np.linspace(0.0, 1.0, 20), np.zeros(20)]
    segs = on.push(start[:3])
    for q in start[3:]:
        segs += on.push(q)
    far = np.c_[1.0 + np.arange(1, 21) * 1.0e5, np.zeros(20)]
    segs += on.push(far)
    before = dict(on.stats)
    # The next point would take the stream past what eta = 1e-4 can hold: refused whole.
    with pytest.raises(knotshift.ParameterError, match=r"eta = 0.0001: .*too long"):
        on.push([[2.0e6 + 1.0, 0.0], [4.0e6, 0.0]])
    assert on.stats == before
    segs += on.finish()
    points = np.vstack([start, far])
    check_trajectory(on.committed, points, 1.0, 0.5, label="near the longest motion")
    assert segs[0].t_start == 0.0 and segs[-1].t_end == on.committed.duration
    assert all(p.t_end == q.t_start for p, q in zip(segs, segs[1:]))


@pytest.mark.parametrize(
    "pts, v, a, eta",
    [
        (np.array([[0, 0], [0.25, -0.75], [0, -1.25]]), [0.5, 1.0], [0.2, 2.7], 1e-3),
        (np.array([[0.0], [1.0]] * 5), 1.0, 2.0, 0.005),
    ],
    ids=["turn", "back and forth"],
)
def test_a_continuation_right_behind_the_clock_does_not_crawl(pts, v, a, eta):
    # With the clock advanced to the committed end after each push, the old intervals next to
    # the stop are committed and only the new ones could take the turn: the interior-point
    # continuation stretched one interval to 408.6 s (411 s in all against 3.87 s offline;
    # 861 s against 10.8 s). Stop-and-go wins there.
    on = knotshift.OnlinePlanner(v, a, dim=pts.shape[1], eta=eta)
    for p in pts:
        on.push(p)
        on.advance(on.committed_until)
    on.finish()
    check_trajectory(on.committed, pts, v, a, label="behind the clock")
    off = knotshift.plan(pts, v, a, eta=eta)
    assert on.committed.duration <= 1.6 * off.duration, (on.committed.duration, off.duration)


def test_a_huge_dim_and_a_fractional_derivative_order_are_refused_by_name():
    with pytest.raises(knotshift.ParameterError, match=r"dim = 1000000000000: must be at most"):
        knotshift.OnlinePlanner(1.0, 1.0, dim=10**12)
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=1)
    for p in np.linspace(0.0, 3.0, 40):
        on.push([p])
    seg = (on.finish() or [None])[0]
    assert seg is not None
    with pytest.raises(knotshift.ParameterError, match=r"nu = 1.5: must be an integer"):
        seg(seg.t_start, nu=1.5)
    assert seg(seg.t_start, nu=np.int64(1)).shape == (1,)


def test_a_segment_refuses_nan_and_string_times_as_a_trajectory_does():
    # The stress run found Segment(nan) returning NaN where Trajectory(nan) raises.
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=2)
    for p in np.linspace(0.0, 3.0, 40):
        on.push([p, 0.5 * p])
    seg = on.finish()[0]
    mid = 0.5 * (seg.t_start + seg.t_end)
    with pytest.raises(
        knotshift.DomainError, match=re.escape("t[1] = NaN: evaluation times must not be NaN")
    ):
        seg([mid, np.nan])
    with pytest.raises(knotshift.DomainError, match=re.escape("t[0] = NaN")):
        seg(np.nan, 1)
    with pytest.raises(knotshift.ShapeError, match=r"t = '1': strings and bytes are not numbers"):
        seg("1")
    assert np.all(np.isfinite(seg([seg.t_start, mid, seg.t_end], 2)))


def test_batches_plan_as_their_points_pushed_one_at_a_time():
    # Found by a stress run: interior-point mode planned a batch at once (its new intervals
    # starting long, at most 32 rounds of steps on the last 24), and committed most of it before
    # the steps reached it: this curve pushed 24 points at a time ended 1.71x after offline,
    # 100 at a time 2.90x (one at a time 1.015x). Measured since: 1.0084 and 1.0093.
    s = np.linspace(0, 1, 1500)
    p = np.c_[np.sin(2 * np.pi * s) * 2, np.cos(3 * np.pi * s)]
    kw = dict(eta=1e-3, remove_knots=False)
    off = knotshift.plan(p, 1.0, 2.0, **kw)
    for b in (24, 100):
        on = knotshift.OnlinePlanner(1.0, 2.0, dim=2, **kw)
        for i in range(0, len(p), b):
            on.push(p[i : i + b])
        on.finish()
        check_trajectory(on.committed, p, 1.0, 2.0, label=f"batches of {b}")
        assert on.committed.duration / off.duration < 1.03, (b, on.committed.duration)
        assert on.stats["pushes"] == -(-len(p) // b)
    # After the first plan, a batch is exactly its points pushed one at a time.
    runs = []
    for chunked in (True, False):
        on = knotshift.OnlinePlanner(1.0, 2.0, dim=2, **kw)
        segments = on.push(p[:40])
        rest = p[40:]
        parts = np.array_split(rest, 23) if chunked else list(rest)
        for part in parts:
            segments += on.push(part)
        segments += on.finish()
        runs.append((on.committed.knots, [seg.t_end for seg in segments]))
    assert np.array_equal(runs[0][0], runs[1][0])
    assert runs[0][1][-1] == runs[1][1][-1]


@pytest.mark.parametrize("seed", [1, 32, 37, 59])
def test_a_stream_near_the_longest_motion_finishes(seed):
    # Found while checking the margin cap: pushes are checked by their own reach (the tracked
    # plan's end plus the new points' uniform stretch), but finish with nothing committed
    # replanned offline from the whole uniform stretch, which can be too long for double
    # precision where the plan is not: finish refused a stream whose pushes it had accepted
    # (these four random walks of 1e4-2e5 per step at eta = 1e-4, motions of 1e6-3e6 s).
    rng = np.random.default_rng(seed)
    d, m = int(rng.integers(1, 4)), int(rng.integers(5, 60))
    pts = np.cumsum(rng.normal(size=(m, d)), 0) * 10 ** rng.uniform(4, 5.3)
    v, a = 1.0, 10 ** rng.uniform(-1, 1)
    on = knotshift.OnlinePlanner(v, a, dim=d, eta=1e-4, remove_knots=bool(seed % 2))
    i, segs = 0, []
    with pytest.raises(knotshift.ParameterError, match=r"eta = 0.0001: .*too long"):
        while i < m:
            k = int(rng.integers(1, 8)) if seed % 4 else 1
            segs += on.push(pts[i : i + k])
            i += k
    segs += on.finish()
    check_trajectory(on.committed, pts[:i], v, a, label=f"seed {seed}")
    assert segs[-1].t_end == on.committed.duration


@settings(
    max_examples=EXAMPLES // 2,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 10_000),
    m=st.integers(3, 120),
    d=st.integers(1, 4),
    method=st.sampled_from(METHODS),
    remove_knots=st.booleans(),
    tolerance=st.sampled_from([None, 0.05]),
    data=st.data(),
)
def test_any_chunking_after_the_first_plan_equals_single_pushes(
    seed, m, d, method, remove_knots, tolerance, data
):
    # A batch after the first plan is planned as its points one at a time: the same first
    # push, then any chunking of the rest (with the clock advanced after the same points),
    # gives the same committed motion bit for bit as pushing the rest point by point, in both
    # modes (the interior-point planner may go to sweep mode on the way).
    rng = np.random.default_rng(seed)
    points = np.cumsum(rng.normal(size=(m, d)) * 0.2, axis=0)
    v, a = rng.uniform(0.5, 2.0, d), rng.uniform(1.0, 5.0, d)
    kw = dict(method=method, remove_knots=remove_knots, tolerance=tolerance)
    first = data.draw(st.integers(2, m - 1))  # the first push makes the first plan
    chunks = []
    while first + sum(chunks) < m:
        chunks.append(data.draw(st.integers(1, m - first - sum(chunks))))
    ends = np.cumsum(chunks) + first
    clock = {int(e): data.draw(st.floats(0.0, 0.5)) for e in ends if data.draw(st.booleans())}
    results = []
    for sizes in (chunks, [1] * (m - first)):
        on = knotshift.OnlinePlanner(v, a, dim=d, **kw)
        segs = on.push(points[:first])
        i, t = first, 0.0
        for size in sizes:
            segs += on.push(points[i : i + size])
            i += size
            if i in clock:
                t += clock[i]
                segs += on.advance(t)
        segs += on.finish()
        results.append((on.committed, segs[-1].t_end if segs else 0.0, on.stats))
    (batched, end_b, stats_b), (single, end_s, stats_s) = results
    label = f"seed {seed} first {first} chunks {chunks}"
    assert stats_b["switched_to_sweeps"] == stats_s["switched_to_sweeps"], label
    assert np.array_equal(batched.knots, single.knots), label
    assert np.array_equal(batched.control_points, single.control_points), label
    assert end_b == end_s, label
    check_trajectory(batched, points, v, a, label=label)


def test_a_helix_pushed_in_batches_ends_near_offline():
    # A stress run's 5-D helix with a tolerance, pushed 20 points at a time: 1.647 of offline
    # while a batch due for the whole-window step left out its older block's steps, 1.331 once
    # it kept them, 1.045 since batches are planned point by point.
    s = np.linspace(0, 2 * np.pi, 600)
    p = np.zeros((600, 5))
    p[:, 0], p[:, 1] = 0.0095 * np.cos(s), 0.0095 * np.sin(s)
    p[:, 2:] = np.outer(s, np.linspace(-0.02, 0.01, 3)) * 0.1
    v, a = np.linspace(0.05, 0.13, 5), np.linspace(0.03, 0.12, 5)
    kw = dict(eta=1e-3, remove_knots=False, tolerance=1e-4)
    off = knotshift.plan(p, v, a, **kw)
    on = knotshift.OnlinePlanner(v, a, dim=5, horizon=1.12, **kw)
    for i in range(0, 600, 20):
        on.push(p[i : i + 20])
    on.finish()
    check_trajectory(on.committed, p, v, a, label="batches of 20")
    assert on.committed.duration / off.duration < 1.1, on.committed.duration / off.duration


@pytest.mark.parametrize("decimate", [True, False])
def test_all_at_once_equals_offline_with_or_without_decimation(decimate):
    # A dense fast circle sits at the floor: plan's decimation shortens it. All points in one
    # push, then finish, is plan's result with the same flag (invariant 4); streamed one point
    # at a time the pushes do not decimate, and the result is valid either way.
    points, v, a = ex.circle(300), 10.0, 200.0
    off = knotshift.plan(points, v, a, decimate=decimate)
    on = knotshift.OnlinePlanner(v, a, dim=2, decimate=decimate)
    on.push(points)
    on.finish()
    assert on.committed.duration == pytest.approx(off.duration, rel=1e-9)
    assert np.array_equal(on.committed.control_points, off.control_points)
    streamed = knotshift.OnlinePlanner(v, a, dim=2, decimate=decimate)
    for row in points:
        streamed.push(row)
    streamed.finish()
    check_trajectory(streamed.committed, points, v, a, label=f"streamed, decimate={decimate}")
    if decimate:
        plain = knotshift.plan(points, v, a, decimate=False)
        assert off.duration < 0.8 * plain.duration


def test_online_decimate_must_be_a_flag():
    with pytest.raises(knotshift.ParameterError, match=r"decimate = array.*True or False"):
        knotshift.OnlinePlanner(1.0, 2.0, dim=2, decimate=np.array([True, False]))


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_advance_refuses_non_finite_times(bad):
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=2)
    on.push(ex.triangle(8))
    before = on.committed_until
    with pytest.raises(knotshift.ParameterError, match=r"t = (NaN|inf|-inf): must be a finite"):
        on.advance(bad)
    assert on.committed_until == before
    # The planner is unchanged and still usable: a finite time commits what it needs.
    t = 0.5 * on.provisional().duration
    on.advance(t)
    assert on.committed_until >= t


def test_advance_to_an_earlier_time_commits_nothing_new():
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=2)
    pts = ex.triangle(12)
    on.push(pts[:8])
    first = on.advance(1.0)
    until = on.committed_until
    assert first and until >= 1.0
    for t in (1.0, 0.5, 0.0, -3.0):
        assert on.advance(t) == [], t
        assert on.committed_until == until, t
    on.push(pts[8:])
    rest = on.finish()
    traj = on.committed
    assert rest and traj.duration > until
    check_trajectory(traj, pts, 1.0, 2.0, label="advance backwards")
