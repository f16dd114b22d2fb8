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
``|a|/A`` by dense evaluation and its continuity class; then the interior-point duration
against TOPP-RA's for 30 to 480 control points; then planning time and peak memory of
knotshift (and the TOPP-RA peers) for 100 to 100,000 points. The peers are optional: a missing
one is reported and skipped.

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
COUNT_SIZES = (30, 60, 120, 240, 480)
COUNT_PATHS: list[tuple[str, str, Callable[[int], np.ndarray]]] = [
    ("circle", "circle", lambda n: examples.circle(n)),
    ("random_smooth", "random_smooth (6-D, seed 0)", lambda n: examples.random_smooth(n, 6, 0)),
]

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
    """One curve sampled with ``n`` points: durations only (deterministic, not timed)."""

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


def bench_counts(log: Callable[[str], None]) -> list[CountRow]:
    """Interior-point (and sweep) duration against TOPP-RA's on the spline through the same
    points, for :data:`COUNT_SIZES` points of each curve of :data:`COUNT_PATHS`."""
    out: list[CountRow] = []
    have_copp = "copp_py" in peers.AVAILABLE
    have_topp = have_copp or "toppra" in peers.AVAILABLE
    for key, label, make in COUNT_PATHS:
        for n in COUNT_SIZES:
            points = np.ascontiguousarray(make(n), dtype=float)
            d = points.shape[1]
            v0, a0 = examples.DEFAULT_BOUNDS[key]
            vmax, amax = np.full(d, float(v0)), np.full(d, float(a0))
            traj_ip = knotshift.plan(points, vmax, amax, method="interior-point")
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
                )
            )
            log(f"  {label} {n:>4} points: interior-point {out[-1].ip:.4f} s, TOPP {topp}")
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
                f"{r.at_floor} of {r.intervals}",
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


def ip_targets(results: list[PathResult]) -> list[tuple[str, str, str, str]]:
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
        inside = [(r, lab) for r, lab in ratios if r <= IP_TOPP_TARGET]
        short = ", ".join(above) + (" (the eta floor)" if why and above else "")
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


def targets(results: list[PathResult], scale: list[ScaleRow]) -> list[tuple[str, str, str]]:
    """(target, where it stands, met?) rows: issue 6's for the interior-point method, then the
    earlier ones of the sweep."""
    out = [t[:3] for t in ip_targets(results)]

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


def observations(
    results: list[PathResult], scale: list[ScaleRow], counts: list[CountRow] | None = None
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
            f"{ip.duration / bound:.2f}x, sweep {ks.duration / bound:.2f}x). Each of the "
            f"{n_int:,} knot intervals is at least eta = {ETA:g} s, so without removal no "
            f"solution of (8) is shorter than (M + 1) eta = {cam.diag['eta_floor']:.2f} s, "
            "whatever the optimiser: one knot per programmed point puts a floor under the "
            f"motion. The interior-point result has {at_floor:,} of its {n_int:,} intervals at "
            "eta."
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


def plot(results: list[PathResult], scale: list[ScaleRow], out: str) -> str | None:
    """Duration relative to TOPP-RA and planning time per method and path, and the scaling."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.ticker import FixedLocator, FuncFormatter, NullFormatter
    except ImportError as exc:
        return f"plot skipped: cannot import matplotlib ({exc}); `pip install matplotlib`"

    labels = [f"{pr.case.label}\n{pr.shape[0]:,} x {pr.shape[1]}" for pr in results]
    xs = np.arange(len(results))
    fig, axes = plt.subplots(3, 1, figsize=(12, 14))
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

    ax = axes[2]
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
        "Duration against the number of control points: the circle and random_smooth (6-D, "
        f"seed 0) sampled with {', '.join(map(str, COUNT_SIZES))} points, planned by both "
        "knotshift methods, and TOPP-RA (COPP) on the spline through the same points with its "
        "grid chosen as above; durations only.",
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


def markdown(
    results: list[PathResult],
    scale: list[ScaleRow],
    env: list[tuple[str, str]],
    s: Settings,
    elapsed: float,
    missing: list[str],
    counts: list[CountRow] | None = None,
) -> str:
    lines = [
        "# Benchmarks: knotshift against the planners you would use instead",
        "",
        para(
            "How long is the motion, and how long does planning take, with knotshift's two "
            "methods (the interior-point method, the default, and the paper's sweep), against "
            "TOPP-RA, COPP, a general NLP solver (SLSQP on the paper's problem (8)), uniform "
            "scaling, Ruckig stopping at every point and knotshift's own NumPy reference, on "
            "the same points "
            "and the same per-axis bounds, in one run. Every number below was written by that "
            "run of `benches/compare.py`; to rerun it (from the repository root):"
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
            "Issue 6's targets of the interior-point method first, then the earlier ones of the "
            "sweep. 'met' / 'NOT met' are computed from the numbers in this run."
        ),
        "",
        md_table(
            ["target", "measured", "status"],
            [list(t) for t in targets(results, scale)],
            {0, 1},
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
    lines += [
        "## Findings",
        "",
        *[bullet(o) for o in observations(results, scale, counts)],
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


def readme_section(results: list[PathResult], env: list[tuple[str, str]]) -> str:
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
                for target, _, status, short in ip_targets(results)
                if status in ("met", "NOT met")
            ],
            "",
            para(
                "Every method (also uniform scaling, SLSQP on (8) from two starts, Ruckig, "
                "toppra's defaults) with its bound checks and continuity class, the targets "
                "with their numbers, the duration against the number of control points, the "
                "findings, the scaling to 100,000 points, the machine and how to rerun: "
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
    counts: list[CountRow] = []
    if not args.no_counts:
        log("control points")
        counts = bench_counts(log)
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
    for target, measured, status in targets(results, scale):
        print(textwrap.fill(f"[{status}] {target}: {measured}", 100, subsequent_indent="    "))
    print()
    if counts:
        headers, body = count_table(counts)
        print("== duration against the number of control points")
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
    for o in observations(results, scale, counts):
        print(textwrap.fill("- " + o.replace("**", ""), 100, subsequent_indent="  "))
    print()
    print(f"total benchmark time {elapsed:.0f} s")

    if args.write:
        if args.paths or args.no_scaling or args.no_counts:
            print(
                "--write needs the full set of paths, the control-point counts and the scaling "
                "runs; nothing written"
            )
            return 2
        problem = plot(results, scale, os.path.join(REPO, PLOT))
        if problem:
            print(problem)
        with open(os.path.join(REPO, "BENCHMARKS.md"), "w", encoding="utf-8") as f:
            f.write(markdown(results, scale, env, s, elapsed, missing, counts))
        readme = os.path.join(REPO, "README.md")
        with open(readme, encoding="utf-8") as f:
            text = f.read()
        with open(readme, "w", encoding="utf-8") as f:
            f.write(replace_readme_section(text, readme_section(results, env)))
        print("wrote BENCHMARKS.md, README.md (Performance)" + ("" if problem else f", {PLOT}"))
    differ = [pr.case.label for pr in results if "DIFFERS" in (pr.row(M_REF) or Row("")).note]
    if differ:
        print(f"WARNING: knotshift and its reference differ on: {', '.join(differ)}")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
