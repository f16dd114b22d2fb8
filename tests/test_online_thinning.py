"""The online planner's thinning of streams dense against the floor ``eta`` (issue 3 with the
floor decimation of issue 6): with ``decimate=True`` (the default), knot removal and no
tolerance, a new point takes the place of the plan's last one while it comes within the
stride; every invariant of the online planner still holds, and the motion ends near (or
below) the offline ``plan``."""

from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import knotshift
from knotshift import examples as ex

from checks import check_trajectory

EXAMPLES = int(os.environ.get("KNOTSHIFT_HYPOTHESIS_EXAMPLES", "40"))

CAM_V, CAM_A = ex.DEFAULT_BOUNDS["cam_like"]


def stream_one_by_one(planner, points):
    segs = []
    for row in points:
        segs += planner.push(row)
    segs += planner.finish()
    return segs


@pytest.mark.parametrize(
    "total, take",
    [(3_000, 3_000), (10_000, 10_000), (30_000, 30_000), (40_000, 3_000), (100_000, 5_000)],
)
def test_a_dense_cam_stream_is_thinned_and_ends_near_offline(total, take):
    # Measured before the thinning (the pushes then continued by sweeps at the floor, as plan
    # without decimation): online / offline 1.14, 3.58, 9.35 and 5.36. The first 5,000 of
    # 100,000 points: 1.064 while the pushes right after the cold solve appended their dense
    # points next to its thinned ones (the motion all but stopped there), 0.984 since they
    # replace the last point as the later ones do.
    points = ex.cam_like(total)[:take]
    off = knotshift.plan(points, CAM_V, CAM_A)
    on = knotshift.OnlinePlanner(CAM_V, CAM_A, dim=2)
    segs = stream_one_by_one(on, points)
    final = on.committed
    check_trajectory(final, points, CAM_V, CAM_A, label=f"cam_like({total})[:{take}]")
    stats = on.stats
    assert stats["thinned"] > take // 3, stats
    assert not stats["at_floor"] and not stats["switched_to_sweeps"], stats
    assert final.duration / off.duration <= 1.02, final.duration / off.duration
    assert segs[-1].t_end == final.duration
    # Every committed segment is the final motion there (committed never changed).
    for seg in segs[:: max(1, len(segs) // 40)]:
        t = np.linspace(seg.t_start, seg.t_end, 7)
        for nu in range(3):
            scale = 1.0 if nu == 0 else [1.0, CAM_V, CAM_A][nu]
            assert np.max(np.abs(seg(t, nu) - final(t, nu))) <= 1e-7 * scale


@pytest.mark.parametrize("n, d, seed, limit", [(5_000, 6, 1, 1.02), (10_000, 6, 0, 1.08)])
def test_a_dense_stream_whose_stop_outlasts_the_tail_block_stays_thinned(n, d, seed, limit):
    # V / A = 0.5 s to stop, far more than the tail block's 24 intervals of eta: the stride was
    # read on the provisional stop's ramp (off the floor) and halved back to 1. Measured: 1.252
    # and 2.788 of the offline duration before (THIN_RAMP), 0.988 and 1.065 with it.
    points = ex.random_smooth(n, d, seed)
    off = knotshift.plan(points, 1.0, 2.0)
    on = knotshift.OnlinePlanner(1.0, 2.0, dim=d)
    stream_one_by_one(on, points)
    final = on.committed
    check_trajectory(final, points, 1.0, 2.0, label=f"random_smooth({n}, {d}, {seed})")
    assert on.stats["thinned"] > n // 3, on.stats
    assert final.duration / off.duration <= limit, final.duration / off.duration


def test_every_push_of_a_thinned_stream_keeps_the_invariants():
    # One C2 rest-to-rest motion through the points received (ending at the last one) within
    # the bounds after every push, committed segments unchanged, while the stream is thinned.
    points = ex.cam_like(40_000)[:700]
    on = knotshift.OnlinePlanner(CAM_V, CAM_A, dim=2)
    segs = []
    for i, row in enumerate(points):
        segs += on.push(row)
        prov = on.provisional()
        if prov is None:
            continue
        if i % 7 == 0 or i == len(points) - 1:
            check_trajectory(prov, points[: i + 1], CAM_V, CAM_A, label=f"after push {i}")
            for seg in segs[-3:]:
                t = np.linspace(seg.t_start, seg.t_end, 5)
                assert np.max(np.abs(seg(t) - prov(t))) <= 1e-9 * 300
    assert on.stats["thinned"] > 100, on.stats
    segs += on.finish()
    check_trajectory(on.committed, points, CAM_V, CAM_A, label="finished")


def test_thinning_never_drops_a_point_far_from_the_one_before():
    # Dense legs joined by sparse jumps (5 mm: 50 ms of travel at the speed bound, 10 eta): the
    # thinning only drops points within 3 eta of travel (max |dx_i| / V) of the point before
    # the dropped one, so both ends of every jump stay control points, and no two kept
    # control points are farther apart than a jump.
    eta = 0.005
    legs, ends = [], []
    start = np.zeros(2)
    for k in range(4):
        direction = np.array([np.cos(0.7 * k), np.sin(0.7 * k)])
        leg = start + np.linspace(0.0, 20.0, 3000)[:, None] * direction
        legs.append(leg)
        ends += [leg[0], leg[-1]]
        start = leg[-1] + 5.0 * np.array([-direction[1], direction[0]])
    points = np.vstack(legs)
    on = knotshift.OnlinePlanner(CAM_V, CAM_A, dim=2, eta=eta)
    stream_one_by_one(on, points)
    final = on.committed
    check_trajectory(final, points, CAM_V, CAM_A, label="dense legs")
    assert on.stats["thinned"] > 1000, on.stats
    cps = final.control_points
    for e in ends:
        assert np.min(np.max(np.abs(cps - e), axis=1)) == 0.0, e
    diffs = np.diff(cps, axis=0)
    travel = np.max(np.abs(diffs), axis=1) / CAM_V
    inside = travel[np.linalg.norm(diffs, axis=1) < 4.9]
    assert np.max(inside) <= 3 * eta * (1 + 1e-12), (np.max(inside), on.stats)


@pytest.mark.parametrize(
    "kwargs",
    [
        {"decimate": False},
        {"tolerance": 0.01},
        {"remove_knots": False},
        {"method": "sweep"},
    ],
)
def test_thinning_is_off_without_decimation_removal_or_with_a_tolerance(kwargs):
    points = ex.cam_like(10_000)[:2_000]
    on = knotshift.OnlinePlanner(CAM_V, CAM_A, dim=2, **kwargs)
    stream_one_by_one(on, points)
    assert on.stats["thinned"] == 0, (kwargs, on.stats)
    check_trajectory(on.committed, points, CAM_V, CAM_A, label=str(kwargs))


def test_a_thinned_stream_pushed_whole_is_the_offline_plan():
    # Nothing is committed before finish: finish is plan (with its own floor decimation).
    points = ex.cam_like(40_000)[:3_000]
    off = knotshift.plan(points, CAM_V, CAM_A)
    on = knotshift.OnlinePlanner(CAM_V, CAM_A, dim=2)
    on.push(points)
    on.finish()
    c = on.committed
    assert c.duration == pytest.approx(off.duration, rel=1e-9)
    assert np.array_equal(c.control_points, off.control_points)


def test_batches_of_a_thinned_stream_plan_as_their_points_pushed_one_at_a_time():
    points = ex.cam_like(40_000)[:1_500]
    runs = []
    for chunked in (False, True):
        on = knotshift.OnlinePlanner(CAM_V, CAM_A, dim=2)
        segs = on.push(points[:200])
        rng = np.random.default_rng(3)
        i = 200
        while i < len(points):
            k = int(rng.integers(1, 40)) if chunked else 1
            segs += on.push(points[i : i + k])
            i += k
        segs += on.finish()
        runs.append((on.stats["thinned"], on.committed.knots, [s.t_end for s in segs]))
    assert runs[0][0] == runs[1][0] > 0
    assert np.array_equal(runs[0][1], runs[1][1])
    assert runs[0][2][-1] == runs[1][2][-1]


@settings(
    max_examples=EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(
    seed=st.integers(0, 10_000),
    m=st.integers(300, 1_500),
    d=st.integers(1, 4),
    speed=st.floats(1.0, 30.0),
    norm=st.sampled_from(["axis", "euclidean"]),
    data=st.data(),
)
def test_random_dense_streams_with_chunks_and_clocks_keep_the_invariants(
    seed, m, d, speed, norm, data
):
    # Random smooth paths whose points are dense against eta (the speed bound lets the motion
    # cover many points per eta), random chunk sizes and advance() calls (starvation): the
    # committed motion is one valid C2 rest-to-rest motion through the points, and committed
    # segments agree with it.
    rng = np.random.default_rng(seed)
    points = ex.random_smooth(m, d, seed) * float(rng.uniform(0.05, 0.3))
    v = speed * rng.uniform(0.5, 1.5, d) if norm == "axis" else speed
    a = 50 * speed * rng.uniform(0.5, 1.5, d) if norm == "axis" else 50 * speed
    on = knotshift.OnlinePlanner(v, a, dim=d, norm=norm)
    segs = []
    i = 0
    clock = 0.0
    while i < m:
        k = data.draw(st.integers(1, 25), label="chunk")
        segs += on.push(points[i : i + k])
        i += k
        if data.draw(st.booleans(), label="advance"):
            clock = max(clock, on.committed_until) + data.draw(st.floats(0.0, 0.05), label="dt")
            segs += on.advance(clock)
    segs += on.finish()
    final = on.committed
    label = f"seed={seed} m={m} d={d} speed={speed} norm={norm} stats={on.stats}"
    check_trajectory(final, points, v, a, norm=norm, label=label)
    for seg in segs[:: max(1, len(segs) // 20)]:
        t = np.linspace(seg.t_start, seg.t_end, 5)
        scale = max(1.0, float(np.max(np.abs(points))))
        assert np.max(np.abs(seg(t) - final(t))) <= 1e-9 * scale, label
