"""knotshift against the planners a user would use instead: motion duration and planning time.

On the named example paths of ``knotshift.examples`` with the per-axis bounds of
``examples.DEFAULT_BOUNDS``, in one process, this plans every path with

- uniform scaling (the planner's start: uniform knots stretched until the bounds hold),
- ``knotshift.plan(method="interior-point")`` (the default: problem (8) jointly in all knot
  intervals by a barrier method), ``knotshift.plan(method="sweep")`` (the paper's algorithm)
  with and without knot removal, and ``knotshift.reference.plan`` (the sweep, in NumPy),
- scipy's SLSQP on problem (8) for the same control points, from the uniform knots and from
  the sweep's result,
- TOPP-RA (``toppra``) and COPP (``copp-py``, a Rust TOPP-RA) on a cubic spline through the
  same points, and toppra with its own defaults,
- Ruckig stopping at every point,

and reports each result's duration, its median planning time, its largest ``|v|/V`` and
``|a|/A`` by dense evaluation and its continuity class; then, with a jerk bound, knotshift's two
methods against COPP's jerk-limited solver (``copp.solver.topp3_socp``) and Ruckig; then the
interior-point duration against TOPP-RA's for ever more control points on one curve, and for
polylines resampled by ``knotshift.resample`` (with the contour error); then planning time and
peak memory of knotshift (and the TOPP-RA peers) for 100 to 100,000 points. The peers are
optional: a missing one is reported and skipped.

Run from the repository root::

    PYTHONPATH=python python benches/compare.py [--quick] [--write]

``--write`` writes BENCHMARKS.md, docs/benchmarks.png and the README's Performance section.
"""

from __future__ import annotations

import argparse
import gc
import inspect
import math
import os
import platform
import statistics
import subprocess
import sys
import textwrap
import time
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Callable

import numpy as np

try:
    import knotshift
    from knotshift import examples, reference
except ImportError as exc:  # pragma: no cover - a usage hint
    sys.exit(
        f"cannot import knotshift ({exc}); run from the repository root with "
        "PYTHONPATH=python, or install the package"
    )

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (beside this file)

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: The reference's sweep: ``method="sweep"`` where ``reference.plan`` takes a method (its
#: interior-point method is not what it specifies here, and slow), nothing where it does not.
REF_SWEEP: dict[str, str] = (
    {"method": "sweep"} if "method" in inspect.signature(reference.plan).parameters else {}
)
#: knotshift's default floor on a knot interval, used by every knot-based method.
ETA = float(inspect.signature(knotshift.plan).parameters["eta"].default)
#: TOPP-RA's grid is refined until dense evaluation is within this of the bounds.
GRID_TOL = 0.01
GRID_FACTORS = (1, 2, 4, 8, 16, 32)
GRID_MAX_POINTS = 200_000
#: The sweep's target (issue 1): durations within this (relative) of TOPP-RA's.
DURATION_TARGET = 1.10
#: Issue 6 targets of the interior-point method: duration within this of TOPP-RA's on the
#: smooth paths, no more than SLSQP's on (8) up to this relative slack, planning faster than
#: COPP at IP_TIME_POINTS points and at least IP_SLSQP_SPEEDUP times faster than SLSQP.
IP_TOPP_TARGET = 1.05
IP_SLSQP_SLACK = 1e-6
IP_TIME_POINTS = 1000
IP_SLSQP_SPEEDUP = 100.0
#: A per-decade exponent of time per sweep up to this counts as linear growth.
LINEAR_EXPONENT = 1.2
#: The jerk section: J = JERK_FACTOR A^2 / V on every axis, the smallest integer factor at which
#: the velocity, acceleration and jerk bounds all bind (verify ratios 1) on every one of its
#: paths with the interior-point method (at 1, the circle's acceleration stays below its bound).
JERK_FACTOR = 2.0
#: The paths of the jerk section (labels of CASES).
JERK_LABELS = (
    "triangle (Fig. 2)",
    "circle",
    "figure_eight",
    "random_smooth s0",
    "circle 1k",
    "random_smooth 1k s0",
)
#: Issue 6's jerk target: duration within 2% of COPP's jerk-limited result (TOPP3-SOCP) at a
#: hundredth of its planning time.
JERK_DURATION_TARGET = 1.02
JERK_SPEEDUP = 100.0
#: COPP's jerk grid: each waypoint interval split in r, r the smallest of these for which its
#: motion is within GRID_TOL of all three bounds by dense evaluation (else the largest).
JERK_GRID_FACTORS = (1, 2, 4, 8)
JERK_GRID_MAX_POINTS = 10_000
#: COPP's jerk solver: SOCP iterations (sequential convex programming), as copp's example.
COPP3_ITERATIONS = 2
#: A knotshift jerk result passes if traj.verify() is ok and its jerk ratio is at most 1 + this.
VERIFY_SLACK = 1e-9


# --------------------------------------------------------------------------------------------
# Paths and settings
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Case:
    key: str  # name in DEFAULT_BOUNDS
    label: str
    make: Callable[[], np.ndarray]
    smooth: bool  # a smooth curve (no corners): where the 10 % / 5 % duration targets apply


CASES = [
    Case("triangle", "triangle (Fig. 2)", lambda: examples.triangle(30), False),
    Case("circle", "circle", lambda: examples.circle(60), True),
    Case("figure_eight", "figure_eight", lambda: examples.figure_eight(120), True),
    Case("zigzag", "zigzag", lambda: examples.zigzag(400), False),
    Case("random_smooth", "random_smooth s0", lambda: examples.random_smooth(200, 6, 0), True),
    Case("random_smooth", "random_smooth s1", lambda: examples.random_smooth(200, 6, 1), True),
    Case("random_smooth", "random_smooth s2", lambda: examples.random_smooth(200, 6, 2), True),
    # The 1,000-point cases of the planning-time target against COPP (SLSQP: too many
    # variables).
    Case("circle", "circle 1k", lambda: examples.circle(IP_TIME_POINTS), True),
    Case(
        "random_smooth",
        "random_smooth 1k s0",
        lambda: examples.random_smooth(IP_TIME_POINTS, 6, 0),
        True,
    ),
    Case("cam_like", "cam_like", lambda: examples.cam_like(10_000), True),
]

#: The duration against the number of control points: one curve sampled with these many points.
COUNT_PATHS: list[tuple[str, str, Callable[[int], np.ndarray], tuple[int, ...]]] = [
    ("circle", "circle", lambda n: examples.circle(n), (15, 30, 60, 120, 240, 480)),
    (
        "random_smooth",
        "random_smooth (6-D, seed 0)",
        lambda n: examples.random_smooth(n, 6, 0),
        (25, 50, 100, 200, 400, 800),
    ),
    (
        "cam_like",
        "cam_like",
        lambda n: examples.cam_like(n),
        (250, 500, 1_000, 2_000, 5_000, 10_000),
    ),
]

#: A programmed polyline resampled by knotshift.resample: (bounds key, label, the polyline,
#: the point counts; None: as given).
RESAMPLE_CASES: list[tuple[str, str, Callable[[], np.ndarray], tuple[int | None, ...]]] = [
    ("cam_like", "cam_like", lambda: examples.cam_like(10_000), (None, 5_000, 2_000, 1_000, 500)),
    ("triangle", "triangle corners", lambda: examples.triangle(4), (None, 10, 30, 100, 300)),
]
#: The thinned cam_like quoted in the cam_like duration target.
RESAMPLE_NOTE_COUNT = 2_000

SCALING_SIZES = (100, 1_000, 10_000, 100_000)
SCALING_PATHS: list[tuple[str, str, Callable[[int], np.ndarray]]] = [
    ("cam_like", "cam_like (2-D)", lambda n: examples.cam_like(n)),
    ("random_smooth", "random_smooth (6-D, seed 0)", lambda n: examples.random_smooth(n, 6, 0)),
]


@dataclass(frozen=True)
class Timing:
    """Repeat until ``min_runs`` runs and ``min_seconds`` in all (at most ``max_runs``), after
    one warm-up call; if the warm-up call alone takes ``single`` seconds or more, it is the one
    measured run."""

    min_runs: int
    min_seconds: float
    max_runs: int
    single: float


@dataclass(frozen=True)
class Settings:
    name: str
    fast: Timing  # knotshift, uniform scaling, COPP
    medium: Timing  # toppra, Ruckig
    slow: Timing  # the NumPy reference, SLSQP
    slsqp_time_limit: float
    slsqp_max_vars: int
    scaling: Timing
    rounds: int  # interleaved timing rounds per path


FULL = Settings(
    "full",
    fast=Timing(30, 0.5, 20_000, 2.0),
    medium=Timing(7, 1.0, 200, 3.0),
    slow=Timing(3, 0.0, 3, 10.0),
    slsqp_time_limit=60.0,
    slsqp_max_vars=1000,
    scaling=Timing(5, 0.5, 1000, 3.0),
    rounds=5,
)
QUICK = Settings(
    "quick",
    fast=Timing(7, 0.05, 2000, 1.0),
    medium=Timing(3, 0.1, 20, 1.0),
    slow=Timing(1, 0.0, 1, 0.5),
    slsqp_time_limit=15.0,
    slsqp_max_vars=1000,
    scaling=Timing(1, 0.0, 1, 0.5),
    rounds=2,
)


def measure(fn: Callable[[], Any], t: Timing) -> tuple[list[float], Any]:
    """Wall times (``time.perf_counter``) of repeated calls and the last result."""
    gc.collect()
    start = time.perf_counter()
    result = fn()
    first = time.perf_counter() - start
    if first >= t.single:
        return [first], result
    times: list[float] = []
    total = 0.0
    while len(times) < t.max_runs and (len(times) < t.min_runs or total < t.min_seconds):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
        total += times[-1]
    return times, result


@dataclass
class Job:
    """A planning call to be timed in :func:`interleave`; ``times`` is the row's list."""

    fn: Callable[[], Any]
    timing: Timing
    times: list[float]
    total: float = 0.0


def interleave(jobs: list[Job], rounds: int) -> None:
    """Times every job in ``rounds`` rounds, one batch of each job per round, so that the
    methods compared on a path share the machine's load alike; after round ``k`` each job has
    ``k / rounds`` of its runs and seconds (:class:`Timing`)."""
    for k in range(1, rounds + 1):
        for job in jobs:
            t = job.timing
            runs = math.ceil(t.min_runs * k / rounds)
            secs = t.min_seconds * k / rounds
            cap = math.ceil(t.max_runs * k / rounds)
            gc.collect()
            while len(job.times) < cap and (len(job.times) < runs or job.total < secs):
                start = time.perf_counter()
                job.fn()
                job.times.append(time.perf_counter() - start)
                job.total += job.times[-1]


def peak_rss(fn: Callable[[], Any]) -> float | None:
    """Peak resident memory of one call above the level just before it, in bytes (Linux:
    resets the high-water mark through /proc/self/clear_refs); ``None`` where that is not
    available. Meaningful in a fresh process only: a heap that earlier calls grew is reused
    without new pages (see :func:`peak_in_subprocess`)."""

    def status() -> dict[str, int]:
        out = {}
        with open("/proc/self/status", encoding="ascii") as f:
            for line in f:
                if line.startswith(("VmHWM:", "VmRSS:")):
                    key, value = line.split(":")
                    out[key] = int(value.split()[0]) * 1024
        return out

    try:
        gc.collect()
        with open("/proc/self/clear_refs", "w", encoding="ascii") as f:
            f.write("5")
        base = status()["VmRSS"]
        result = fn()
        peak = status()["VmHWM"] - base
        del result
        return float(max(peak, 0))
    except (OSError, KeyError):
        return None


def scaling_call(key: str, n: int, method: str) -> Callable[[], Any]:
    """The planning call of one scaling row (points built here, outside the call)."""
    make = next(mk for k, _, mk in SCALING_PATHS if k == key)
    points = np.ascontiguousarray(make(n), dtype=float)
    d = points.shape[1]
    v0, a0 = examples.DEFAULT_BOUNDS[key]
    vmax, amax = np.full(d, float(v0)), np.full(d, float(a0))
    if method == M_IP:
        return partial(knotshift.plan, points, vmax, amax, method="interior-point")
    if method in (M_KS, M_KS_NR):
        return partial(
            knotshift.plan, points, vmax, amax, remove_knots=method == M_KS, method="sweep"
        )
    grid = peers.refined_grid(n, 1)
    planner = peers.copp_plan if method == M_COPP else peers.toppra_plan
    return partial(planner, points, vmax, amax, grid)


def peak_in_subprocess(key: str, n: int, method: str) -> float | None:
    """:func:`peak_rss` of one scaling call in a fresh Python process (this script with the
    hidden ``--peak-of`` option), after the imports and the points."""
    cmd = [sys.executable, os.path.abspath(__file__), "--peak-of", key, str(n), method]
    try:
        out = subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=600)
        value = out.stdout.strip().splitlines()[-1]
        return None if value == "None" else float(value)
    except (OSError, subprocess.SubprocessError, ValueError, IndexError):
        return None


# --------------------------------------------------------------------------------------------
# One path
# --------------------------------------------------------------------------------------------


@dataclass
class Row:
    method: str
    duration: float | None = None
    times: list[float] = field(default_factory=list)
    check: peers.Check | None = None
    note: str = ""
    skipped: str = ""
    solver_time: float | None = None  # COPP: the solve alone (median)
    converged: bool | None = None  # SLSQP: stopped by its own test (not by time or failure)
    j_ratio: float | None = None  # jerk section: largest |j_i| / J_i by dense evaluation
    j_nodes: float | None = None  # COPP's jerk solver: the same at its grid nodes alone

    @property
    def median(self) -> float | None:
        return statistics.median(self.times) if self.times else None


@dataclass
class PathResult:
    case: Case
    shape: tuple[int, int]
    rows: list[Row]
    diag: dict[str, Any]

    def row(self, method: str) -> Row | None:
        for r in self.rows:
            if r.method == method and not r.skipped:
                return r
        return None


M_UNIFORM = "uniform scaling"
M_IP = "knotshift interior-point"
M_KS = "knotshift sweep (paper)"
M_KS_NR = "knotshift sweep, no removal"
M_REF = "knotshift.reference (sweep)"
M_SLSQP_U = "SLSQP (8), from uniform"
M_SLSQP_K = "SLSQP (8), from knotshift"
M_TOPPRA = "TOPP-RA (toppra)"
M_TOPPRA_DEF = "TOPP-RA, toppra defaults"
M_COPP = "COPP (copp-py TOPP2-RA)"
M_RUCKIG = "Ruckig, stop at each point"


