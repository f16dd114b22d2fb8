"""Shared checks of planned trajectories, independent of both implementations: they evaluate
the returned knots and control points with scipy, densely."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import BSpline as ScipyBSpline

DENSE = 20_001  # samples per trajectory (the issue asks for >= 10,000)
REL = 1e-9  # bounds must hold to (1 + REL)


def dense_eval(knots: np.ndarray, cps: np.ndarray, n: int = DENSE, degree: int = 3):
    """Times and position, velocity, acceleration on ``n`` uniform samples plus every knot."""
    spl = ScipyBSpline(knots, cps, degree)
    t = np.union1d(np.linspace(knots[0], knots[-1], n), knots)
    return t, spl(t), spl.derivative(1)(t), spl.derivative(2)(t)


def norm_of(v: np.ndarray, norm: str) -> np.ndarray:
    """Per-axis absolute values (axis) or Euclidean norms as a column (euclidean)."""
    if norm == "axis":
        return np.abs(v)
    return np.linalg.norm(v, axis=-1, keepdims=True)


def check_trajectory(traj, points, vmax, amax, norm="axis", label=""):
    """Assert every property a planned motion must have. Returns the dense samples."""
    knots, cps = traj.knots, traj.control_points
    d = cps.shape[1]
    v_lim = np.broadcast_to(np.asarray(vmax, float), (d if norm == "axis" else 1,))
    a_lim = np.broadcast_to(np.asarray(amax, float), (d if norm == "axis" else 1,))
    t, x, v, a = dense_eval(knots, cps)
    worst_v = float(np.max(norm_of(v, norm) / v_lim))
    worst_a = float(np.max(norm_of(a, norm) / a_lim))
    assert worst_v <= 1 + REL, f"{label}: velocity exceeds its bound: max |v|/V = {worst_v!r}"
    assert worst_a <= 1 + REL, f"{label}: acceleration exceeds its bound: max |a|/A = {worst_a!r}"
    # Rest at both ends, at the programmed end points.
    for end in (0, -1):
        assert np.all(np.abs(v[end]) <= 1e-12), (
            f"{label}: not at rest (velocity) at {end}: {v[end]}"
        )
        assert np.all(np.abs(a[end]) <= 1e-12), (
            f"{label}: not at rest (acceleration) at {end}: {a[end]}"
        )
    pts = np.asarray(points, float)
    scale = max(1.0, float(np.max(np.abs(pts))))
    assert np.allclose(x[0], pts[0], rtol=0, atol=1e-12 * scale), label
    assert np.allclose(x[-1], pts[-1], rtol=0, atol=1e-12 * scale), label
    # C2: interior knots simple (a cubic is C2 across a simple knot), and measured continuity of
    # the acceleration across every interior knot.
    interior = knots[4:-4]
    assert np.all(np.diff(knots[3:-3]) > 0), f"{label}: an interior knot is repeated"
    spl2 = ScipyBSpline(knots, cps, 3).derivative(2)
    jerk_bound = float(np.max(np.abs(ScipyBSpline(knots, cps, 3).derivative(3).c)))
    delta = 1e-7 * traj.duration
    jump = np.abs(spl2(interior + delta) - spl2(interior - delta))
    assert np.all(jump <= 2.5 * delta * jerk_bound + 1e-9 * float(np.max(a_lim))), (
        f"{label}: acceleration jumps at a knot by {np.max(jump)}"
    )
    assert traj.duration <= traj.stats.initial_duration * (1 + 1e-12), label
    # The library's own exact re-check must agree.
    if traj.amax is not None and traj.degree == 3:
        report = traj.verify()
        assert report.ok, f"{label}: verify() reports {report.problems}"
    assert np.all(np.isfinite(cps)) and np.all(np.isfinite(knots)), label
    return t, x, v, a


def streamed_end(planner, points) -> float:
    """Push ``points`` one at a time into ``planner``, finish, and return the end time of the
    last segment committed (the streamed motion's duration)."""
    end = 0.0
    for row in points:
        for seg in planner.push(row):
            end = seg.t_end
    for seg in planner.finish():
        end = seg.t_end
    return end


def random_case(seed: int, d: int | None = None, points: tuple[int, int] = (2, 41)) -> dict:
    """A seeded random path and options; 1 to 6 dimensions (or ``d``), 2 to 40 points (or
    ``points``, a half-open range)."""
    rng = np.random.default_rng(seed)
    d = 1 + seed % 6 if d is None else d
    m = int(rng.integers(*points))
    steps = rng.normal(size=(m, d)) * rng.uniform(0.02, 0.5)
    steps = np.cumsum(steps, axis=0)  # smooth-ish: a random walk of random walks
    points = np.cumsum(steps, axis=0) * rng.uniform(0.01, 0.3)
    norm = "euclidean" if seed % 4 == 3 else "axis"
    if norm == "axis":
        vmax = rng.uniform(0.3, 3.0, size=d)
        amax = rng.uniform(0.5, 10.0, size=d)
    else:
        vmax, amax = float(rng.uniform(0.3, 3.0)), float(rng.uniform(0.5, 10.0))
    opts = {
        "eta": float(rng.choice([0.001, 0.005, 0.02])),
        "eps": float(rng.choice([1e-6, 1e-4])),
        "remove_knots": bool(seed % 5 != 4),
        "tolerance": None if seed % 3 else float(rng.uniform(1e-3, 5e-2)),
        "norm": norm,
    }
    return {"points": points, "vmax": vmax, "amax": amax, "opts": opts}