def choose_grid(points: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> tuple[int, float]:
    """Smallest factor ``r`` (each waypoint interval split in ``r``) for which the TOPP time
    law, densely evaluated, is within :data:`GRID_TOL` of the bounds; also the worst ratio."""
    m = points.shape[0]
    worst = math.inf
    r = GRID_FACTORS[0]
    for r in GRID_FACTORS:
        grid = peers.refined_grid(m, r)
        if "copp_py" in peers.AVAILABLE:
            res = peers.copp_plan(points, vmax, amax, grid)
        else:
            res = peers.toppra_plan(points, vmax, amax, grid)
        ck = peers.topp_check(res.path, res.gridpoints, res.x, vmax, amax)
        worst = max(ck.v_ratio, ck.a_ratio)
        if worst <= 1.0 + GRID_TOL or (m - 1) * r * 2 + 1 > GRID_MAX_POINTS:
            break
    return r, worst


def interval_pattern(knots: np.ndarray, lam: float) -> tuple[int, int, int]:
    """Intervals ``h_3..h_N`` of a plan: (count, still at the uniform start ``lam``, at eta)."""
    h = np.diff(knots)[3:-3]
    at_start = int(np.sum(np.abs(h - lam) <= 1e-9 * lam))
    at_floor = int(np.sum(h <= ETA * (1 + 1e-9)))
    return int(h.size), at_start, at_floor


def bench_case(case: Case, s: Settings, log: Callable[[str], None]) -> PathResult:
    points = np.ascontiguousarray(case.make(), dtype=float)
    m, d = points.shape
    v0, a0 = examples.DEFAULT_BOUNDS[case.key]
    vmax, amax = np.full(d, float(v0)), np.full(d, float(a0))
    rows: list[Row] = []
    diag: dict[str, Any] = {}
    jobs: list[Job] = []

    def once(fn: Callable[[], Any], t: Timing) -> tuple[list[float], Any]:
        """One call for the result; its timing is done later, interleaved (or this call is
        the one measured run, when it is slow)."""
        gc.collect()
        start = time.perf_counter()
        result = fn()
        first = time.perf_counter() - start
        times: list[float] = []
        if first >= t.single:
            times.append(first)
        else:
            jobs.append(Job(fn, t, times))
        return times, result

    # knotshift first: later rows refer to it. The interior-point method (the default) and
    # the paper's sweep, each asked for by name.
    times, traj_ip = once(
        lambda: knotshift.plan(points, vmax, amax, method="interior-point"), s.fast
    )
    ip = Row(M_IP, float(traj_ip.duration), times)
    ip.check = peers.bspline_check(traj_ip.knots, traj_ip.control_points, vmax, amax)
    st_ip = traj_ip.stats
    ip.note = (
        f"{st_ip.newton_steps} Newton steps, {st_ip.sweeps} polishing sweeps, "
        f"{st_ip.knots_removed} knots removed"
    )
    if not st_ip.converged:
        ip.note += ", NOT converged"
    times, traj = once(lambda: knotshift.plan(points, vmax, amax, method="sweep"), s.fast)
    ks = Row(M_KS, float(traj.duration), times)
    ks.check = peers.bspline_check(traj.knots, traj.control_points, vmax, amax)
    st = traj.stats
    ks.note = f"{st.sweeps} sweeps, {st.knots_removed} knots removed"
    times, traj_nr = once(
        lambda: knotshift.plan(points, vmax, amax, remove_knots=False, method="sweep"), s.fast
    )
    ks_nr = Row(M_KS_NR, float(traj_nr.duration), times)
    ks_nr.check = peers.bspline_check(traj_nr.knots, traj_nr.control_points, vmax, amax)
    ks_nr.note = f"{traj_nr.stats.sweeps} sweeps"

    # Uniform scaling: vectorised NumPy; must reproduce the planner's own start.
    times, (uknots, ux, lam) = once(lambda: peers.uniform_plan(points, vmax, amax, ETA), s.fast)
    uni = Row(M_UNIFORM, float(uknots[-1] - uknots[0]), times)
    uni.check = peers.bspline_check(uknots, ux, vmax, amax)
    rel = abs(uni.duration - st.initial_duration) / st.initial_duration
    uni.note = f"= stats.initial_duration (rel. diff {rel:.0e}); NumPy, vectorised"
    x = peers.control_points(points)
    if x.shape != ux.shape or not np.array_equal(x, ux):
        uni.note += "; WARNING: control points differ from the reference's"
    same_x = traj_ip.control_points.shape == x.shape and np.array_equal(traj_ip.control_points, x)
    diag["ip_same_problem"] = same_x
    if not same_x:
        ip.note += "; control points differ from (8)'s (knots removed): another problem"
    if rel > 1e-9:  # the planner shrinks its bounds by a few eps T / eta against rounding
        uni.note += "; WARNING: not the planner's initial duration"
    # The planner's own uniform interval (it shrinks its bounds by a few eps T / eta, so it
    # differs from lam in the last digits).
    lam_plan = st.initial_duration / (x.shape[0] - 3)
    diag["lambda"] = lam_plan
    diag["pattern_nr"] = interval_pattern(traj_nr.knots, lam_plan)
    diag["pattern_ks"] = interval_pattern(traj.knots, lam_plan)
    diag["pattern_ip"] = interval_pattern(traj_ip.knots, lam_plan)
    diag["eta_floor"] = (x.shape[0] - 3) * ETA  # every interval h_3..h_N at eta
    rows += [uni, ip, ks, ks_nr]

    # The NumPy reference, the sweep (its interior-point method, where it has one, is not
    # what it is the specification of here).
    times, rp = once(lambda: reference.plan(points, vmax, amax, **REF_SWEEP), s.slow)
    ref = Row(M_REF, float(rp.duration), times)
    ref.check = peers.bspline_check(rp.knots, rp.control_points, vmax, amax)
    same = (
        abs(rp.duration - ks.duration) <= 1e-9 * ks.duration
        and list(rp.removed_points) == list(traj.removed_points)
        and rp.stats["sweeps"] == st.sweeps
    )
    ref.note = "same plan as knotshift sweep" if same else "DIFFERS from knotshift sweep"
    rows.append(ref)

    # SLSQP on (8) for the fixed control points (no removal).
    problem = peers.Problem8(x, vmax, amax, ETA) if x.shape[0] - 3 <= s.slsqp_max_vars else None
    starts = [
        (M_SLSQP_U, np.diff(uknots)[3 : x.shape[0]]),
        (M_SLSQP_K, np.diff(traj_nr.knots)[3 : x.shape[0]]),
    ]
    for label, z0 in starts:
        if problem is None:
            nv = x.shape[0] - 3
            rows.append(
                Row(
                    label,
                    skipped=f"skipped: {nv:,} variables; SLSQP's dense Jacobian would be "
                    f"{4 * d * nv:,} x {nv:,} and its cost grows with the cube of the variables",
                )
            )
            continue
        times, res = once(lambda z0=z0: peers.slsqp_plan(problem, z0, s.slsqp_time_limit), s.slow)
        row = Row(label, res.duration, times)
        row.check = peers.bspline_check(res.knots, x, vmax, amax)
        row.note = f"{res.iterations} iterations"
        row.converged = res.success and not res.time_limited
        if not np.array_equal(traj_nr.control_points, x):
            row.note += "; WARNING: knotshift's control points differ from these"
        if res.time_limited:
            row.note += f", STOPPED at the {s.slsqp_time_limit:g} s limit (not converged)"
        elif not res.success:
            row.note += f", {res.message}"
        rows.append(row)
    diag["starts_at"] = "knotshift sweep without removal (same control points as (8))"

    # TOPP-RA and COPP on the same spline and grid.
    have_topp = "copp_py" in peers.AVAILABLE or "toppra" in peers.AVAILABLE
    r, worst = choose_grid(points, vmax, amax) if have_topp else (1, math.nan)
    grid = peers.refined_grid(m, r)
    diag["grid_r"], diag["grid_n"], diag["grid_worst"] = r, grid.size, worst
    if "toppra" in peers.AVAILABLE:
        times, res = once(lambda: peers.toppra_plan(points, vmax, amax, grid), s.medium)
        row = Row(M_TOPPRA, res.duration, times)
        row.check = peers.topp_check(res.path, res.gridpoints, res.x, vmax, amax)
        row.note = f"{grid.size:,} grid points ({r} per waypoint interval)"
        rows.append(row)
        times, res = once(
            lambda: peers.toppra_plan(points, vmax, amax, None, "ParametrizeSpline"), s.medium
        )
        row = Row(M_TOPPRA_DEF, res.duration, times)
        row.check = peers.spline_traj_check(res.trajectory, vmax, amax)
        row.note = f"toppra's own grid ({res.gridpoints.size:,} points), spline output"
        rows.append(row)
    else:
        rows.append(Row(M_TOPPRA, skipped=peers.MISSING["toppra"]))
        rows.append(Row(M_TOPPRA_DEF, skipped=peers.MISSING["toppra"]))
    if "copp_py" in peers.AVAILABLE:
        solver: list[float] = []

        def copp_run() -> Any:
            res = peers.copp_plan(points, vmax, amax, grid)
            solver.append(res.solver_time)
            return res

        times, res = once(copp_run, s.fast)
        row = Row(M_COPP, res.duration, times)
        copp_row = row
        row.check = peers.topp_check(res.path, res.gridpoints, res.x, vmax, amax)
        rows.append(row)
    else:
        rows.append(Row(M_COPP, skipped=peers.MISSING["copp_py"]))

    if "ruckig" in peers.AVAILABLE:
        jerk = np.where(ks.check.jerk > 0, ks.check.jerk, np.inf)  # an axis at rest
        times, res = once(lambda: peers.ruckig_plan(points, vmax, amax, jerk), s.medium)
        row = Row(M_RUCKIG, res.duration, times)
        row.check = peers.ruckig_check(res, vmax, amax)
        row.note = f"{m - 1:,} rest-to-rest segments, jerk <= knotshift sweep's peak"
        rows.append(row)
    else:
        rows.append(Row(M_RUCKIG, skipped=peers.MISSING["ruckig"]))

    interleave(jobs, s.rounds)
    if "copp_py" in peers.AVAILABLE:
        copp_row.solver_time = statistics.median(solver[1:] or solver)
        copp_row.note = (
            f"same spline and grid as TOPP-RA; solve alone {fmt_time(copp_row.solver_time)}"
        )
    for r in rows:
        if not r.skipped:
            log(f"  {r.method}: {fmt_time(r.median)} ({len(r.times)} runs)")
    return PathResult(case, (m, d), rows, diag)


# --------------------------------------------------------------------------------------------
# With a jerk bound
# --------------------------------------------------------------------------------------------

M_IP_J = "knotshift interior-point, jmax"
M_KS_J = "knotshift sweep (paper), jmax"
M_IP_NOJ = "knotshift interior-point, no jerk bound"
M_COPP3 = "COPP TOPP3-SOCP (jerk)"
M_COPP3_W = "COPP TOPP3-SOCP, waypoint grid"
M_COPP2_REF = "COPP TOPP2-RA, no jerk bound"
M_RUCKIG_J = "Ruckig, stop at each point, jmax"


@dataclass
class JerkResult:
    case: Case
    shape: tuple[int, int]
    jmax: float
    rows: list[Row]
    diag: dict[str, Any]

    def row(self, method: str) -> Row | None:
        for r in self.rows:
            if r.method == method and not r.skipped:
                return r
        return None


def jerk_bound(key: str) -> tuple[float, float, float]:
    """V, A and the jerk bound J = JERK_FACTOR A^2 / V of a path's bounds."""
    v0, a0 = examples.DEFAULT_BOUNDS[key]
    return float(v0), float(a0), JERK_FACTOR * float(a0) ** 2 / float(v0)


def choose_jerk_grid(
    points: np.ndarray, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray
) -> tuple[int, float, peers.Topp3Result, dict[int, peers.Topp3Result]]:
    """Smallest ``r`` of :data:`JERK_GRID_FACTORS` for which COPP's TOPP3-SOCP motion, densely
    evaluated, is within :data:`GRID_TOL` of all three bounds (else the largest tried); its
    worst ratio, its result with one SOCP iteration more than the timed runs (to show the
    iteration has converged), and every result tried, by ``r``."""
    m = points.shape[0]
    tried: dict[int, peers.Topp3Result] = {}
    worst, r = math.inf, JERK_GRID_FACTORS[0]
    for r in JERK_GRID_FACTORS:
        grid = peers.refined_grid(m, r)
        res = peers.copp3_plan(points, vmax, amax, jmax, grid, iterations=COPP3_ITERATIONS + 1)
        tried[r] = res
        jc = peers.topp3_check(res, vmax, amax, jmax)
        worst = max(jc.check.v_ratio, jc.check.a_ratio, jc.j_ratio)
        if worst <= 1.0 + GRID_TOL or (m - 1) * r * 2 + 1 > JERK_GRID_MAX_POINTS:
            break
    return r, worst, tried[r], tried


def bench_jerk(case: Case, s: Settings, log: Callable[[str], None]) -> JerkResult:
    """One path with the jerk bound of :func:`jerk_bound`: knotshift's two methods with
    ``jmax`` (and the interior-point method without it, for reference), COPP's jerk-limited
    TOPP3-SOCP on the chosen grid and on the waypoint grid, and Ruckig with the same ``jmax``
    stopping at every point; timed in interleaved rounds."""
    points = np.ascontiguousarray(case.make(), dtype=float)
    m, d = points.shape
    v0, a0, j0 = jerk_bound(case.key)
    vmax, amax, jmax = np.full(d, v0), np.full(d, a0), np.full(d, j0)
    rows: list[Row] = []
    diag: dict[str, Any] = {}
    jobs: list[Job] = []

    def once(fn: Callable[[], Any], t: Timing) -> tuple[list[float], Any]:
        gc.collect()
        start = time.perf_counter()
        result = fn()
        first = time.perf_counter() - start
        times: list[float] = []
        if first >= t.single:
            times.append(first)
        else:
            jobs.append(Job(fn, t, times))
        return times, result

    verified = []
    for method, name in ((M_IP_J, "interior-point"), (M_KS_J, "sweep")):
        times, traj = once(
            partial(knotshift.plan, points, vmax, amax, jmax=jmax, method=name), s.fast
        )
        row = Row(method, float(traj.duration), times)
        row.check = peers.bspline_check(traj.knots, traj.control_points, vmax, amax)
        row.j_ratio = float(np.max(row.check.jerk / jmax))
        rep = traj.verify()
        ok = bool(rep.ok) and rep.jerk_ratio <= 1.0 + VERIFY_SLACK
        verified.append((method, ok, rep))
        st = traj.stats
        steps = f"{st.newton_steps} Newton steps, " if name == "interior-point" else ""
        row.note = (
            f"{steps}{st.sweeps} sweeps, {st.knots_removed} knots removed; verify(): "
            f"{'ok' if rep.ok else 'NOT ok ' + '; '.join(rep.problems)}, ratios v "
            f"{rep.velocity_ratio:.9f}, a {rep.acceleration_ratio:.9f}, j {rep.jerk_ratio:.9f}"
        )
        rows.append(row)
    diag["verified"] = verified
    ref = knotshift.plan(points, vmax, amax, method="interior-point")
    row = Row(M_IP_NOJ, float(ref.duration))
    row.check = peers.bspline_check(ref.knots, ref.control_points, vmax, amax)
    row.j_ratio = float(np.max(row.check.jerk / jmax))
    row.note = "the headline's plan (timed there); its jerk over J shows that J binds"
    rows.append(row)

    if "copp_py" in peers.AVAILABLE:
        r, worst, conv, tried = choose_jerk_grid(points, vmax, amax, jmax)
        diag["grid_r"], diag["grid_worst"] = r, worst
        diag["iterations"] = conv.durations
        variants = [(M_COPP3, r)] + ([(M_COPP3_W, 1)] if r != 1 else [])
        for method, rr in variants:
            grid = peers.refined_grid(m, rr)
            stages: list[list[float]] = []

            def copp3_run(grid: np.ndarray = grid, stages: list = stages) -> Any:
                res = peers.copp3_plan(points, vmax, amax, jmax, grid, COPP3_ITERATIONS)
                stages.append(res.stage_times)
                return res

            times, res = once(copp3_run, s.medium)
            row = Row(method, res.duration, times)
            jc = peers.topp3_check(res, vmax, amax, jmax)
            row.check, row.j_ratio, row.j_nodes = jc.check, jc.j_ratio, jc.j_ratio_nodes
            row.note = (
                f"{grid.size:,} grid points ({rr} per waypoint interval); "
                f"{COPP3_ITERATIONS} SOCPs: T {', '.join(f'{t:.4f}' for t in res.durations)} s"
            )
            if method == M_COPP3:
                it = conv.durations
                row.note += f" (a third: {it[-1]:.4f} s, {abs(it[-1] - it[-2]) / it[-2]:.1e} rel.)"
                diag["topp2"] = res.topp2_duration
                diag["copp3_r1"] = tried.get(1)
            row.solver_time = None
            diag[f"stages {method}"] = stages
            rows.append(row)
        ref2 = Row(M_COPP2_REF, diag["topp2"])
        ref2.note = (
            "TOPP2-RA step of the COPP TOPP3 row (same spline and grid), without the jerk "
            "bound; not timed on its own"
        )
        rows.append(ref2)
    else:
        rows.append(Row(M_COPP3, skipped=peers.MISSING["copp_py"]))

    if "ruckig" in peers.AVAILABLE:
        times, res = once(partial(peers.ruckig_plan, points, vmax, amax, jmax), s.medium)
        row = Row(M_RUCKIG_J, res.duration, times)
        row.check = peers.ruckig_check(res, vmax, amax)
        row.j_ratio = float(np.max(row.check.jerk / jmax))
        row.note = f"{m - 1:,} rest-to-rest segments, jerk from its profiles"
        rows.append(row)
    else:
        rows.append(Row(M_RUCKIG_J, skipped=peers.MISSING["ruckig"]))

    interleave(jobs, s.rounds)
    for row in rows:
        key = f"stages {row.method}"
        if key in diag and diag[key]:
            st = diag[key][1:] or diag[key]  # the first call is the result's, untimed
            to_first = statistics.median(x[1] for x in st)
            row.solver_time = to_first
            row.note += f"; to the first SOCP {fmt_time(to_first)}"
    for row in rows:
        if not row.skipped and row.times:
            log(f"  {row.method}: {fmt_time(row.median)} ({len(row.times)} runs)")
    return JerkResult(case, (m, d), j0, rows, diag)


def copp3_row(jr: JerkResult) -> Row | None:
    return jr.row(M_COPP3)


def jerk_target_cell(jr: JerkResult) -> tuple[bool | None, str]:
    """Whether the interior-point result with jmax is within 2% of COPP's jerk-limited
    duration at a hundredth of its planning time, and the numbers."""
    ip, cp = jr.row(M_IP_J), copp3_row(jr)
    if ip is None or cp is None:
        return None, "-"
    dur = ip.duration / cp.duration
    speed = cp.median / ip.median
    ok_d, ok_t = dur <= JERK_DURATION_TARGET, speed >= JERK_SPEEDUP
    text = (
        f"T_ip / T_COPP {dur:.4f} ({'within' if ok_d else 'NOT within'} "
        f"{JERK_DURATION_TARGET - 1:.0%}), COPP time / ip time {fmt_x(speed)} "
        f"({'>=' if ok_t else 'below'} {JERK_SPEEDUP:g}x"
    )
    if cp.solver_time:
        text += f"; COPP up to its first SOCP {fmt_x(cp.solver_time / ip.median)}"
    w = jr.row(M_COPP3_W)
    if w is not None:
        text += (
            f"; COPP on the waypoint grid: T_ip / T {ip.duration / w.duration:.4f}, time "
            f"{fmt_x(w.median / ip.median)}"
        )
    return ok_d and ok_t, text + ")"


JERK_HEADERS = [
    "path",
    "points",
    "J",
    "T interior-point",
    "T sweep (paper)",
    "T COPP TOPP3",
    "T Ruckig (stops)",
    "interior-point / COPP",
    "sweep / COPP",
    "Ruckig / COPP",
    "plan: interior-point",
    "sweep",
    "COPP TOPP3",
    "Ruckig",
    "COPP / interior-point time",
    "target: 2% at 1/100 of the time",
]


def jerk_cells(jr: JerkResult) -> list[str]:
    ip, ks, cp, rk = (jr.row(m) for m in (M_IP_J, M_KS_J, M_COPP3, M_RUCKIG_J))

    def dur(r: Row | None) -> str:
        return "-" if r is None else f"{r.duration:.3f} s"

    def over(r: Row | None) -> str:
        return "-" if r is None or cp is None else f"{r.duration / cp.duration:.4f}"

    ok, _ = jerk_target_cell(jr)
    return [
        jr.case.label,
        f"{jr.shape[0]:,} x {jr.shape[1]}",
        f"{jr.jmax:g}",
        dur(ip),
        dur(ks),
        dur(cp),
        dur(rk),
        over(ip),
        over(ks),
        over(rk),
        fmt_time(ip.median if ip else None),
        fmt_time(ks.median if ks else None),
        fmt_time(cp.median if cp else None),
        fmt_time(rk.median if rk else None),
        "-" if cp is None or ip is None else fmt_x(cp.median / ip.median),
        "-" if ok is None else _status(ok),
    ]


JERK_FULL_HEADERS = [
    "method",
    "T [s]",
    "T / COPP TOPP3",
    "planning time",
    "runs",
    "max|v|/V",
    "max|a|/A",
    "max|j|/J",
    "max|j|/J at grid nodes",
    "class",
    "notes",
]
JERK_FULL_LEFT = {0, 9, 10}


def jerk_full_cells(jr: JerkResult, r: Row) -> list[str]:
    if r.skipped:
        return [r.method, *["-"] * 9, r.skipped]
    cp = copp3_row(jr)
    ck = r.check
    return [
        r.method,
        f"{r.duration:.4f}",
        "-" if cp is None else f"{r.duration / cp.duration:.4f}",
        fmt_time(r.median),
        str(len(r.times)),
        "-" if ck is None else ratio_cell(ck.v_ratio),
        "-" if ck is None else ratio_cell(ck.a_ratio),
        "-" if r.j_ratio is None else ratio_cell(r.j_ratio),
        "-" if r.j_nodes is None else ratio_cell(r.j_nodes),
        class_cell(ck),
        r.note
        + ("" if ck is None or ck.at_rest else f"; NOT at rest at an end ({ck.v_end:.2g} V)"),
    ]


def jerk_targets(jerk: list[JerkResult]) -> list[tuple[str, str, str, str]]:
    """Issue 6's jerk target and the verification of every knotshift jerk result: (target,
    where it stands, met?, in short)."""
    if not jerk:
        return []
    out = []
    cells, all_ok, any_m = [], True, False
    durs, speeds = [], []
    for jr in jerk:
        ok, text = jerk_target_cell(jr)
        if ok is None:
            continue
        any_m = True
        all_ok = all_ok and ok
        cells.append(f"{jr.case.label}: {text}: {_status(ok)}")
        ip, cp = jr.row(M_IP_J), copp3_row(jr)
        durs.append((ip.duration / cp.duration, jr.case.label))
        speeds.append((cp.median / ip.median, jr.case.label))
    if any_m:
        (dmax, dl), (smin, sl), (smax, su) = max(durs), min(speeds), max(speeds)
        met_n = sum(1 for jr in jerk if jerk_target_cell(jr)[0])
        short = (
            f"met on {met_n} of {len(cells)} paths; T_ip / T_COPP at most {dmax:.4f} ({dl}); "
            f"COPP time / ip time {fmt_x(smin)} ({sl}) to {fmt_x(smax)} ({su})"
        )
        out.append(
            (
                f"interior-point with a jerk bound (J = {JERK_FACTOR:g} A^2 / V): duration within "
                f"{JERK_DURATION_TARGET - 1:.0%} of COPP's jerk-limited result (TOPP3-SOCP) at a "
                f"hundredth of its planning time (T_ip / T_COPP <= {JERK_DURATION_TARGET:g} and "
                f"COPP time / ip time >= {JERK_SPEEDUP:g}, medians), per path",
                "; ".join(cells),
                _status(all_ok),
                short,
            )
        )
    cells, ok_all, worst = [], True, 0.0
    for jr in jerk:
        for method, ok, rep in jr.diag["verified"]:
            ok_all = ok_all and ok
            worst = max(worst, rep.jerk_ratio)
            if not ok:
                cells.append(f"{jr.case.label} {method}: {rep.problems} j {rep.jerk_ratio:.12f}")
    n = sum(len(jr.diag["verified"]) for jr in jerk)
    out.append(
        (
            f"knotshift with jmax (both methods): every result passes traj.verify() (ok, "
            f"jerk_ratio <= 1 + {VERIFY_SLACK:g})",
            f"{n} results, largest jerk_ratio {worst:.12f}"
            + ("; " + "; ".join(cells) if cells else ""),
            _status(ok_all),
            f"{n} results, largest jerk_ratio {worst:.12f}",
        )
    )
    return out


# --------------------------------------------------------------------------------------------
# Scaling
# --------------------------------------------------------------------------------------------


@dataclass
class ScaleRow:
    path: str
    method: str
    n: int
    median: float
    runs: int
    duration: float
    sweeps: int | None = None
    evals: int | None = None
    removed: int | None = None
    peak: float | None = None
    newton: int | None = None  # interior-point: Newton steps

    @property
    def per_sweep(self) -> float | None:
        return None if not self.sweeps else self.median / self.sweeps


def bench_scaling(s: Settings, log: Callable[[str], None]) -> list[ScaleRow]:
    out: list[ScaleRow] = []
    for key, label, make in SCALING_PATHS:
        for n in SCALING_SIZES:
            points = np.ascontiguousarray(make(n), dtype=float)
            d = points.shape[1]
            v0, a0 = examples.DEFAULT_BOUNDS[key]
            vmax, amax = np.full(d, float(v0)), np.full(d, float(a0))
            for method in (M_IP, M_KS, M_KS_NR):
                run = scaling_call(key, n, method)
                times, traj = measure(run, s.scaling)
                st = traj.stats
                is_ip = method == M_IP
                out.append(
                    ScaleRow(
                        label,
                        method,
                        n,
                        statistics.median(times),
                        len(times),
                        float(traj.duration),
                        None if is_ip else st.sweeps,  # its sweeps only polish
                        st.constraint_evaluations,
                        st.knots_removed,
                        peak_in_subprocess(key, n, method),
                        st.newton_steps if is_ip else None,
                    )
                )
                log(f"  {label} {n:>7,} {method}: {fmt_time(out[-1].median)}")
            grid = peers.refined_grid(n, 1)
            for method, mod, planner in (
                (M_COPP, "copp_py", peers.copp_plan),
                (M_TOPPRA, "toppra", peers.toppra_plan),
            ):
                if mod not in peers.AVAILABLE:
                    continue
                run_peer = partial(planner, points, vmax, amax, grid)
                times, res = measure(run_peer, s.scaling)
                out.append(
                    ScaleRow(
                        label,
                        method,
                        n,
                        statistics.median(times),
                        len(times),
                        res.duration,
                        peak=peak_in_subprocess(key, n, method),
                    )
                )
                log(f"  {label} {n:>7,} {method}: {fmt_time(out[-1].median)}")
    return out


@dataclass
class CountRow:
    """One curve sampled with ``n`` points: durations, and the interior-point planning time."""

    path: str
    n: int
    ip: float
    sweep: float
    topp: float | None
    topp_method: str
    grid_r: int
    newton: int
    at_floor: int
    intervals: int
    ip_time: float | None = None
    ip_runs: int = 0


def bench_counts(s: Settings, log: Callable[[str], None]) -> list[CountRow]:
    """Interior-point (and sweep) duration against TOPP-RA's on the spline through the same
    points, for the point counts of each curve of :data:`COUNT_PATHS`, and the interior-point
    planning time (median, :attr:`Settings.fast` runs)."""
    out: list[CountRow] = []
    have_copp = "copp_py" in peers.AVAILABLE
    have_topp = have_copp or "toppra" in peers.AVAILABLE
    for key, label, make, sizes in COUNT_PATHS:
        for n in sizes:
            points = np.ascontiguousarray(make(n), dtype=float)
            d = points.shape[1]
            v0, a0 = examples.DEFAULT_BOUNDS[key]
            vmax, amax = np.full(d, float(v0)), np.full(d, float(a0))
            times, traj_ip = measure(
                partial(knotshift.plan, points, vmax, amax, method="interior-point"), s.fast
            )
            traj_sw = knotshift.plan(points, vmax, amax, method="sweep")
            topp, r = None, 1
            if have_topp:
                r, _ = choose_grid(points, vmax, amax)
                grid = peers.refined_grid(n, r)
                planner = peers.copp_plan if have_copp else peers.toppra_plan
                topp = planner(points, vmax, amax, grid).duration
            h = np.diff(traj_ip.knots)[3:-3]
            out.append(
                CountRow(
                    label,
                    n,
                    float(traj_ip.duration),
                    float(traj_sw.duration),
                    topp,
                    M_COPP if have_copp else M_TOPPRA,
                    r,
                    traj_ip.stats.newton_steps,
                    int(np.sum(h <= ETA * (1 + 1e-9))),
                    int(h.size),
                    statistics.median(times),
                    len(times),
                )
            )
            log(f"  {label} {n:>6,} points: interior-point {out[-1].ip:.4f} s, TOPP {topp}")
    return out


def count_table(rows: list[CountRow]) -> tuple[list[str], list[list[str]]]:
    headers = [
        "path",
        "points",
        "T interior-point [s]",
        "T sweep [s]",
        "T TOPP-RA [s]",
        "interior-point / TOPP-RA",
        "sweep / TOPP-RA",
        "interior-point / TOPP-RA at the most points",
        "Newton steps",
        "intervals at eta",
        "plan: interior-point",
    ]
    body = []
    for r in rows:
        dense = max((c for c in rows if c.path == r.path), key=lambda c: c.n)
        body.append(
            [
                r.path,
                f"{r.n:,}",
                f"{r.ip:.4f}",
                f"{r.sweep:.4f}",
                "-" if r.topp is None else f"{r.topp:.4f}",
                "-" if r.topp is None else f"{r.ip / r.topp:.4f}",
                "-" if r.topp is None else f"{r.sweep / r.topp:.4f}",
                "-" if dense.topp is None else f"{r.ip / dense.topp:.4f}",
                str(r.newton),
                f"{r.at_floor:,} of {r.intervals:,}",
                fmt_time(r.ip_time),
            ]
        )
    return headers, body


# --------------------------------------------------------------------------------------------
# A programmed polyline resampled (knotshift.resample)
# --------------------------------------------------------------------------------------------


@dataclass
class ResampleRow:
    key: str  # bounds key (examples.DEFAULT_BOUNDS)
    path: str
    count: int | None  # asked of knotshift.resample; None: the points as given
    n: int  # points planned
    duration: float
    at_floor: int
    intervals: int
    removed: int
    contour_error: float
    median: float
    runs: int
    resample_time: float | None
    topp: float | None  # TOPP-RA (COPP) on the spline through the programmed points


def curve_samples(traj: Any, per_span: int = 32, least: int = 20_001) -> np.ndarray:
    """Positions of a planned motion: ``per_span`` samples per knot span and at least
    ``least`` evenly in time."""
    k = np.unique(traj.knots)
    t = (k[:-1, None] + np.diff(k)[:, None] * np.linspace(0, 1, per_span, endpoint=False)).ravel()
    t = np.union1d(np.append(t, k[-1]), np.linspace(0.0, traj.duration, least))
    return np.asarray(traj(t))


def bench_resample(
    s: Settings, log: Callable[[str], None], results: list[PathResult]
) -> list[ResampleRow]:
    """:data:`RESAMPLE_CASES`: the polyline as given and resampled by ``knotshift.resample`` to
    fewer or more points, each planned by ``knotshift.plan`` (defaults: interior-point), its
    duration, the contour error against the programmed polyline and the planning time."""
    out: list[ResampleRow] = []
    have_copp = "copp_py" in peers.AVAILABLE
    for key, label, make, counts in RESAMPLE_CASES:
        poly = np.ascontiguousarray(make(), dtype=float)
        d = poly.shape[1]
        v0, a0 = examples.DEFAULT_BOUNDS[key]
        vmax, amax = np.full(d, float(v0)), np.full(d, float(a0))
        topp = None
        same = next((pr for pr in results if pr.case.key == key and pr.shape == poly.shape), None)
        if same is not None and topp_duration(same):
            topp = topp_duration(same)  # the headline's: the same points, the same run
        elif have_copp and poly.shape[0] >= 10:
            r, _ = choose_grid(poly, vmax, amax)
            topp = peers.copp_plan(poly, vmax, amax, peers.refined_grid(poly.shape[0], r)).duration
        for count in counts:
            rs_time = None
            if count is None:
                pts = poly
            else:
                rs_times, pts = measure(partial(knotshift.resample, poly, count), s.fast)
                rs_time = statistics.median(rs_times)
            pts = np.ascontiguousarray(pts, dtype=float)
            times, traj = measure(partial(knotshift.plan, pts, vmax, amax), s.fast)
            h = np.diff(traj.knots)[3:-3]
            err = peers.polyline_hausdorff(curve_samples(traj), poly)
            out.append(
                ResampleRow(
                    key,
                    label,
                    count,
                    pts.shape[0],
                    float(traj.duration),
                    int(np.sum(h <= ETA * (1 + 1e-9))),
                    int(h.size),
                    traj.stats.knots_removed,
                    err,
                    statistics.median(times),
                    len(times),
                    rs_time,
                    topp,
                )
            )
            log(f"  {label} {pts.shape[0]:>6,} points: T {traj.duration:.4f} s, error {err:.3g}")
    return out


def resample_table(rows: list[ResampleRow]) -> tuple[list[str], list[list[str]]]:
    headers = [
        "polyline",
        "points planned",
        "T [s]",
        "T / TOPP-RA (programmed points)",
        "eta floor (M + 1) eta [s]",
        "intervals at eta",
        "knots removed",
        "contour error",
        "plan",
        "runs",
        "resample",
    ]
    body = []
    for r in rows:
        body.append(
            [
                r.path,
                f"{r.n:,} (as given)" if r.count is None else f"{r.n:,}",
                f"{r.duration:.4f}",
                "-" if r.topp is None else f"{r.duration / r.topp:.4f}",
                f"{(r.n + 1) * ETA:.3f}",
                f"{r.at_floor:,} of {r.intervals:,}",
                f"{r.removed:,}",
                f"{r.contour_error:.3g}",
                fmt_time(r.median),
                str(r.runs),
                fmt_time(r.resample_time),
            ]
        )
    return headers, body


def fit_exponent(ns: list[int], ts: list[float]) -> float:
    """Least-squares slope of log(time) against log(points)."""
    return float(np.polyfit(np.log(ns), np.log(ts), 1)[0])


# --------------------------------------------------------------------------------------------
# Formatting
# --------------------------------------------------------------------------------------------


def fmt_time(sec: float | None) -> str:
    if sec is None:
        return "-"
    if sec < 1e-3:
        return f"{sec * 1e6:.1f} us"
    if sec < 1.0:
        return f"{sec * 1e3:.2f} ms"
    return f"{sec:.2f} s"


def fmt_bytes(b: float | None) -> str:
    if b is None:
        return "-"
    return f"{b / 2**20:.1f} MiB"


def fmt_ratio(r: float | None, digits: int = 2) -> str:
    return "-" if r is None or not math.isfinite(r) else f"{r:.{digits}f}"


def fmt_x(r: float | None) -> str:
    if r is None or not math.isfinite(r):
        return "-"
    return f"{r:,.0f}x" if r >= 10 else f"{r:.2g}x"


def ratio_cell(r: float) -> str:
    return f"{r:.4f}" if r < 1e3 else f"{r:.3g}"


def class_cell(ck: peers.Check | None) -> str:
    if ck is None:
        return "-"
    cls = ck.cls()
    if cls == "C2":
        return "C2"
    what = "a" if cls == "C1" else "v"
    jump = ck.a_jump if cls == "C1" else ck.v_jump
    return f"{cls} ({what} jumps {jump:.2f} x bound)"


def topp_duration(pr: PathResult) -> float | None:
    for method in (M_TOPPRA, M_COPP):
        r = pr.row(method)
        if r is not None and r.duration is not None:
            return r.duration
    return None


def slsqp_rows(pr: PathResult) -> list[Row]:
    """The SLSQP rows that ran (either start)."""
    return [r for r in (pr.row(M_SLSQP_U), pr.row(M_SLSQP_K)) if r is not None]


def slsqp_best(pr: PathResult, converged_only: bool = False) -> float | None:
    """The shorter SLSQP duration of the two starts (only those that converged, if asked)."""
    ds = [r.duration for r in slsqp_rows(pr) if r.converged or not converged_only]
    return min(ds) if ds else None


def slsqp_time(pr: PathResult) -> float | None:
    """SLSQP's planning time: the faster of its two starts' medians."""
    ts = [r.median for r in slsqp_rows(pr) if r.median is not None]
    return min(ts) if ts else None


FULL_HEADERS = [
    "method",
    "T [s]",
    "T / TOPP-RA",
    "T / SLSQP (8)",
    "planning time",
    "runs",
    "max|v|/V",
    "max|a|/A",
    "class",
    "notes",
]
FULL_LEFT = {0, 8, 9}


def full_cells(pr: PathResult, r: Row) -> list[str]:
    if r.skipped:
        return [r.method, "-", "-", "-", "-", "-", "-", "-", "-", r.skipped]
    bound = topp_duration(pr)
    best = slsqp_best(pr)
    ck = r.check
    return [
        r.method,
        f"{r.duration:.4f}",
        "-" if bound is None else f"{r.duration / bound:.4f}",
        "-" if best is None else f"{r.duration / best:.5f}",
        fmt_time(r.median),
        str(len(r.times)),
        "-" if ck is None else ratio_cell(ck.v_ratio),
        "-" if ck is None else ratio_cell(ck.a_ratio),
        class_cell(ck),
        r.note
        + ("" if ck is None or ck.at_rest else f"; NOT at rest at an end ({ck.v_end:.2g} V)"),
    ]


def text_table(headers: list[str], body: list[list[str]], left: set[int]) -> str:
    widths = [max(len(line[c]) for line in [headers, *body]) for c in range(len(headers))]

    def line(values: list[str]) -> str:
        cells = (
            v.ljust(w) if c in left else v.rjust(w) for c, (v, w) in enumerate(zip(values, widths))
        )
        return "  ".join(cells).rstrip()

    return "\n".join([line(headers), "  ".join("-" * w for w in widths), *map(line, body)])


def md_table(headers: list[str], body: list[list[str]], left: set[int]) -> str:
    align = [":---" if c in left else "---:" for c in range(len(headers))]
    head = [h.replace("|", "\\|") for h in headers]
    out = ["| " + " | ".join(head) + " |", "| " + " | ".join(align) + " |"]
    out += ["| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in body]
    return "\n".join(out)


HEAD_HEADERS = [
    "path",
    "points",
    "T interior-point",
    "T sweep (paper)",
    "T TOPP-RA",
    "interior-point / TOPP-RA",
    "sweep / TOPP-RA",
    "interior-point / SLSQP (8)",
    "sweep / SLSQP (8)",
    "plan: interior-point",
    "sweep",
    "NumPy ref. (sweep)",
    "TOPP-RA",
    "COPP",
    "SLSQP (8)",
]
#: Headline columns of the left-aligned text.
HEAD_LEFT = {0, 1}


def head_cells(pr: PathResult) -> list[str]:
    ip, ks, ref = pr.row(M_IP), pr.row(M_KS), pr.row(M_REF)
    tra, cop = pr.row(M_TOPPRA), pr.row(M_COPP)
    bound = topp_duration(pr)
    best = slsqp_best(pr)
    assert ip is not None and ks is not None

    def over(t: float, b: float | None, digits: int) -> str:
        return "-" if b is None else f"{t / b:.{digits}f}"

    return [
        pr.case.label,
        f"{pr.shape[0]:,} x {pr.shape[1]}",
        f"{ip.duration:.3f} s",
        f"{ks.duration:.3f} s",
        "-" if bound is None else f"{bound:.3f} s",
        over(ip.duration, bound, 4),
        over(ks.duration, bound, 4),
        over(ip.duration, best, 5),
        over(ks.duration, best, 5),
        fmt_time(ip.median),
        fmt_time(ks.median),
        fmt_time(ref.median if ref else None),
        fmt_time(tra.median if tra else None),
        fmt_time(cop.median if cop else None),
        fmt_time(slsqp_time(pr)),
    ]


# --------------------------------------------------------------------------------------------
# Targets and observations
# --------------------------------------------------------------------------------------------


def _status(ok: bool) -> str:
    return "met" if ok else "NOT met"


def resample_note(pr: PathResult, resample: list[ResampleRow] | None) -> str:
    """What thinning the programmed points with knotshift.resample does to a path on the eta
    floor (from the resampling rows of this run), or nothing."""
    rows = [r for r in resample or [] if r.key == pr.case.key and r.count is not None]
    pick = next((r for r in rows if r.count == RESAMPLE_NOTE_COUNT), None)
    if pick is None or not topp_duration(pr):
        return ""
    bound = topp_duration(pr)
    others = ", ".join(
        f"{r.n:,}: {r.duration:.3f} s ({r.duration / bound:.4f}, {r.contour_error:.2g})"
        for r in rows
        if r is not pick
    )
    return (
        f"; thinning the programmed points with knotshift.resample removes the floor: "
        f"resampled to {pick.n:,} points, T = {pick.duration:.3f} s, T / TOPP-RA "
        f"{pick.duration / bound:.4f}, contour error {pick.contour_error:.3f} (units of the "
        f"points) against the programmed polyline, {pick.at_floor:,} intervals at eta "
        f"(other counts, T, T / TOPP-RA, contour error: {others}); the target is on the "
        "programmed points, so it stays NOT met"
    )


def ip_targets(
    results: list[PathResult], resample: list[ResampleRow] | None = None
) -> list[tuple[str, str, str, str]]:
    """Issue 6's targets of the interior-point method: (target, where it stands, met?, where it
    stands in short: the worst case)."""
    out = []
    # Duration against SLSQP on (8), where SLSQP converged.
    cells, ok, without, shorter, worst_s = [], True, [], [], []
    for pr in results:
        ip, best = pr.row(M_IP), slsqp_best(pr, converged_only=True)
        for r in slsqp_rows(pr):
            if not r.converged and r.duration < ip.duration * (1 - IP_SLSQP_SLACK):
                ck = r.check
                worst = "" if ck is None else f", max bound ratio {max(ck.v_ratio, ck.a_ratio):.6f}"
                shorter.append(
                    f"{pr.case.label} {r.method} {r.duration:.4f} s (T_ip / that "
                    f"{ip.duration / r.duration:.5f}{worst})"
                )
        if best is None:
            if slsqp_rows(pr):
                without.append(pr.case.label)
            continue
        ratio = ip.duration / best
        ok = ok and ip.duration <= best * (1 + IP_SLSQP_SLACK)
        cells.append(f"{pr.case.label} {ratio:.5f}")
        worst_s.append((ratio, pr.case.label))
    if cells:
        text = ", ".join(cells)
        r, lab = max(worst_s)
        short = f"largest T_ip / T_SLSQP {r:.5f} ({lab}, {len(cells)} paths)"
        if shorter:
            short += "; a non-converged SLSQP run stopped shorter: " + shorter[0]
        if without:
            text += f" (no SLSQP run converged on: {', '.join(without)})"
        if shorter:
            text += (
                "; SLSQP runs that did not converge (time limit or line-search failure) but "
                "stopped shorter than the interior-point result: " + "; ".join(shorter)
            )
        out.append(
            (
                "interior-point: duration no more than SLSQP's on problem (8) on every path "
                f"where SLSQP converges (T_ip <= T_SLSQP (1 + {IP_SLSQP_SLACK:g}); "
                "T_ip / T_SLSQP, the shorter of SLSQP's two starts)",
                text,
                _status(ok),
                short,
            )
        )
    # Duration against TOPP-RA on the smooth paths.
    smooth = [pr for pr in results if pr.case.smooth and topp_duration(pr)]
    if smooth:
        cells, ok, why = [], True, []
        for pr in smooth:
            ip = pr.row(M_IP)
            ratio = ip.duration / topp_duration(pr)
            ok = ok and ratio <= IP_TOPP_TARGET
            cells.append(f"{pr.case.label} {ratio:.4f}")
            if ratio > IP_TOPP_TARGET:
                n_int, _, at_floor = pr.diag["pattern_ip"]
                floor = pr.diag["eta_floor"]
                if ip.duration <= floor * (1 + 1e-3):
                    why.append(
                        f"{pr.case.label} sits on the eta floor: T = {ip.duration:.3f} s >= "
                        f"(M + 1) eta = {floor:.3f} s with {at_floor:,} of its {n_int:,} "
                        f"intervals at eta = {ETA:g} s, whatever the optimiser; TOPP-RA's "
                        f"{topp_duration(pr):.3f} s is below that floor"
                        + resample_note(pr, resample)
                    )
                else:
                    why.append(
                        f"{pr.case.label}: T = {ip.duration:.3f} s, above the eta floor "
                        f"{floor:.3f} s ({at_floor:,} of {n_int:,} intervals at eta)"
                    )
        text = ", ".join(cells) + ("; " + "; ".join(why) if why else "")
        ratios = sorted(
            ((pr.row(M_IP).duration / topp_duration(pr), pr.case.label) for pr in smooth),
            reverse=True,
        )
        above = [f"{lab} {r:.4f}" for r, lab in ratios if r > IP_TOPP_TARGET]
        above_keys = {
            pr.case.key
            for pr in smooth
            if pr.row(M_IP).duration / topp_duration(pr) > IP_TOPP_TARGET
        }
        inside = [(r, lab) for r, lab in ratios if r <= IP_TOPP_TARGET]
        short = ", ".join(above) + (" (the eta floor)" if why and above else "")
        thin = [
            r
            for r in resample or []
            if r.count == RESAMPLE_NOTE_COUNT and r.topp and r.key in above_keys
        ]
        if thin:
            r = thin[0]
            short += (
                f"; resampled by knotshift.resample to {r.n:,} points: {r.duration:.3f} s, "
                f"{r.duration / r.topp:.4f} (contour error {r.contour_error:.3f})"
            )
        if inside:
            r, lab = inside[0]
            short += ("; " if above else "") + (
                f"the other {len(inside)} smooth paths at most {r:.4f} ({lab})"
            )
        out.append(
            (
                f"interior-point: duration within {IP_TOPP_TARGET - 1:.0%} of TOPP-RA's on "
                "every smooth path (T_ip / T_TOPP-RA)",
                text,
                _status(ok),
                short,
            )
        )
    # Planning time against COPP at 1,000 points.
    if "copp_py" in peers.AVAILABLE:
        cells, ok, any_big, short_c = [], True, False, []
        for pr in results:
            ip, cp = pr.row(M_IP), pr.row(M_COPP)
            if cp is None or pr.shape[0] != IP_TIME_POINTS:
                continue
            any_big = True
            ok = ok and ip.median < cp.median
            cells.append(
                f"{pr.case.label}: interior-point {fmt_time(ip.median)}, COPP "
                f"{fmt_time(cp.median)} (COPP solve alone {fmt_time(cp.solver_time)}); "
                f"interior-point / COPP {ip.median / cp.median:.2f}"
            )
            short_c.append(f"{pr.case.label} {fmt_time(ip.median)} against {fmt_time(cp.median)}")
        out.append(
            (
                f"interior-point: planning time below COPP's (TOPP-RA) on the same path at "
                f"{IP_TIME_POINTS:,} points (medians)",
                "; ".join(cells) if cells else "-",
                _status(ok) if any_big else "not measured",
                ", ".join(short_c) or "-",
            )
        )
        cells = []
        for pr in results:
            ip, cp = pr.row(M_IP), pr.row(M_COPP)
            if cp is not None and pr.shape[0] != IP_TIME_POINTS:
                cells.append(f"{pr.case.label} {ip.median / cp.median:.2f}")
        if cells:
            out.append(
                (
                    "(the same on the other paths: interior-point time / COPP time, < 1: "
                    "interior-point faster)",
                    ", ".join(cells),
                    "for reference",
                    "",
                )
            )
    # Planning time against SLSQP.
    cells, ok, worst_t = [], True, []
    for pr in results:
        ip, t = pr.row(M_IP), slsqp_time(pr)
        if t is None:
            continue
        ok = ok and t >= IP_SLSQP_SPEEDUP * ip.median
        cells.append(f"{pr.case.label} {fmt_x(t / ip.median)}")
        worst_t.append((t / ip.median, pr.case.label))
    if cells:
        r, lab = min(worst_t)
        out.append(
            (
                f"interior-point: planning time at least {IP_SLSQP_SPEEDUP:g}x below SLSQP's "
                "(SLSQP time / interior-point time; SLSQP: the faster of its two starts' "
                "medians)",
                ", ".join(cells),
                _status(ok),
                f"smallest {fmt_x(r)} ({lab})",
            )
        )
    return out


def targets(
    results: list[PathResult],
    scale: list[ScaleRow],
    jerk: list[JerkResult] | None = None,
    resample: list[ResampleRow] | None = None,
) -> list[tuple[str, str, str]]:
    """(target, where it stands, met?) rows: issue 6's for the interior-point method (with the
    jerk bound among them), then the earlier ones of the sweep."""
    out = [t[:3] for t in ip_targets(results, resample)]
    out += [t[:3] for t in jerk_targets(jerk or [])]
    if jerk:
        cells = []
        for jr in jerk:
            cp = copp3_row(jr)
            if cp is not None:
                cells.append(
                    f"{jr.case.label} {cp.j_ratio:.4f} (at the grid nodes {cp.j_nodes:.4f}; "
                    f"v {cp.check.v_ratio:.4f}, a {cp.check.a_ratio:.4f})"
                )
        if cells:
            out.append(
                (
                    "(COPP's jerk-limited motion against its bounds by dense evaluation: "
                    "largest |j|/J, COPP imposes the jerk at its grid nodes only)",
                    ", ".join(cells),
                    "for reference",
                )
            )

    def speed(pr: PathResult, method: str, other: str) -> float | None:
        ks, r = pr.row(method), pr.row(other)
        if ks is None or r is None or r.median is None:
            return None
        return r.median / ks.median

    big = [pr for pr in results if pr.shape[0] >= 100]
    sp = [(pr.case.label, speed(pr, M_KS, M_REF)) for pr in big]
    known = [v for _, v in sp if v is not None]
    out.append(
        (
            "sweep: Rust core >= 100x faster than the NumPy reference (its sweep) on every path "
            "of 100+ points",
            ", ".join(f"{lab} {fmt_x(v)}" for lab, v in sp),
            "not measured" if not known else _status(len(known) == len(sp) and min(known) >= 100),
        )
    )
    if "toppra" in peers.AVAILABLE:
        sp = [(pr.case.label, pr.shape[0], speed(pr, M_KS, M_TOPPRA)) for pr in results]
        faster = all(v is not None and v > 1 for _, _, v in sp)
        small = [v for _, m, v in sp if m <= 1000 and v is not None]
        out.append(
            (
                "sweep: planning faster than TOPP-RA (toppra) on every path (toppra time / sweep "
                "time)",
                ", ".join(f"{lab} {fmt_x(v)}" for lab, _, v in sp),
                _status(faster),
            )
        )
        out.append(
            (
                "sweep: ... by at least 10x on paths of up to 1,000 points",
                f"smallest: {fmt_x(min(small))}" if small else "-",
                _status(bool(small) and min(small) >= 10),
            )
        )
        sp_ip = [(pr.case.label, speed(pr, M_IP, M_TOPPRA)) for pr in results]
        out.append(
            (
                "(interior-point against TOPP-RA (toppra), stated: toppra time / interior-point "
                "time, < 1x: toppra is faster)",
                ", ".join(f"{lab} {fmt_x(v)}" for lab, v in sp_ip),
                "for reference",
            )
        )
        sp_def = [speed(pr, M_KS, M_TOPPRA_DEF) for pr in results]
        out.append(
            (
                "(sweep against toppra with its own defaults: auto grid, spline output)",
                ", ".join(f"{pr.case.label} {fmt_x(v)}" for pr, v in zip(results, sp_def)),
                "for reference",
            )
        )
    if "copp_py" in peers.AVAILABLE:
        cells = []
        for pr in results:
            ks, cp = pr.row(M_KS), pr.row(M_COPP)
            if ks is None or cp is None:
                continue
            cells.append(
                f"{pr.case.label} {fmt_x(cp.median / ks.median)}"
                f" (solve alone {fmt_x(cp.solver_time / ks.median)})"
            )
        out.append(
            (
                "sweep: planning time against COPP (copp-py), stated: COPP time / sweep time "
                "(< 1x: COPP is faster)",
                ", ".join(cells),
                "stated",
            )
        )
    smooth = [pr for pr in results if pr.case.smooth and topp_duration(pr)]
    cells, ok = [], True
    for pr in smooth:
        ks = pr.row(M_KS)
        ratio = ks.duration / topp_duration(pr)
        ok = ok and ratio <= DURATION_TARGET
        cells.append(f"{pr.case.label} {ratio:.2f}")
    if smooth:
        out.append(
            (
                f"sweep: duration within {DURATION_TARGET - 1:.0%} of TOPP-RA's on the smooth "
                "paths (sweep / TOPP-RA)",
                ", ".join(cells),
                _status(ok),
            )
        )
        cells = []
        for pr in smooth:
            best = slsqp_best(pr)
            if best is not None:
                cells.append(f"{pr.case.label} {best / topp_duration(pr):.4f}")
        if cells:
            out.append(
                (
                    "(for comparison: the optimum of (8) found by SLSQP / TOPP-RA)",
                    ", ".join(cells),
                    "for reference",
                )
            )
    cells, linear = [], True
    for path in dict.fromkeys(r.path for r in scale):
        for method in (M_KS, M_KS_NR):
            rs = sorted(
                (r for r in scale if r.path == path and r.method == method and r.sweeps),
                key=lambda r: r.n,
            )
            if len(rs) < 2:
                continue
            local = [
                math.log(rs[i + 1].per_sweep / rs[i].per_sweep) / math.log(rs[i + 1].n / rs[i].n)
                for i in range(len(rs) - 1)
            ]
            linear = linear and local[-1] <= LINEAR_EXPONENT
            cells.append(f"{path}, {method}: " + ", ".join(f"{e:.2f}" for e in local))
    if cells:
        out.append(
            (
                "sweep: time per sweep grows linearly with the points (exponent of time per "
                f"sweep against points, per decade from {SCALING_SIZES[0]:,} to "
                f"{SCALING_SIZES[-1]:,}; linear: the last decade at most {LINEAR_EXPONENT:g})",
                "; ".join(cells),
                _status(linear),
            )
        )
    cells = []
    for path in dict.fromkeys(r.path for r in scale):
        rs = _series(scale, path, M_IP)
        if len(rs) >= 2:
            ns = [r.n for r in rs]
            local = [
                math.log(rs[i + 1].median / rs[i].median) / math.log(rs[i + 1].n / rs[i].n)
                for i in range(len(rs) - 1)
            ]
            cells.append(
                f"{path}: time ~ N^{fit_exponent(ns, [r.median for r in rs]):.2f} (per decade: "
                + ", ".join(f"{e:.2f}" for e in local)
                + ")"
            )
    if cells:
        out.append(
            (
                "interior-point: growth of the planning time with the points (fitted exponent)",
                "; ".join(cells),
                "stated",
            )
        )
    return out


def _series(scale: list[ScaleRow], path: str, method: str) -> list[ScaleRow]:
    return sorted((r for r in scale if r.path == path and r.method == method), key=lambda r: r.n)


def jerk_observations(jerk: list[JerkResult]) -> list[str]:
    """Findings of the jerk section."""
    obs: list[str] = []
    have = [jr for jr in jerk if jr.row(M_IP_J) and copp3_row(jr)]
    if not have:
        return obs
    parts, cost = [], []
    for jr in have:
        ip, ks, cp, noj = (jr.row(m) for m in (M_IP_J, M_KS_J, M_COPP3, M_IP_NOJ))
        parts.append(
            f"{jr.case.label} {ip.duration / cp.duration:.4f} (sweep "
            f"{ks.duration / cp.duration:.3f})"
        )
        if noj is not None:
            cost.append(
                f"{jr.case.label} {ip.duration / noj.duration - 1:+.1%} (its jerk without the "
                f"bound {noj.j_ratio:.1f} J)"
            )
    speeds = [(copp3_row(jr).median / jr.row(M_IP_J).median, jr.case.label) for jr in have]
    lo, hi = min(speeds), max(speeds)
    obs.append(
        f"**With a jerk bound (J = {JERK_FACTOR:g} A^2 / V).** Interior-point duration over "
        "COPP TOPP3-SOCP's: " + ", ".join(parts) + ". COPP's planning time is "
        f"{fmt_x(lo[0])} ({lo[1]}) to {fmt_x(hi[0])} ({hi[1]}) the interior-point method's. The "
        "jerk bound lengthens the interior-point motion by " + ", ".join(cost) + "."
    )
    grid = []
    for jr in have:
        cp = copp3_row(jr)
        w = jr.row(M_COPP3_W)
        text = (
            f"{jr.case.label}: grid r = {jr.diag['grid_r']}, |j|/J {cp.j_ratio:.4f} densely, "
            f"{cp.j_nodes:.4f} at the nodes"
        )
        if w is not None:
            text += (
                f"; on the waypoint grid T {w.duration:.4f} s ({w.duration / cp.duration:.4f}x), "
                f"{fmt_time(w.median)}, |j|/J {w.j_ratio:.4f}"
            )
        grid.append(text)
    worst_j, worst_l = max((copp3_row(jr).j_ratio, jr.case.label) for jr in have)
    nodes = max(copp3_row(jr).j_nodes for jr in have)
    if worst_j > 1.0 + 1e-6:
        between = (
            f"the jerk exceeds J between the nodes, by up to {worst_j:.4f} J ({worst_l}), while "
            f"at the nodes it is at most {nodes:.4f} J"
        )
    else:
        between = f"the jerk stays within {worst_j:.6f} J between the nodes too"
    obs.append(
        "**COPP's jerk bound holds at its grid nodes only.** TOPP3-SOCP imposes sqrt(a) (q3 a + "
        "3 q2 b + q1 c) <= J (q1, q2, q3 the path derivatives, a = (ds/dt)^2, b = d2s/dt2, c = "
        "db/ds) at each node, linearised in a (conservatively there), with b linear and a "
        "quadratic in s between the nodes; evaluated densely as copp's own interpolation "
        f"defines the motion, {between}. Its duration also depends on the grid: each "
        "rest-to-rest end is one stationary grid interval moved at constant d3s/dt3, so a "
        "coarse grid makes the start and the stop slow. " + "; ".join(grid) + "."
    )
    rk = [
        f"{jr.case.label} {jr.row(M_RUCKIG_J).duration / copp3_row(jr).duration:.2f}"
        for jr in have
        if jr.row(M_RUCKIG_J)
    ]
    if rk:
        obs.append(
            "**Ruckig with the same bounds, stopping at every point** (along the straight "
            "segments between the points, rest to rest): duration over COPP TOPP3's "
            + ", ".join(rk)
            + "."
        )
    return obs


def resample_observations(resample: list[ResampleRow], counts: list[CountRow] | None) -> list[str]:
    """Findings of the resampling and of the cam_like point counts."""
    obs: list[str] = []
    cam = [r for r in resample if r.key == "cam_like" and r.topp]
    given = next((r for r in cam if r.count is None), None)
    thin = [r for r in cam if r.count is not None]
    if given is not None and thin:
        obs.append(
            "**Thinning dense programmed points escapes the eta floor.** cam_like as given, "
            f"{given.n:,} points: T {given.duration:.3f} s ({given.duration / given.topp:.4f}x "
            f"TOPP-RA, {given.at_floor:,} intervals at eta, contour error "
            f"{given.contour_error:.2g}); resampled by knotshift.resample to "
            + ", ".join(
                f"{r.n:,} points: {r.duration:.3f} s ({r.duration / r.topp:.4f}x, "
                f"{r.at_floor:,} at eta, contour error {r.contour_error:.2g}, planning "
                f"{fmt_time(r.median)})"
                for r in thin
            )
            + ". Fewer points lower the floor (M + 1) eta below TOPP-RA's duration; the price is "
            "the contour error, the distance of the motion from the programmed polyline."
        )
    cam_c = sorted((c for c in counts or [] if c.path == "cam_like" and c.topp), key=lambda c: c.n)
    if cam_c:
        obs.append(
            "**cam_like sampled denser meets the eta floor, and floor decimation breaks it.** "
            "The floor (M + 1) eta of the programmed points is "
            + ", ".join(f"{(c.n + 1) * ETA:.2f}" for c in cam_c)
            + f" s at {', '.join(f'{c.n:,}' for c in cam_c)} points, against TOPP-RA's "
            + ", ".join(f"{c.topp:.2f}" for c in cam_c)
            + " s; intervals of the interior-point result at eta (of its intervals, fewer than "
            "the points where it decimated): "
            + ", ".join(f"{c.at_floor:,} of {c.intervals:,}" for c in cam_c)
            + "."
        )
    return obs


def observations(
    results: list[PathResult],
    scale: list[ScaleRow],
    counts: list[CountRow] | None = None,
    jerk: list[JerkResult] | None = None,
    resample: list[ResampleRow] | None = None,
) -> list[str]:
    """Findings, stated from the measured numbers."""
    obs = []
    # Where the sweep stops, and where the interior-point method gets, against (8)'s optimum.
    lines, gaps, sweep, ip_t, ip_s, sw_s = [], [], [], [], [], []
    for pr in results:
        nr = pr.row(M_KS_NR)
        best = slsqp_best(pr)
        n_int, at_start, at_floor = pr.diag["pattern_nr"]
        part = (
            f"{pr.case.label} {at_start / n_int:.0%} never left the uniform start and "
            f"{at_floor / n_int:.0%} sit at eta"
        )
        if best is not None:
            part += f" (sweep / SLSQP {nr.duration / best:.2f})"
            ip_s.append(pr.row(M_IP).duration / best)
            sw_s.append(pr.row(M_KS).duration / best)
            if topp_duration(pr):
                gaps.append(best / topp_duration(pr) - 1)
                sweep.append(pr.row(M_KS).duration / topp_duration(pr))
                ip_t.append(pr.row(M_IP).duration / topp_duration(pr))
        lines.append(part)
    if gaps:
        obs.append(
            "**The sweep is local (NOTES 10); the interior-point method removes that gap.** "
            "SLSQP on problem (8), with the same control points, bounds and eta, reaches "
            f"{min(gaps):.1%} to {max(gaps):.1%} above TOPP-RA's duration on every path where "
            f"it runs; the sweep stops at {min(sweep):.2f}x to {max(sweep):.2f}x of TOPP-RA's "
            f"({min(sw_s):.2f}x to {max(sw_s):.2f}x of SLSQP's), the interior-point method "
            f"reaches {min(ip_t):.4f}x to {max(ip_t):.4f}x of TOPP-RA's ({min(ip_s):.5f}x to "
            f"{max(ip_s):.5f}x of SLSQP's) on the same paths. Bisecting one interval at a time "
            "from the left shrinks an interval until an acceleration constraint it shares with "
            "its neighbours is active, and that constraint then holds the neighbours where they "
            "are; the barrier method moves all intervals together. The sweep's fixpoint without "
            "removal shows it: of the intervals h_3..h_N, " + "; ".join(lines) + "."
        )
    # Density.
    cam = next((pr for pr in results if pr.case.key == "cam_like"), None)
    if cam is not None and topp_duration(cam):
        ip, ks, bound = cam.row(M_IP), cam.row(M_KS), topp_duration(cam)
        n_int, _, at_floor = cam.diag["pattern_ip"]
        text = (
            f"**Dense paths get slower the denser they are sampled.** cam_like, "
            f"{cam.shape[0]:,} points: interior-point {ip.duration:.2f} s, sweep "
            f"{ks.duration:.2f} s, TOPP-RA {bound:.2f} s (interior-point "
            f"{ip.duration / bound:.2f}x, sweep {ks.duration / bound:.2f}x). Every knot interval "
            f"is at least eta = {ETA:g} s, so without removal no solution of (8) is shorter than "
            f"(M + 1) eta = {cam.diag['eta_floor']:.2f} s, whatever the optimiser: one knot per "
            "programmed point puts a floor under the motion. The interior-point method's floor "
            "decimation (plan's decimate=True: each long run at eta thinned by its stride at "
            f"once, then a new solve) kept {n_int + 3:,} of the {cam.shape[0] + 4:,} control "
            f"points; {at_floor:,} of its {n_int:,} intervals sit at eta."
        )
        for path in dict.fromkeys(r.path for r in scale):
            ip_s_, ks_s, nr_s, cp_s = (
                _series(scale, path, m) for m in (M_IP, M_KS, M_KS_NR, M_COPP)
            )
            if len(ks_s) < 2:
                continue
            text += (
                f" {path}: at {', '.join(f'{r.n:,}' for r in ks_s)} points, interior-point "
                f"{', '.join(f'{r.duration:.1f}' for r in ip_s_)} s, sweep "
                f"{', '.join(f'{r.duration:.1f}' for r in ks_s)} s"
            )
            if cp_s:
                text += f" (TOPP-RA bound {', '.join(f'{r.duration:.1f}' for r in cp_s)} s)"
            last = nr_s[-1] if nr_s else None
            if last is not None and last.evals is not None and last.evals <= last.n + 2:
                text += (
                    f"; at {last.n:,} points the uniform start is already at the floor "
                    f"({last.duration:.1f} s = {last.n + 1:,} x eta) and, without removal, the "
                    "sweep cannot shorten anything"
                )
            text += "."
        obs.append(text)
    # More control points.
    if counts:
        parts = []
        for path in dict.fromkeys(c.path for c in counts):
            cs = sorted((c for c in counts if c.path == path and c.topp), key=lambda c: c.n)
            if not cs:
                continue
            parts.append(
                f"{path}: interior-point / TOPP-RA "
                + ", ".join(f"{c.ip / c.topp:.4f}" for c in cs)
                + f" at {', '.join(f'{c.n:,}' for c in cs)} points (sweep / TOPP-RA "
                + ", ".join(f"{c.sweep / c.topp:.3f}" for c in cs)
                + ")"
            )
        if parts:
            obs.append(
                "**What more control points pay.** Each programmed point is a control point, "
                "so the points decide how close to the path's own time-optimal bound the C2 "
                "spline can get: " + "; ".join(parts) + ". TOPP-RA here runs on the spline "
                "through the same points, so both sides see the same sampling of the curve."
            )
    obs += jerk_observations(jerk or [])
    obs += resample_observations(resample or [], counts)
    # Knot removal: duration (the sweep).
    longer = [
        pr.case.label
        for pr in results
        if pr.row(M_KS).duration > pr.row(M_KS_NR).duration * (1 + 1e-9)
    ]
    shorter = [
        pr.case.label
        for pr in results
        if pr.row(M_KS).duration < pr.row(M_KS_NR).duration * (1 - 1e-9)
    ]
    obs.append(
        f"**Knot removal in the sweep** (its default) shortened the motion on {len(shorter)} "
        f"of {len(results)} paths ({', '.join(shorter) or 'none'}) and lengthened it on "
        f"{len(longer)} ({', '.join(longer) or 'none'})."
    )
    # Knot removal: cost at scale.
    for path in dict.fromkeys(r.path for r in scale):
        with_r, no_r = _series(scale, path, M_KS), _series(scale, path, M_KS_NR)
        if len(with_r) < 2 or len(no_r) < 2:
            continue
        a, b = with_r[-2], with_r[-1]
        c, e = no_r[-2], no_r[-1]
        loc = math.log(b.per_sweep / a.per_sweep) / math.log(b.n / a.n)
        loc_nr = math.log(e.per_sweep / c.per_sweep) / math.log(e.n / c.n)
        text = (
            f"**Sweep time per sweep, {path}, {a.n:,} to {b.n:,} points:** exponent {loc:.2f} "
            f"with knot removal ({b.removed:,} knots removed, {fmt_time(b.median)} in all), "
            f"{loc_nr:.2f} without ({fmt_time(e.median)})."
        )
        if loc > LINEAR_EXPONENT:
            text += (
                " Removal grows quadratically: every accepted removal deletes from the middle of "
                "the control-point, interval, origin and guard vectors (Vec::drain/remove in "
                "removal.rs), O(N) each."
            )
        obs.append(text)
    # COPP.
    if "copp_py" in peers.AVAILABLE:
        have = [pr for pr in results if pr.row(M_COPP) is not None]
        for method, name in ((M_IP, "the interior-point method"), (M_KS, "the sweep")):
            faster = [pr.case.label for pr in have if pr.row(M_COPP).median < pr.row(method).median]
            solve = [
                pr.case.label for pr in have if pr.row(M_COPP).solver_time < pr.row(method).median
            ]
            obs.append(
                f"**COPP against {name}.** COPP (Rust TOPP-RA) plans the "
                f"acceleration-discontinuous bound faster than {name} plans its C2 motion on "
                f"{len(faster)} of {len(have)} paths ({', '.join(faster) or 'none'}), counting "
                f"scipy's spline through the points; its solve alone is faster on {len(solve)} "
                f"({', '.join(solve) or 'none'})."
            )
    # toppra's defaults.
    bad = []
    for pr in results:
        r = pr.row(M_TOPPRA_DEF)
        if r is not None and r.check is not None and max(r.check.v_ratio, r.check.a_ratio) > 1.01:
            bad.append(f"{pr.case.label} {max(r.check.v_ratio, r.check.a_ratio):.2f}")
    if bad:
        obs.append(
            "**toppra's defaults exceed the bounds.** With its own grid and its default output "
            "(ParametrizeSpline: a cubic spline in time through the grid points, C2 inside, but "
            "starting and stopping with a nonzero acceleration) the largest bound ratio by "
            "dense evaluation is " + ", ".join(bad) + ". The TOPP-RA rows therefore use the "
            f"exact time law on a grid refined until it is within {GRID_TOL:.0%} of the bounds."
        )
    return obs


# --------------------------------------------------------------------------------------------
# Environment
# --------------------------------------------------------------------------------------------


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def memory_total() -> str:
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemTotal:"):
                    return f"{int(line.split()[1]) / 2**20:.0f} GiB"
    except OSError:
        pass
    return "unknown"


def git_revision() -> str:
    try:
        rev = subprocess.run(
            ["git", "-C", REPO, "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        return rev + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def module_dir() -> str:
    """Where knotshift was imported from (relative to the repository when inside it)."""
    where = os.path.dirname(os.path.abspath(knotshift.__file__))
    rel = os.path.relpath(where, REPO)
    return where if rel.startswith("..") else rel


def native_id() -> str:
    """File name, build time and SHA-256 prefix of the native module that was imported."""
    import hashlib

    path = getattr(getattr(knotshift, "_core", None), "__file__", None)
    if not path:
        return "unknown"
    with open(path, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()[:12]
    built = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(os.path.getmtime(path)))
    return f"{os.path.basename(path)} built {built}, sha256 {digest}"


def environment() -> list[tuple[str, str]]:
    logical = os.cpu_count() or 0
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:
        usable = logical
    cores = f"{logical} logical CPUs" + ("" if usable == logical else f" ({usable} usable)")
    env = [
        ("machine", f"{cpu_model()}, {cores}, {memory_total()} RAM"),
        ("system", f"{platform.system()} {platform.release()} {platform.machine()}"),
        ("python", f"{platform.python_implementation()} {platform.python_version()}"),
        ("knotshift", f"{knotshift.__version__}, repository at git {git_revision()}"),
        ("knotshift module", f"{module_dir()}, native {native_id()}"),
        ("numpy / scipy", f"{np.__version__} / {peers.version_of('scipy')}"),
    ]
    peers_v = [f"{dist} {peers.version_of(dist)}" for dist in ("toppra", "copp-py", "ruckig")]
    env.append(("peers", ", ".join(peers_v)))
    try:
        load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
        env.append(("load average", f"{load} (1, 5, 15 min) when the run started"))
    except OSError:
        pass
    for var in ("OPENBLAS_CORETYPE", "OMP_NUM_THREADS"):
        if os.environ.get(var):
            env.append((var, os.environ[var]))
    return env


# --------------------------------------------------------------------------------------------
# Plot, Markdown, README
# --------------------------------------------------------------------------------------------

PLOT = os.path.join("docs", "benchmarks.png")

#: One colour per method, the same in every panel.
COLORS = {
    M_UNIFORM: "#9e9e9e",
    M_IP: "#08306b",
    M_KS: "#1f77b4",
    M_KS_NR: "#8fbce6",
    M_REF: "#17becf",
    M_SLSQP_U: "#2ca02c",
    "SLSQP (8), best start": "#2ca02c",
    M_TOPPRA: "#d62728",
    M_COPP: "#9467bd",
    M_RUCKIG: "#ff7f0e",
}


def plot(
    results: list[PathResult],
    scale: list[ScaleRow],
    out: str,
    jerk: list[JerkResult] | None = None,
) -> str | None:
    """Duration relative to TOPP-RA and planning time per method and path, with a jerk bound
    relative to COPP's TOPP3 and its planning time, and the scaling."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter
    except ImportError as exc:
        return f"plot skipped: cannot import matplotlib ({exc}); `pip install matplotlib`"

    labels = [f"{pr.case.label}\n{pr.shape[0]:,} x {pr.shape[1]}" for pr in results]
    xs = np.arange(len(results))
    jerk = [jr for jr in jerk or [] if copp3_row(jr) is not None]
    fig, axes = plt.subplots(5 if jerk else 3, 1, figsize=(12, 23 if jerk else 14))
    plain = FuncFormatter(lambda y, _: f"{y:g}")

    best_slsqp = slsqp_best

    def duration_of(method: str) -> Callable[[PathResult], float | None]:
        def get(pr: PathResult) -> float | None:
            r = pr.row(method)
            return None if r is None else r.duration

        return get

    dur_methods = [
        (M_UNIFORM, duration_of(M_UNIFORM)),
        (M_IP, duration_of(M_IP)),
        (M_KS, duration_of(M_KS)),
        (M_KS_NR, duration_of(M_KS_NR)),
        ("SLSQP (8), best start", best_slsqp),
        (M_COPP, duration_of(M_COPP)),
        (M_RUCKIG, duration_of(M_RUCKIG)),
    ]
    ax = axes[0]
    width = 0.8 / len(dur_methods)
    for k, (name, get) in enumerate(dur_methods):
        vals = []
        for pr in results:
            v, bound = get(pr), topp_duration(pr)
            vals.append(np.nan if v is None or not bound else v / bound)
        offset = (k - len(dur_methods) / 2 + 0.5) * width
        ax.bar(xs + offset, vals, width, label=name, color=COLORS[name])
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhline(IP_TOPP_TARGET, color="k", lw=0.8, ls=":")  # the interior-point target
    ax.set_yscale("log")
    ax.yaxis.set_major_locator(FixedLocator([1, 1.25, 1.5, 2, 3, 5, 10, 20, 50]))
    ax.yaxis.set_major_formatter(plain)
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_ylabel("duration / TOPP-RA's")
    ax.set_title(
        "Motion duration over TOPP-RA's (1: the acceleration-discontinuous bound; dotted: "
        f"{IP_TOPP_TARGET:g}; lower is faster; no SLSQP above 1,000 variables)",
        fontsize=10,
    )
    ax.set_xticks(xs, labels, fontsize=7)
    ax.legend(fontsize=8, ncol=3)
    ax.grid(axis="y", which="both", alpha=0.3)

    time_methods = [M_UNIFORM, M_IP, M_KS, M_REF, M_SLSQP_U, M_TOPPRA, M_COPP, M_RUCKIG]
    ax = axes[1]
    width = 0.8 / len(time_methods)
    for k, name in enumerate(time_methods):
        vals = []
        for pr in results:
            r = pr.row(name)
            vals.append(np.nan if r is None or r.median is None else r.median)
        offset = (k - len(time_methods) / 2 + 0.5) * width
        ax.bar(xs + offset, vals, width, label=name, color=COLORS[name])
    ax.set_yscale("log")
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi * 30)  # room for the legend above the bars
    ax.set_ylabel("planning time [s] (median)")
    ax.set_title("Planning time (lower is faster)")
    ax.set_xticks(xs, labels, fontsize=7)
    ax.legend(fontsize=8, ncol=4)
    ax.grid(axis="y", which="both", alpha=0.3)

    if jerk:
        jlabels = [
            f"{jr.case.label}\n{jr.shape[0]:,} x {jr.shape[1]}, J {jr.jmax:g}" for jr in jerk
        ]
        jx = np.arange(len(jerk))
        j_methods = [
            (M_IP_J, COLORS[M_IP]),
            (M_KS_J, COLORS[M_KS]),
            (M_COPP3_W, "#c5b0d5"),
            (M_RUCKIG_J, COLORS[M_RUCKIG]),
        ]
        ax = axes[2]
        width = 0.8 / len(j_methods)
        for k, (name, color) in enumerate(j_methods):
            vals = []
            for jr in jerk:
                r = jr.row(name)
                vals.append(np.nan if r is None else r.duration / copp3_row(jr).duration)
            offset = (k - len(j_methods) / 2 + 0.5) * width
            ax.bar(jx + offset, vals, width, label=name, color=color)
        ax.axhline(1.0, color="k", lw=0.8)
        ax.axhline(JERK_DURATION_TARGET, color="k", lw=0.8, ls=":")
        ax.set_yscale("log")
        ax.yaxis.set_major_locator(FixedLocator([0.9, 1, 1.25, 1.5, 2, 3, 5, 10, 20, 50]))
        ax.yaxis.set_major_formatter(plain)
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("duration / COPP TOPP3's")
        ax.set_title(
            "With a jerk bound: duration over COPP TOPP3-SOCP's (1; dotted: "
            f"{JERK_DURATION_TARGET:g}, the target)",
            fontsize=10,
        )
        ax.set_xticks(jx, jlabels, fontsize=7)
        ax.legend(fontsize=8, ncol=2)
        ax.grid(axis="y", which="both", alpha=0.3)
        ax = axes[3]
        t_methods = [
            (M_IP_J, COLORS[M_IP]),
            (M_KS_J, COLORS[M_KS]),
            (M_COPP3, COLORS[M_COPP]),
            (M_COPP3_W, "#c5b0d5"),
            (M_RUCKIG_J, COLORS[M_RUCKIG]),
        ]
        width = 0.8 / len(t_methods)
        for k, (name, color) in enumerate(t_methods):
            vals = []
            for jr in jerk:
                r = jr.row(name)
                vals.append(np.nan if r is None or r.median is None else r.median)
            offset = (k - len(t_methods) / 2 + 0.5) * width
            ax.bar(jx + offset, vals, width, label=name, color=color)
        ax.set_yscale("log")
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo, hi * 30)
        ax.set_ylabel("planning time [s] (median)")
        ax.set_title("With a jerk bound: planning time (lower is faster)", fontsize=10)
        ax.set_xticks(jx, jlabels, fontsize=7)
        ax.legend(fontsize=8, ncol=3)
        ax.grid(axis="y", which="both", alpha=0.3)

    ax = axes[-1]
    for curve in dict.fromkeys(r.path for r in scale):
        style = "-" if curve.startswith("cam") else "--"
        for method in (M_IP, M_KS, M_KS_NR, M_COPP, M_TOPPRA):
            rs = _series(scale, curve, method)
            if rs:
                ax.plot(
                    [r.n for r in rs],
                    [r.median for r in rs],
                    style,
                    marker="o",
                    color=COLORS[method],
                    label=f"{method}, {curve}",
                )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("points")
    ax.set_ylabel("planning time [s] (median)")
    ax.set_title("Scaling: one curve sampled ever denser")
    ax.legend(fontsize=7, ncol=2)
    ax.grid(which="both", alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(out), exist_ok=True)
    fig.savefig(out, dpi=80)
    plt.close(fig)
    return None


def para(text: str) -> str:
    """A Markdown paragraph wrapped at 100 columns."""
    return textwrap.fill(text, 100, break_on_hyphens=False, break_long_words=False)


def bullet(text: str) -> str:
    return textwrap.fill(
        "- " + text, 100, subsequent_indent="  ", break_on_hyphens=False, break_long_words=False
    )


def scaling_tables(scale: list[ScaleRow]) -> tuple[list[str], list[list[str]], list[str]]:
    headers = [
        "path",
        "method",
        "points",
        "planning time",
        "runs",
        "sweeps",
        "time / sweep",
        "ns / point / sweep",
        "evals / point",
        "knots removed",
        "Newton steps",
        "T [s]",
        "peak memory",
    ]
    body = []
    for r in scale:
        ps = r.per_sweep
        body.append(
            [
                r.path,
                r.method,
                f"{r.n:,}",
                fmt_time(r.median),
                str(r.runs),
                "-" if r.sweeps is None else str(r.sweeps),
                fmt_time(ps),
                "-" if ps is None else f"{ps / r.n * 1e9:.0f}",
                "-" if r.evals is None else f"{r.evals / r.n:.1f}",
                "-" if r.removed is None else f"{r.removed:,}",
                "-" if r.newton is None else str(r.newton),
                f"{r.duration:.2f}",
                fmt_bytes(r.peak),
            ]
        )
    fits = []
    for path in dict.fromkeys(r.path for r in scale):
        for method in (M_IP, M_KS, M_KS_NR, M_COPP, M_TOPPRA):
            rs = sorted(
                (r for r in scale if r.path == path and r.method == method), key=lambda r: r.n
            )
            if len(rs) < 2:
                continue
            ns = [r.n for r in rs]
            text = f"{path}, {method}: time ~ N^{fit_exponent(ns, [r.median for r in rs]):.2f}"
            if rs[0].sweeps:
                per = [r.per_sweep for r in rs]
                local = [
                    math.log(per[i + 1] / per[i]) / math.log(ns[i + 1] / ns[i])
                    for i in range(len(rs) - 1)
                ]
                text += (
                    f", time per sweep ~ N^{fit_exponent(ns, per):.2f} (per decade: "
                    + ", ".join(f"{e:.2f}" for e in local)
                    + ")"
                )
            fits.append(text)
    return headers, body, fits


def method_text(s: Settings) -> list[str]:
    def t(x: Timing) -> str:
        secs = f" and {x.min_seconds:g} s" if x.min_seconds else ""
        return (
            f"median of at least {x.min_runs} runs{secs} after a warm-up call (one run if the "
            f"warm-up alone takes {x.single:g} s or more)"
        )

    return [
        f"Timing: wall time (time.perf_counter) of one planning call, points in, motion out. "
        f"knotshift (both methods), uniform scaling, COPP: {t(s.fast)}; toppra, Ruckig: "
        f"{t(s.medium)}; the "
        f"NumPy reference, SLSQP: {t(s.slow)}. All in one process, one path after another; "
        f"on each path the methods are timed in {s.rounds} interleaved rounds (a share of every "
        "method's runs per round), so that they meet the machine's load alike.",
        "Bounds: knotshift.examples.DEFAULT_BOUNDS, as per-axis limits (the same V and A on "
        f"every axis); eta = {ETA:g} s (knotshift's default) for every knot-based method.",
        "Dense evaluation: B-splines on 32 samples per knot span plus each span's velocity "
        "extremum; TOPP time laws exactly (v = q'(s) sqrt(x), a = q''(s) x + q'(s) u) on 32 "
        "samples per grid segment; Ruckig on 32 samples per segment. Class: C2 if neither v "
        f"nor a jumps by more than {peers.JUMP_TOL:g} of its bound at any breakpoint, C1 if only a "
        "does, counting the ends against standstill.",
        "knotshift interior-point: knotshift.plan(method='interior-point'), the default: "
        "problem (8) in all knot intervals jointly by a primal log-barrier method with Newton "
        "steps on the banded Hessian (rust/knotshift-core/src/optimize.rs), started from the "
        "uniform stretch, then polishing sweeps (which may remove knots); it keeps the sweep's "
        "result where that is shorter. knotshift sweep (paper): knotshift.plan(method='sweep'), "
        "the paper's one-interval-at-a-time bisection with knot removal (and, as 'no removal', "
        "remove_knots=False); the NumPy reference runs the sweep too. The targets compare the "
        f"interior-point duration with SLSQP's with a relative slack of {IP_SLSQP_SLACK:g}, "
        "and the planning times by their medians in this run.",
        "Uniform scaling: the planner's start, computed with vectorised NumPy "
        "(benches/peers.py); its duration is checked against traj.stats.initial_duration.",
        "SLSQP: scipy.optimize.minimize(method='SLSQP') on problem (8) for the control points "
        "knotshift uses without removal (points tripled at the ends), variables h_3..h_N >= "
        "eta, constraints multiplied by their knot differences (velocity becomes linear), "
        "analytic Jacobians, ftol 1e-10; started from the uniform knots and from the sweep's "
        f"result without removal; stopped after {s.slsqp_time_limit:g} s; skipped above "
        f"{s.slsqp_max_vars:,} variables. 'Converged': SLSQP stopped by its own test, not by "
        "the time limit or a failure. Its planning time in the headline and the targets is "
        "the faster of the two starts' medians.",
        "TOPP-RA: toppra's SplineInterpolator (scipy's not-a-knot cubic spline) through the "
        "points at s = j / (M - 1), JointVelocityConstraint and JointAccelerationConstraint, "
        "the seidel solver, rest to rest, ParametrizeConstAccel (the exact TOPP time law: "
        "piecewise constant path acceleration, so C1). Grid: every waypoint interval split in "
        f"r, r the smallest of {', '.join(map(str, GRID_FACTORS))} for which the result is "
        f"within {GRID_TOL:.0%} of the bounds by dense evaluation (chosen once, not timed). "
        "'toppra defaults' is the same with toppra's own grid and its default spline output.",
        "COPP: copp-py's TOPP2-RA on the same spline and grid (path derivatives sampled by "
        "scipy into a copp Robot, symmetric per-axis limits), integrated by s_to_t_topp2; the "
        "planning time includes building the spline and sampling it, 'solve alone' does not.",
        "Ruckig: one phase-synchronised rest-to-rest trajectory per polyline segment (so it "
        "moves along the straight segments and stops at every point), velocity and "
        "acceleration bounds as above, jerk bounded by the knotshift sweep's peak |jerk| per "
        "axis on that path (so both are C2 and Ruckig is no jerkier than the sweep).",
        "Duration against the number of control points: "
        + "; ".join(
            f"{label} sampled with {', '.join(f'{n:,}' for n in sizes)} points"
            for _, label, _, sizes in COUNT_PATHS
        )
        + ", planned by both knotshift methods, and TOPP-RA (COPP) on the spline through the "
        "same points with its grid chosen as above; the interior-point planning time timed as "
        "knotshift's above (not interleaved).",
        "With a jerk bound: knotshift.plan(..., jmax=J) with both methods; each result is "
        "checked by traj.verify() (exact maxima of v, a and the piecewise constant jerk) and by "
        "the dense evaluation above. COPP: benches/peers.py copp3_plan, copp-py's TOPP3-SOCP "
        "(Clarabel) as in copp's examples/topp3_socp.rs: the path derivatives up to the third "
        "at the grid points, symmetric per-axis V, A, J limits, TOPP2-RA for the reference "
        "profile, amax_substitute with its a, then TOPP3-SOCP linearised at it, rest to rest "
        "with one stationary interval at each end (copp's default), and "
        f"{COPP3_ITERATIONS - 1} more SOCP linearised at the previous result (with "
        "b_linearization), integrated by s_to_t_topp3; timed as toppra above; 'to the first "
        "SOCP' is the median time up to the end of the first SOCP. Its dense evaluation "
        "(peers.topp3_check) follows copp's interpolation: b = d2s/dt2 linear and a = "
        "(ds/dt)^2 quadratic in s on each segment, s ~ t^3 on the stationary end intervals; "
        "v = q1 sqrt(a), acceleration q2 a + q1 b, jerk sqrt(a) (q3 a + 3 q2 b + q1 c) with c = "
        "db/ds, 32 samples per segment; 'at grid nodes' is the jerk as COPP constrains it there. "
        "Ruckig: as above with max_jerk = J, its jerk read from its profiles.",
        "Resampling: knotshift.resample(points, count) (default corner angle 30 degrees), then "
        "knotshift.plan with its defaults; contour error by benches/peers.py "
        "polyline_hausdorff (sampled, both directions; knotshift.contour.deviation certifies "
        "the same distance, in about 5 s on 10,000 segments).",
        "Geometry: knotshift, uniform scaling and SLSQP move along the B-spline whose control "
        "points are the programmed points (it does not pass through them); TOPP-RA and COPP "
        "along the interpolating cubic spline; Ruckig along the polyline.",
    ]


HEADLINE_TEXT = (
    "T: duration of the planned motion. knotshift interior-point is `knotshift.plan`'s default "
    "(problem (8) solved jointly in all knot intervals); knotshift sweep (paper) is "
    "`method=\"sweep\"`, the paper's algorithm. TOPP-RA's motion has a discontinuous "
    "acceleration, so its duration is the bound a C2 motion is measured against; SLSQP (8) is "
    "the shortest C2 B-spline with these control points that a general solver finds (the "
    "shorter of its two starts; not run above 1,000 variables). The last six columns: median "
    "planning time, points in, motion out (SLSQP: the faster start)."
)


JERK_TEXT = (
    "The interior-point method and the sweep with `jmax` (the jerk of the cubic is constant on "
    "each knot span, so knotshift bounds it exactly), against COPP's jerk-limited "
    f"time-optimal solver (`copp.solver.topp3_socp`, {COPP3_ITERATIONS} SOCP iterations after "
    "TOPP2-RA, as copp's example does) on the spline through the points that TOPP-RA and COPP "
    "use in the headline, and Ruckig stopping at every point, all with the same per-axis V, A "
    "and J (the geometries differ as in the headline: knotshift's B-spline has the points as "
    "control points and cuts the triangle's corners, COPP's spline passes through them). "
    f"J = {JERK_FACTOR:g} A^2 / V: the smallest integer factor at which the "
    "velocity, acceleration and jerk ratios of the interior-point results are all 1 on these "
    "paths (when it was chosen, with 1 the circle's acceleration stayed below its bound), so "
    "that all three bounds matter. COPP's grid: each waypoint interval split in r, r the "
    f"smallest of {', '.join(map(str, JERK_GRID_FACTORS))} for which its motion is within "
    f"{GRID_TOL:.0%} of all three bounds by dense evaluation, else the largest; the "
    "waypoint grid (r = 1) as well where that differs. The target column: the "
    f"interior-point duration within {JERK_DURATION_TARGET - 1:.0%} of COPP's (TOPP3 row) and "
    f"its planning time at most 1/{JERK_SPEEDUP:g} of COPP's (medians). The planning-time "
    "columns: points in, motion out (COPP: spline, sampling, TOPP2-RA and both SOCPs)."
)

RESAMPLE_TEXT = (
    "The programmed polyline as given and resampled by `knotshift.resample(points, count)` "
    "(even arc length on the polyline, corners over 30 degrees kept), each planned by "
    "`knotshift.plan` with its defaults (interior-point). T / TOPP-RA: over TOPP-RA's on the "
    "spline through the programmed points (for cam_like the headline's). Contour error: the "
    "Hausdorff distance between the motion's path and the programmed polyline, sampled (32 "
    "samples per knot span and at least 20,001 in time; exact point-to-segment distances, "
    "both directions), in the units of the points (mm for cam_like). Plan and resample: "
    "medians of the planning call and of the resampling call."
)


def markdown(
    results: list[PathResult],
    scale: list[ScaleRow],
    env: list[tuple[str, str]],
    s: Settings,
    elapsed: float,
    missing: list[str],
    counts: list[CountRow] | None = None,
    jerk: list[JerkResult] | None = None,
    resample: list[ResampleRow] | None = None,
) -> str:
    lines = [
        "# Benchmarks: knotshift against the planners you would use instead",
        "",
        para(
            "How long is the motion, and how long does planning take, with knotshift's two "
            "methods (the interior-point method, the default, and the paper's sweep), against "
            "TOPP-RA, COPP, a general NLP solver (SLSQP on the paper's problem (8)), uniform "
            "scaling, Ruckig stopping at every point and knotshift's own NumPy reference, on "
            "the same points and the same per-axis bounds; with a jerk bound against COPP's "
            "jerk-limited solver (TOPP3-SOCP) and Ruckig; and the duration against the number "
            "of points, also for points resampled by `knotshift.resample`; in one run. Every "
            "number below was written by that run of `benches/compare.py`; to rerun it (from "
            "the repository root):"
        ),
        "",
        "```sh",
        "pip install toppra copp-py ruckig matplotlib   # optional bench dependencies",
        "PYTHONPATH=python python benches/compare.py --write",
        "```",
        "",
        para(
            "It prints the tables and, with `--write`, writes this file, `docs/benchmarks.png` "
            "and the Performance section of the README. `--quick` repeats less (a few minutes); "
            "a missing peer is reported and skipped."
        ),
        "",
        para(
            f"This run: **{s.name}** settings, {elapsed / 60:.1f} minutes in all, on the "
            "machine below. It is a shared 2-core machine: the planning times are medians, and "
            "two medians within a few ten percent of each other are within its noise; the "
            "durations and bound checks are deterministic."
        ),
        "",
        *[bullet(f"{k}: {v}") for k, v in env],
        "",
    ]
    if missing:
        lines += ["Skipped peers:", "", *[bullet(m) for m in missing], ""]
    lines += [
        "## Headline",
        "",
        para(HEADLINE_TEXT),
        "",
        md_table(HEAD_HEADERS, [head_cells(pr) for pr in results], HEAD_LEFT),
        "",
        "![duration and planning time per method and path](docs/benchmarks.png)",
        "",
        "## Targets",
        "",
        para(
            "Issue 6's targets of the interior-point method first (against SLSQP, TOPP-RA, "
            "COPP, and with a jerk bound against COPP's jerk-limited solver), then the earlier "
            "ones of the sweep. 'met' / 'NOT met' are computed from the numbers in this run."
        ),
        "",
        md_table(
            ["target", "measured", "status"],
            [list(t) for t in targets(results, scale, jerk, resample)],
            {0, 1},
        ),
        "",
    ]
    if jerk:
        lines += [
            "## With a jerk bound",
            "",
            para(JERK_TEXT),
            "",
            md_table(JERK_HEADERS, [jerk_cells(jr) for jr in jerk], {0, 1}),
            "",
        ]
        for jr in jerk:
            v0, a0, j0 = jerk_bound(jr.case.key)
            d = jr.diag
            grid = (
                f" COPP's grid: r = {d['grid_r']} (worst bound ratio on it {d['grid_worst']:.4f})."
                if "grid_r" in d
                else ""
            )
            lines += [
                f"### {jr.case.label} with J = {j0:g} ({jr.shape[0]:,} points, {jr.shape[1]}-D)",
                "",
                para(f"Bounds per axis: V = {v0:g}, A = {a0:g}, J = {j0:g}.{grid}"),
                "",
                md_table(
                    JERK_FULL_HEADERS, [jerk_full_cells(jr, r) for r in jr.rows], JERK_FULL_LEFT
                ),
                "",
            ]
    if counts:
        headers, body = count_table(counts)
        lines += [
            "## Duration against the number of control points",
            "",
            para(
                "One curve sampled with ever more points (each a control point): the "
                "interior-point duration over TOPP-RA's on the spline through the same points "
                "(COPP, grid chosen as in the headline), the sweep's for comparison, and over "
                "TOPP-RA's at the most points (the best estimate of the curve's own bound). "
                "Intervals at eta: how many of h_3..h_N sit at the floor."
            ),
            "",
            md_table(headers, body, {0}),
            "",
        ]
    if resample:
        headers, body = resample_table(resample)
        lines += [
            "## A polyline resampled (knotshift.resample)",
            "",
            para(RESAMPLE_TEXT),
            "",
            md_table(headers, body, {0}),
            "",
        ]
    lines += [
        "## Findings",
        "",
        *[bullet(o) for o in observations(results, scale, counts, jerk, resample)],
        "",
        "## Every method on every path",
        "",
        para(
            "T / TOPP-RA: duration over TOPP-RA's on the same path; T / SLSQP (8): over the "
            "shorter SLSQP result. max|v|/V, max|a|/A: the "
            "largest component over its bound by dense evaluation (above 1: the bound is "
            "exceeded). Class: continuity of the motion, the ends measured against standstill "
            "(a motion that starts with a nonzero acceleration is C1). Runs: timed calls behind "
            "the median."
        ),
        "",
    ]
    for pr in results:
        d = pr.diag
        v0, a0 = examples.DEFAULT_BOUNDS[pr.case.key]
        lines += [
            f"### {pr.case.label} ({pr.shape[0]:,} points, {pr.shape[1]}-D)",
            "",
            para(
                f"Bounds per axis: V = {v0:g}, A = {a0:g}. TOPP-RA grid: {d['grid_n']:,} points "
                f"(r = {d['grid_r']}; worst bound ratio of COPP's time law on it "
                f"{d['grid_worst']:.4f})."
            ),
            "",
            md_table(FULL_HEADERS, [full_cells(pr, r) for r in pr.rows], FULL_LEFT),
            "",
        ]
    if scale:
        headers, body, fits = scaling_tables(scale)
        lines += [
            "## Scaling",
            "",
            para(
                "knotshift.plan (interior-point, the sweep, and the sweep without knot "
                "removal) on one curve "
                f"sampled ever denser, {', '.join(f'{n:,}' for n in SCALING_SIZES)} points; "
                "COPP and TOPP-RA on the spline through the same points, one grid point per "
                "waypoint. Peak memory: the resident-set high-water mark of one call above its "
                "level just before it, in a fresh process (Linux /proc/self/clear_refs), the "
                "result included."
            ),
            "",
            md_table(headers, body, {0, 1}),
            "",
            "Fitted exponents (least squares of log time against log points):",
            "",
            *[bullet(f) for f in fits],
            "",
        ]
    lines += ["## Method", "", *[bullet(t) for t in method_text(s)], ""]
    return "\n".join(lines)


def readme_section(
    results: list[PathResult],
    env: list[tuple[str, str]],
    jerk: list[JerkResult] | None = None,
    resample: list[ResampleRow] | None = None,
) -> str:
    machine = dict(env)["machine"]
    return "\n".join(
        [
            "",
            para(
                "Duration of the planned motion (T) and median planning time against the peers, "
                "on the same points with the same per-axis bounds, from one run of "
                f"`benches/compare.py` ({machine}). " + HEADLINE_TEXT
            ),
            "",
            md_table(HEAD_HEADERS, [head_cells(pr) for pr in results], HEAD_LEFT),
            "",
            "![duration and planning time per method and path](docs/benchmarks.png)",
            "",
            "The interior-point method's targets in that run (the numbers: BENCHMARKS.md):",
            "",
            *[
                bullet(f"**{status}**: {target}: {short}")
                for target, _, status, short in ip_targets(results, resample)
                + jerk_targets(jerk or [])
                if status in ("met", "NOT met")
            ],
            "",
            para(
                "Every method (also uniform scaling, SLSQP on (8) from two starts, Ruckig, "
                "toppra's defaults) with its bound checks and continuity class, the targets "
                "with their numbers, the jerk-bounded comparison with COPP's TOPP3-SOCP and "
                "Ruckig, the duration against the number of control points and for points "
                "resampled by knotshift.resample, the findings, the scaling to 100,000 points, "
                "the machine and how to rerun: "
                "[BENCHMARKS.md](BENCHMARKS.md). The criterion bench and the Rust-vs-reference "
                "script: [benches/README.md](benches/README.md)."
            ),
            "",
        ]
    )


def replace_readme_section(text: str, body: str, heading: str = "## Performance") -> str:
    start = text.index(heading + "\n") + len(heading) + 1
    nxt = text.find("\n## ", start)
    end = len(text) if nxt < 0 else nxt  # keep the newline: a blank line before the next heading
    return text[:start] + body + text[end:]


# --------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats (a few minutes)")
    parser.add_argument(
        "--write",
        action="store_true",
        help="write BENCHMARKS.md, docs/benchmarks.png and the README's Performance section",
    )
    parser.add_argument("--paths", help="comma-separated labels to run (default: all)")
    parser.add_argument("--no-scaling", action="store_true", help="skip the scaling runs")
    parser.add_argument(
        "--no-counts",
        action="store_true",
        help="skip the duration against the number of control points",
    )
    parser.add_argument(
        "--no-jerk", action="store_true", help="skip the comparison with a jerk bound"
    )
    parser.add_argument("--no-resample", action="store_true", help="skip the resampled polylines")
    parser.add_argument("--peak-of", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.peak_of:  # one peak-memory measurement, in this fresh process
        key, n, method = args.peak_of
        print(peak_rss(scaling_call(key, int(n), method)))
        return 0
    s = QUICK if args.quick else FULL
    cases = CASES
    if args.paths:
        wanted = {p.strip() for p in args.paths.split(",")}
        cases = [c for c in CASES if c.label in wanted or c.key in wanted]

    env = environment()
    for key, value in env:
        print(f"{key + ':':18}{value}")
    missing = list(peers.MISSING.values())
    for m in missing:
        print(f"MISSING: {m}")
    print(f"{'settings:':18}{s.name}")
    print()

    def log(msg: str) -> None:
        print(msg, file=sys.stderr, flush=True)

    started = time.perf_counter()
    results = []
    for case in cases:
        log(f"{case.label}")
        pr = bench_case(case, s, log)
        results.append(pr)
        print(f"== {case.label} ({pr.shape[0]:,} x {pr.shape[1]})")
        print(text_table(FULL_HEADERS, [full_cells(pr, r) for r in pr.rows], FULL_LEFT))
        print()
    jerk: list[JerkResult] = []
    if not args.no_jerk:
        for case in cases:
            if case.label not in JERK_LABELS:
                continue
            log(f"{case.label}, jerk bound")
            jr = bench_jerk(case, s, log)
            jerk.append(jr)
            print(f"== {case.label} ({jr.shape[0]:,} x {jr.shape[1]}), J = {jr.jmax:g}")
            print(
                text_table(
                    JERK_FULL_HEADERS, [jerk_full_cells(jr, r) for r in jr.rows], JERK_FULL_LEFT
                )
            )
            print()
    counts: list[CountRow] = []
    if not args.no_counts:
        log("control points")
        counts = bench_counts(s, log)
    resample: list[ResampleRow] = []
    if not args.no_resample:
        log("resampled polylines")
        resample = bench_resample(s, log, results)
    scale: list[ScaleRow] = []
    if not args.no_scaling:
        log("scaling")
        scale = bench_scaling(s, log)
    elapsed = time.perf_counter() - started
    try:
        load = ", ".join(f"{x:.2f}" for x in os.getloadavg())
        env.append(("load average at the end", load))
    except OSError:
        pass

    print("== headline")
    print(text_table(HEAD_HEADERS, [head_cells(pr) for pr in results], HEAD_LEFT))
    print()
    print("== targets")
    for target, measured, status in targets(results, scale, jerk, resample):
        print(textwrap.fill(f"[{status}] {target}: {measured}", 100, subsequent_indent="    "))
    print()
    if jerk:
        print("== with a jerk bound")
        print(text_table(JERK_HEADERS, [jerk_cells(jr) for jr in jerk], {0, 1}))
        print()
    if counts:
        headers, body = count_table(counts)
        print("== duration against the number of control points")
        print(text_table(headers, body, {0}))
        print()
    if resample:
        headers, body = resample_table(resample)
        print("== a polyline resampled (knotshift.resample)")
        print(text_table(headers, body, {0}))
        print()
    if scale:
        headers, body, fits = scaling_tables(scale)
        print("== scaling")
        print(text_table(headers, body, {0, 1}))
        for f in fits:
            print("  " + f)
        print()
    print("== findings")
    for o in observations(results, scale, counts, jerk, resample):
        print(textwrap.fill("- " + o.replace("**", ""), 100, subsequent_indent="  "))
    print()
    print(f"total benchmark time {elapsed:.0f} s")

    if args.write:
        if args.paths or args.no_scaling or args.no_counts or args.no_jerk or args.no_resample:
            print(
                "--write needs the full set of paths, the jerk bound, the control-point counts, "
                "the resampled polylines and the scaling runs; nothing written"
            )
            return 2
        problem = plot(results, scale, os.path.join(REPO, PLOT), jerk)
        if problem:
            print(problem)
        bench_md = os.path.join(REPO, "BENCHMARKS.md")
        text = markdown(results, scale, env, s, elapsed, missing, counts, jerk, resample)
        # The floor decimation, exact velocity and online planner sections are
        # bench_decimation.py's, bench_exact_velocity.py's and bench_online.py's: keep them as
        # they stand.
        if os.path.exists(bench_md):
            with open(bench_md, encoding="utf-8") as f:
                old = f.read()
            for begin, end in (
                ("<!-- DECIMATION_BEGIN", "<!-- DECIMATION_END -->"),
                ("<!-- EXACT_VELOCITY_BEGIN", "<!-- EXACT_VELOCITY_END -->"),
                ("<!-- ONLINE_BEGIN", "<!-- ONLINE_END -->"),
            ):
                if begin in old and end in old:
                    kept = old[old.index(begin) : old.index(end) + len(end)]
                    text = text.rstrip("\n") + "\n\n" + kept + "\n"
        with open(bench_md, "w", encoding="utf-8") as f:
            f.write(text)
        readme = os.path.join(REPO, "README.md")
        with open(readme, encoding="utf-8") as f:
            text = f.read()
        with open(readme, "w", encoding="utf-8") as f:
            f.write(replace_readme_section(text, readme_section(results, env, jerk, resample)))
        print("wrote BENCHMARKS.md, README.md (Performance)" + ("" if problem else f", {PLOT}"))
    differ = [pr.case.label for pr in results if "DIFFERS" in (pr.row(M_REF) or Row("")).note]
    if differ:
        print(f"WARNING: knotshift and its reference differ on: {', '.join(differ)}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
