"""Adapters for the planners that ``compare.py`` measures knotshift against, and the dense
evaluation that checks every result the same way.

Each planner takes the programmed points ``(M, d)`` and per-axis bounds ``vmax``, ``amax``
(arrays of shape ``(d,)``) and returns what it planned; :func:`bspline_check`,
:func:`topp_check` and :func:`ruckig_check` evaluate a result densely and report its largest
``|v_i| / V_i`` and ``|a_i| / A_i`` and the jumps of velocity and acceleration at its
breakpoints, from which :func:`continuity_class` names its class (C0, C1, C2).

The peers are optional: :data:`AVAILABLE` says which imported, :data:`MISSING` why the others
did not (``pip install toppra copp-py ruckig``). Nothing here defines a path; the paths are
``knotshift.examples``.
"""

from __future__ import annotations

import importlib
import importlib.metadata
import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.interpolate import BSpline, CubicSpline
from scipy.optimize import minimize
from scipy.spatial import cKDTree

from knotshift import reference

# --------------------------------------------------------------------------------------------
# Optional peers
# --------------------------------------------------------------------------------------------

#: Import name -> (PyPI name, what it is used for).
OPTIONAL = {
    "toppra": ("toppra", "TOPP-RA (the toppra package)"),
    "copp_py": ("copp-py", "COPP (Rust TOPP-RA, the copp-py package)"),
    "ruckig": ("ruckig", "Ruckig stopping at each point"),
}

AVAILABLE: dict[str, Any] = {}
MISSING: dict[str, str] = {}

for _mod, (_dist, _what) in OPTIONAL.items():
    try:
        AVAILABLE[_mod] = importlib.import_module(_mod)
    except Exception as _exc:  # ImportError, or a broken install
        MISSING[_mod] = (
            f"{_what} skipped: cannot import {_mod} ({type(_exc).__name__}: {_exc}); "
            f"`pip install {_dist}`"
        )

if "toppra" in AVAILABLE:
    import toppra.algorithm as _ta_algo
    import toppra.constraint as _ta_constraint
    import toppra.interpolator as _ta_interp

    logging.getLogger("toppra").setLevel(logging.ERROR)


def version_of(dist: str) -> str:
    """Installed version of a distribution, or ``"not installed"``."""
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return "not installed"


# --------------------------------------------------------------------------------------------
# Dense evaluation
# --------------------------------------------------------------------------------------------

#: Samples per curve piece (knot span, grid segment, Ruckig segment), ends included.
SAMPLES = 32
#: A velocity or acceleration jump below this fraction of its bound counts as continuous.
JUMP_TOL = 1e-6


@dataclass
class Check:
    """What dense evaluation found: largest ratios to the bounds and jumps at breakpoints.

    The motion is taken as embedded in standstill before its start and after its end, so a
    nonzero velocity or acceleration at an end counts as a jump there (the drives see it)."""

    v_ratio: float
    a_ratio: float
    #: Largest jump of a velocity component (at a breakpoint or an end), over its bound.
    v_jump: float
    #: Largest jump of an acceleration component (at a breakpoint or an end), over its bound.
    a_jump: float
    #: Largest velocity component at either end over its bound (0: starts and stops at rest).
    v_end: float
    #: Largest acceleration component at either end over its bound.
    a_end: float
    samples: int
    #: Peak |jerk| per axis where it is defined (B-splines: piecewise constant).
    jerk: np.ndarray | None = None

    @property
    def at_rest(self) -> bool:
        return self.v_end <= 1e-9

    def cls(self) -> str:
        return continuity_class(self.v_jump, self.a_jump)


def _make_check(
    v: np.ndarray,
    a: np.ndarray,
    ends: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    v_jumps: np.ndarray,
    a_jumps: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
    jerk: np.ndarray | None = None,
) -> Check:
    """``v``, ``a``: samples ``(..., d)``; ``ends``: velocity and acceleration at the start and
    at the end; ``v_jumps``, ``a_jumps``: differences at interior breakpoints ``(..., d)``."""
    v0, a0, v1, a1 = ends
    v_end = float(max(np.max(np.abs(v0) / vmax), np.max(np.abs(v1) / vmax)))
    a_end = float(max(np.max(np.abs(a0) / amax), np.max(np.abs(a1) / amax)))
    vj = float(np.max(np.abs(v_jumps) / vmax)) if v_jumps.size else 0.0
    aj = float(np.max(np.abs(a_jumps) / amax)) if a_jumps.size else 0.0
    return Check(
        float(np.max(np.abs(v) / vmax)),
        float(np.max(np.abs(a) / amax)),
        max(vj, v_end),
        max(aj, a_end),
        v_end,
        a_end,
        int(v.size // v.shape[-1]),
        jerk,
    )


def continuity_class(v_jump: float, a_jump: float) -> str:
    """C2 if neither velocity nor acceleration jumps (within :data:`JUMP_TOL` of the bound),
    C1 if only the acceleration does, C0 otherwise."""
    if a_jump <= JUMP_TOL and v_jump <= JUMP_TOL:
        return "C2"
    if v_jump <= JUMP_TOL:
        return "C1"
    return "C0"


def bspline_check(knots: np.ndarray, cps: np.ndarray, vmax: np.ndarray, amax: np.ndarray) -> Check:
    """Dense evaluation of a clamped cubic B-spline motion (any of the knot-based planners).

    On every knot span of positive length, the value, velocity, acceleration and (constant)
    jerk at its left end come from scipy's ``BSpline``; the velocity and acceleration are then
    evaluated at :data:`SAMPLES` points of the span and at the velocity's stationary point in
    it, and the left limits at the span's right end give the jumps at each interior knot.
    """
    knots = np.asarray(knots, float)
    cps = np.asarray(cps, float)
    spl = BSpline(knots, cps, 3)
    d1, d2, d3 = spl.derivative(1), spl.derivative(2), spl.derivative(3)
    br = np.unique(knots)
    left, widths = br[:-1], np.diff(br)
    v0, a0, j0 = d1(left), d2(left), d3(left)  # right limits at each span's left end
    tau = widths[:, None] * np.linspace(0.0, 1.0, SAMPLES)[None, :]  # (P, S)
    v = (
        v0[:, None, :]
        + a0[:, None, :] * tau[..., None]
        + 0.5 * j0[:, None, :] * tau[..., None] ** 2
    )
    a = a0[:, None, :] + j0[:, None, :] * tau[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        ts = -a0 / j0
    inside = np.isfinite(ts) & (ts > 0) & (ts < widths[:, None])
    v_stat = np.where(inside, v0 - 0.5 * a0 * a0 / np.where(j0 == 0, 1.0, j0), 0.0)
    # Left limits at each span's right end against the right limits of the next span.
    w = widths[:, None]
    v_left = v0 + a0 * w + 0.5 * j0 * w * w
    a_left = a0 + j0 * w
    samples_v = np.concatenate([v.reshape(-1, v.shape[-1]), v_stat])
    return _make_check(
        samples_v,
        a.reshape(-1, a.shape[-1]),
        (v0[0], a0[0], v_left[-1], a_left[-1]),
        v_left[:-1] - v0[1:],
        a_left[:-1] - a0[1:],
        vmax,
        amax,
        np.max(np.abs(j0), axis=0),
    )


def topp_check(
    spline: Any, ss: np.ndarray, x: np.ndarray, vmax: np.ndarray, amax: np.ndarray
) -> Check:
    """Dense evaluation of a TOPP time law on a path ``q(s)`` (``spline(s, nu)``).

    TOPP-RA's solution is ``x = ds/dt^2`` at the grid points, linear in ``s`` between them (the
    path acceleration ``u = d2s/dt2`` constant on each segment), so the motion is exactly
    ``v = q'(s) sqrt(x)``, ``a = q''(s) x + q'(s) u``. Evaluated at :data:`SAMPLES` points of
    every segment; the acceleration jumps where ``u`` changes at a grid point.
    """
    ss = np.asarray(ss, float)
    x = np.maximum(np.asarray(x, float), 0.0)
    u = 0.5 * np.diff(x) / np.diff(ss)
    frac = np.linspace(0.0, 1.0, SAMPLES)
    s = ss[:-1, None] + np.diff(ss)[:, None] * frac[None, :]
    xs = np.maximum(x[:-1, None] + 2.0 * u[:, None] * (s - ss[:-1, None]), 0.0)
    q1 = spline(s.ravel(), 1).reshape(*s.shape, -1)
    q2 = spline(s.ravel(), 2).reshape(*s.shape, -1)
    v = q1 * np.sqrt(xs)[..., None]
    a = q2 * xs[..., None] + q1 * u[:, None, None]
    # At interior grid points: left limit (segment k-1 at its end) vs right limit (segment k).
    return _make_check(
        v.reshape(-1, v.shape[-1]),
        a.reshape(-1, a.shape[-1]),
        (v[0, 0], a[0, 0], v[-1, -1], a[-1, -1]),
        v[:-1, -1] - v[1:, 0],
        a[:-1, -1] - a[1:, 0],
        vmax,
        amax,
    )


def spline_traj_check(traj: Any, vmax: np.ndarray, amax: np.ndarray) -> Check:
    """Dense evaluation of toppra's default output (``ParametrizeSpline``: a cubic spline in
    time through the grid points), at :data:`SAMPLES` points per piece."""
    cs = traj.cspl
    br = np.asarray(cs.x, float)
    frac = np.linspace(0.0, 1.0, SAMPLES)
    t = (br[:-1, None] + np.diff(br)[:, None] * frac[None, :]).ravel()
    v, a = cs(t, 1), cs(t, 2)
    # A CubicSpline is C2 by construction; the jumps are measured from its pieces anyway:
    # piece k's left limits at its end against piece k + 1's values at its start.
    c = cs.c  # (4, P, d), local power basis
    h = np.diff(br)[:, None]
    a_left = 6.0 * c[0] * h + 2.0 * c[1]
    v_left = 3.0 * c[0] * h * h + 2.0 * c[1] * h + c[2]
    return _make_check(
        v,
        a,
        (v[0], a[0], v[-1], a[-1]),
        v_left[:-1] - c[2][1:],
        a_left[:-1] - 2.0 * c[1][1:],
        vmax,
        amax,
    )


# --------------------------------------------------------------------------------------------
# Uniform scaling (the planner's start)
# --------------------------------------------------------------------------------------------


def control_points(points: np.ndarray) -> np.ndarray:
    """The planner's control points: repeated rows merged, first and last point tripled (the
    reference's own functions, so every knot-based method uses the same ``x_0..x_N``)."""
    kept, _, _ = reference.dedupe_points(np.asarray(points, float))
    x, _ = reference.tripled_control_points(kept)
    return np.array(x)


def _ratios(
    x: np.ndarray, h: np.ndarray, vlim: np.ndarray, alim: np.ndarray
) -> tuple[float, float]:
    """Largest ``|x1| / vlim`` and ``|x2| / alim`` for intervals ``h`` (length ``N + 4``)."""
    t = np.concatenate([[0.0], np.cumsum(h)])
    n = x.shape[0] - 1
    k = np.arange(1, n + 1)
    x1 = (x[1:] - x[:-1]) / (t[k + 3] - t[k])[:, None]
    k2 = np.arange(2, n + 1)
    x2 = (x1[1:] - x1[:-1]) / (t[k2 + 2] - t[k2])[:, None]
    return float(np.max(np.abs(x1) / vlim)), float(np.max(np.abs(x2) / alim))


def uniform_stretch(
    x: np.ndarray, vmax: np.ndarray, amax: np.ndarray, eta: float
) -> tuple[np.ndarray, float]:
    """Uniform knots stretched by the smallest factor making the bounds hold (velocity scales
    with ``1/lambda``, acceleration with ``1/lambda^2``), vectorised NumPy. Returns the knots
    and ``lambda``; the same rule as ``reference.initial_intervals`` (which loops in Python)."""
    n = x.shape[0] - 1
    vlim, alim = vmax / 3.0, amax / 6.0
    h = np.zeros(n + 4)
    h[3 : n + 1] = 1.0
    rv, ra = _ratios(x, h, vlim, alim)
    lam = max(rv, math.sqrt(ra), eta)
    for _ in range(64):  # rounding can leave a ratio a hair above 1
        h[3 : n + 1] = lam
        rv, ra = _ratios(x, h, vlim, alim)
        if rv <= 1.0 and ra <= 1.0:
            break
        lam *= 1.0 + 4.0 * np.finfo(float).eps
    return np.concatenate([[0.0], np.cumsum(h)]), lam


def uniform_plan(
    points: np.ndarray, vmax: np.ndarray, amax: np.ndarray, eta: float
) -> tuple[np.ndarray, np.ndarray, float]:
    """Uniform scaling as a planner, vectorised: merge repeated consecutive rows, triple the
    ends, stretch uniform knots (:func:`uniform_stretch`). Returns knots, control points and
    the interval ``lambda``."""
    p = np.asarray(points, float)
    keep = np.concatenate([[True], np.any(p[1:] != p[:-1], axis=1)])
    p = p[keep]
    x = np.concatenate([p[:1], p[:1], p, p[-1:], p[-1:]])
    knots, lam = uniform_stretch(x, vmax, amax, eta)
    return knots, x, lam


# --------------------------------------------------------------------------------------------
# SLSQP on problem (8)
# --------------------------------------------------------------------------------------------


class Problem8:
    """Problem (8) for fixed control points ``x_0..x_N``: minimise ``sum h_3..h_N`` subject to
    ``3 |x1_k,i| <= V_i`` (``k = 1..N``), ``6 |x2_k,i| <= A_i`` (``k = 2..N``), ``h >= eta``.

    Each constraint is multiplied by its (positive) knot difference, which leaves the feasible
    set unchanged: the velocity constraints become linear, ``t_{k+3} - t_k >= |x_k - x_{k-1}|_i
    / (V_i / 3)``, and the acceleration ones read ``t_{k+2} - t_k >= +-(x1_k - x1_{k-1})_i /
    (A_i / 6)``, in seconds. Jacobians are analytic (dense, as SLSQP wants them).
    """

    def __init__(self, x: np.ndarray, vmax: np.ndarray, amax: np.ndarray, eta: float) -> None:
        self.x = x
        self.n = x.shape[0] - 1
        self.nv = self.n - 2  # h_3..h_N
        self.vlim, self.alim, self.eta = vmax / 3.0, amax / 6.0, eta
        self.dx = x[1:] - x[:-1]  # row k-1: x_k - x_{k-1}, k = 1..N
        n = self.n
        cols = np.arange(3, n + 1)  # the interval each variable is

        def span_matrix(ks: np.ndarray, width: int) -> np.ndarray:
            # row r: 1 where interval j is in [k, k + width) and is a variable
            j = cols[None, :]
            k = ks[:, None]
            return ((j >= k) & (j < k + width)).astype(float)

        self.m1 = span_matrix(np.arange(1, n + 1), 3)  # t_{k+3} - t_k
        self.m2 = span_matrix(np.arange(2, n + 1), 2)  # t_{k+2} - t_k
        need = np.max(np.abs(self.dx) / self.vlim, axis=1)
        keep = need > 0
        self.av, self.bv = self.m1[keep], need[keep]

    def _x1(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s1 = self.m1 @ z
        return self.dx / s1[:, None], s1

    def acc(self, z: np.ndarray) -> np.ndarray:
        x1, _ = self._x1(z)
        s2 = self.m2 @ z
        dif = (x1[1:] - x1[:-1]) / self.alim
        return np.concatenate([(s2[:, None] - dif).ravel(), (s2[:, None] + dif).ravel()])

    def acc_jac(self, z: np.ndarray) -> np.ndarray:
        x1, s1 = self._x1(z)
        c = -(x1 / s1[:, None]) / self.alim  # d(x1_k,i / alim_i) / d(t_{k+3} - t_k)
        jd = c[1:, :, None] * self.m1[1:, None, :] - c[:-1, :, None] * self.m1[:-1, None, :]
        j_minus = self.m2[:, None, :] - jd
        j_plus = self.m2[:, None, :] + jd
        return np.concatenate([j_minus.reshape(-1, self.nv), j_plus.reshape(-1, self.nv)])

    def min_slack(self, z: np.ndarray) -> float:
        return float(min(np.min(self.av @ z - self.bv), np.min(self.acc(z)), np.min(z - self.eta)))

    def knots(self, z: np.ndarray) -> np.ndarray:
        h = np.zeros(self.n + 4)
        h[3 : self.n + 1] = z
        return np.concatenate([[0.0], np.cumsum(h)])


@dataclass
class SlsqpResult:
    knots: np.ndarray
    duration: float
    iterations: int
    time_limited: bool
    success: bool
    message: str
    min_slack: float


def slsqp_plan(
    problem: Problem8, z0: np.ndarray, time_limit: float, maxiter: int = 1000
) -> SlsqpResult:
    """scipy's SLSQP on (8) from the intervals ``z0`` (``h_3..h_N``), stopped after
    ``time_limit`` seconds (then the last iterate is returned, marked ``time_limited``)."""
    start = time.perf_counter()
    state = {"it": 0, "limited": False}

    def callback(intermediate_result: Any) -> None:
        state["it"] += 1
        if time.perf_counter() - start > time_limit:
            state["limited"] = True
            raise StopIteration

    cons = [
        {"type": "ineq", "fun": lambda z: problem.av @ z - problem.bv, "jac": lambda z: problem.av},
        {"type": "ineq", "fun": problem.acc, "jac": problem.acc_jac},
    ]
    res = minimize(
        lambda z: float(np.sum(z)),
        np.asarray(z0, float),
        jac=lambda z: np.ones_like(z),
        method="SLSQP",
        bounds=[(problem.eta, None)] * problem.nv,
        constraints=cons,
        callback=callback,
        options={"maxiter": maxiter, "ftol": 1e-10},
    )
    z = np.maximum(res.x, problem.eta)
    return SlsqpResult(
        problem.knots(z),
        float(np.sum(z)),
        int(res.nit),
        bool(state["limited"]),
        bool(res.success),
        str(res.message),
        problem.min_slack(z),
    )


# --------------------------------------------------------------------------------------------
# TOPP-RA (toppra) and COPP (copp-py) on the same spline through the points
# --------------------------------------------------------------------------------------------


def path_parameter(m: int) -> np.ndarray:
    """Waypoint parameters ``s_j = j / (M - 1)``: the path is the not-a-knot cubic spline
    through the points at these parameters, for TOPP-RA and COPP alike."""
    return np.linspace(0.0, 1.0, m)


def refined_grid(m: int, r: int) -> np.ndarray:
    """Grid points: every waypoint parameter, each interval split into ``r`` equal parts."""
    return np.linspace(0.0, 1.0, (m - 1) * r + 1)


@dataclass
class ToppResult:
    duration: float
    gridpoints: np.ndarray
    x: np.ndarray  # (ds/dt)^2 at the grid points
    path: Any  # callable path(s, nu)
    trajectory: Any = None
    solver_time: float | None = None


def toppra_plan(
    points: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
    gridpoints: np.ndarray | None,
    parametrizer: str = "ParametrizeConstAccel",
) -> ToppResult:
    """toppra: ``SplineInterpolator`` through the points, joint velocity and acceleration
    constraints (toppra's default interpolation discretisation), the seidel LP solver, rest to
    rest; ``gridpoints=None`` lets toppra propose its grid. ``ParametrizeConstAccel`` returns
    the exact TOPP time law (piecewise constant path acceleration: C1); toppra's default
    ``ParametrizeSpline`` re-fits a cubic spline in time through the grid points."""
    path = _ta_interp.SplineInterpolator(path_parameter(points.shape[0]), points)
    vel = _ta_constraint.JointVelocityConstraint(vmax)
    acc = _ta_constraint.JointAccelerationConstraint(amax)
    inst = _ta_algo.TOPPRA(
        [vel, acc], path, gridpoints=gridpoints, solver_wrapper="seidel", parametrizer=parametrizer
    )
    traj = inst.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise RuntimeError(f"toppra failed: {inst.problem_data.return_code}")
    data = inst.problem_data
    return ToppResult(
        float(traj.duration),
        np.asarray(data.gridpoints, float),
        np.asarray(data.sd_vec, float) ** 2,
        path,
        traj,
    )


def copp_plan(
    points: np.ndarray, vmax: np.ndarray, amax: np.ndarray, gridpoints: np.ndarray
) -> ToppResult:
    """copp-py's TOPP2-RA on the same path as :func:`toppra_plan` (scipy's not-a-knot
    ``CubicSpline``, which toppra's ``SplineInterpolator`` wraps) and the same grid: the path
    derivatives at the grid points go into a ``copp.Robot`` with symmetric per-axis velocity and
    acceleration limits, solved with ``a(0) = a(1) = 0`` and integrated to time by
    ``s_to_t_topp2``. ``solver_time`` is the solve and the integration alone."""
    copp = AVAILABLE["copp_py"]
    spline = CubicSpline(path_parameter(points.shape[0]), points)
    ss = gridpoints
    n = ss.size
    q, dq, ddq = spline(ss), spline(ss, 1), spline(ss, 2)
    robot = copp.Robot(points.shape[1], capacity=n)
    robot.append_s(ss)
    robot.set_q(q, dq, ddq, 0)
    robot.add_velocity_limits(vmax, -vmax, start_idx_s=0, length=n)
    robot.add_acceleration_limits(amax, -amax, start_idx_s=0, length=n)
    problem = copp.solver.topp2_ra.Problem(
        robot.constraints, idx_s_interval=(0, n - 1), a_boundary=(0.0, 0.0)
    )
    t0 = time.perf_counter()
    a = copp.solver.topp2_ra.solve(problem)
    t_final, _ = copp.interpolation.s_to_t_topp2(ss, a, 0.0)
    solver = time.perf_counter() - t0
    return ToppResult(float(t_final), ss, np.asarray(a, float), spline, solver_time=solver)


# --------------------------------------------------------------------------------------------
# COPP's jerk-limited solver (TOPP3-SOCP) on the same spline
# --------------------------------------------------------------------------------------------


@dataclass
class Topp3Result:
    """A TOPP3 profile on the grid: ``a = (ds/dt)^2`` and ``b = d2s/dt2`` at the nodes, the
    stationary boundary blocks ``(start, end)``, the durations after each SOCP iteration and
    the cumulative wall times of the stages (spline and sampling plus TOPP2-RA, then each
    SOCP with its integration to time)."""

    duration: float
    gridpoints: np.ndarray
    a: np.ndarray
    b: np.ndarray
    num_stationary: tuple[int, int]
    path: Any  # scipy CubicSpline, path(s, nu)
    durations: list[float]  # after SOCP iteration 1, 2, ...
    stage_times: list[float]  # cumulative: TOPP2-RA done, SOCP 1 done, SOCP 2 done, ...
    topp2_duration: float  # the TOPP2-RA profile it started from (no jerk bound)


def copp3_plan(
    points: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
    jmax: np.ndarray,
    gridpoints: np.ndarray,
    iterations: int = 2,
) -> Topp3Result:
    """copp-py's jerk-limited time-optimal solver, ``copp.solver.topp3_socp``, on the path of
    :func:`copp_plan` (scipy's not-a-knot ``CubicSpline`` through the points at
    :func:`path_parameter`) and the grid ``gridpoints``, the way copp's own example
    (``examples/topp3_socp.rs``) runs it:

    1. the path derivatives up to the third at the grid points into a ``copp.Robot`` with
       symmetric per-axis velocity, acceleration and jerk limits;
    2. TOPP2-RA (velocity and acceleration only) for a feasible reference profile; its ``a``
       replaces the first-order bounds (``amax_substitute``, copp's optional step for a less
       conservative TOPP3);
    3. TOPP3-SOCP (Clarabel) with the jerk rows linearised at that profile, rest to rest
       (``a = b = 0`` at both ends, one stationary interval each: copp's default), then
       ``iterations - 1`` more SOCPs linearised at the previous result (``b_linearization``
       too, as copp recommends): sequential convex programming;
    4. ``s_to_t_topp3`` for the duration.

    COPP's third-order constraint is ``sqrt(a) (q3 a + 3 q2 b + q1 c) <= J`` (``q1, q2, q3``
    the path derivatives, ``c = db/ds``), imposed at the grid nodes only (with ``c`` of both
    adjacent segments), its tangent in ``a`` conservative there; between the nodes the jerk is
    not constrained (:func:`topp3_check` measures it)."""
    copp = AVAILABLE["copp_py"]
    start = time.perf_counter()
    spline = CubicSpline(path_parameter(points.shape[0]), points)
    ss = gridpoints
    n = ss.size
    robot = copp.Robot(points.shape[1], capacity=n)
    robot.append_s(ss)
    robot.set_q(spline(ss), spline(ss, 1), spline(ss, 2), 0, dddq=spline(ss, 3))
    robot.add_velocity_limits(vmax, -vmax, start_idx_s=0, length=n)
    robot.add_acceleration_limits(amax, -amax, start_idx_s=0, length=n)
    robot.add_jerk_limits(jmax, -jmax, start_idx_s=0, length=n)
    problem2 = copp.solver.topp2_ra.Problem(
        robot.constraints, idx_s_interval=(0, n - 1), a_boundary=(0.0, 0.0)
    )
    a2 = np.asarray(copp.solver.topp2_ra.solve(problem2), float)
    t2, _ = copp.interpolation.s_to_t_topp2(ss, a2, 0.0)
    robot.constraints.amax_substitute(a2, 0)
    stages = [time.perf_counter() - start]
    a_lin, b_lin = a2, None
    durations: list[float] = []
    profile = None
    for _ in range(iterations):
        extra = {} if b_lin is None else {"b_linearization": b_lin}
        problem3 = copp.solver.topp3_socp.Problem(
            robot.constraints,
            a_lin,
            idx_s_start=0,
            a_boundary=(0.0, 0.0),
            b_boundary=(0.0, 0.0),
            num_stationary_max=1,
            **extra,
        )
        profile = copp.solver.topp3_socp.solve(problem3)
        t_final, _ = copp.interpolation.s_to_t_topp3(ss, profile, 0.0)
        durations.append(float(t_final))
        stages.append(time.perf_counter() - start)
        a_lin, b_lin = profile.a, profile.b
    assert profile is not None
    return Topp3Result(
        durations[-1],
        ss,
        np.asarray(profile.a, float),
        np.asarray(profile.b, float),
        tuple(profile.num_stationary),
        spline,
        durations,
        stages,
        float(t2),
    )


@dataclass
class JerkCheck:
    """Dense evaluation with the jerk: the :class:`Check`, and the largest ``|j_i| / J_i``
    everywhere and at the grid nodes alone (where a TOPP3 solver imposes it)."""

    check: Check
    j_ratio: float
    j_ratio_nodes: float | None = None


def topp3_check(
    res: Topp3Result, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray
) -> JerkCheck:
    """Dense evaluation of a TOPP3 profile, with the motion between the nodes exactly as
    copp's own interpolation defines it (``copp3/interpolation.rs``, ``s_to_t_topp3``):

    - on a moving segment ``[s_k, s_k+1]`` the path acceleration ``b`` is linear in ``s``, so
      ``a(s) = a_k + 2 b_k x + c_k x^2`` with ``x = s - s_k``, ``c_k = (b_k+1 - b_k) / ds``;
      then ``ds/dt = sqrt(a)``, ``d2s/dt2 = b(s)``, ``d3s/dt3 = c_k sqrt(a)``;
    - on a stationary boundary block ``s = s_0 + k t^3`` (constant ``d3s/dt3 = 6 k``), ``k =
      a_m^(3/2) / (27 (s_m - s_0)^2)`` with ``m`` the block's inner node (mirrored at the end).

    The motion is ``v = q1 sd``, ``a = q2 sd^2 + q1 sdd``, ``j = q3 sd^3 + 3 q2 sd sdd + q1
    sddd`` (``q1, q2, q3`` the path derivatives), at :data:`SAMPLES` points of every segment,
    just inside its ends, so that the piecewise constant ``q3`` of the cubic spline is the
    segment's own. ``j_ratio_nodes`` is the jerk at the nodes as COPP constrains it (``q3``
    sampled at the node, the exact ``sqrt(a)``, ``c`` of either adjacent segment); what
    ``j_ratio`` exceeds it by lies between the grid points. Velocity and acceleration jumps
    at the nodes are the differences of the adjacent segments' end values."""
    ss, a, b = res.gridpoints, np.maximum(res.a, 0.0), res.b
    h0, h1 = res.num_stationary
    n = ss.size - 1
    spl = res.path
    frac = np.linspace(1e-9, 1.0 - 1e-9, SAMPLES)
    vs, accs, jerks, firsts, lasts = [], [], [], [], []

    def motion(s: np.ndarray, sd: np.ndarray, sdd: np.ndarray, sddd: np.ndarray) -> None:
        """Samples ``(segments, SAMPLES)`` of s and its time derivatives, in the order of s."""
        q1, q2, q3 = (spl(s.ravel(), k).reshape(*s.shape, -1) for k in (1, 2, 3))
        sd, sdd, sddd = sd[..., None], sdd[..., None], sddd[..., None]
        v = q1 * sd
        acc = q2 * sd * sd + q1 * sdd
        jerk = q3 * sd**3 + 3.0 * q2 * sd * sdd + q1 * sddd
        vs.append(v.reshape(-1, v.shape[-1]))
        accs.append(acc.reshape(-1, acc.shape[-1]))
        jerks.append(jerk.reshape(-1, jerk.shape[-1]))
        firsts.append((v[:, 0], acc[:, 0]))
        lasts.append((v[:, -1], acc[:, -1]))

    def stationary(nodes: np.ndarray, inner: int, outer: int) -> None:
        """The block between ``outer`` (an end of the path) and ``inner``: ``s = s_outer +- k
        tau^3``, ``tau`` the time from (start) or to (end) the path's end; ``nodes`` in the
        order of s."""
        k = a[inner] ** 1.5 / (27.0 * (ss[inner] - ss[outer]) ** 2)
        sign = 1.0 if inner > outer else -1.0  # start: s grows with tau; end: tau runs down
        tau_nodes = np.cbrt(np.abs(ss[nodes] - ss[outer]) / k)
        tau = tau_nodes[:-1, None] + np.diff(tau_nodes)[:, None] * frac[None, :]
        s = np.clip(ss[outer] + sign * k * tau**3, ss[0], ss[-1])
        motion(s, 3.0 * k * tau**2, sign * 6.0 * k * tau, np.full_like(tau, 6.0 * k))

    if h0:
        stationary(np.arange(0, h0 + 1), h0, 0)
    seg = np.arange(h0, n - h1)
    ds = ss[seg + 1] - ss[seg]
    c = (b[seg + 1] - b[seg]) / ds
    x = ds[:, None] * frac[None, :]
    sd = np.sqrt(np.maximum(a[seg, None] + 2.0 * b[seg, None] * x + c[:, None] * x * x, 0.0))
    motion(ss[seg, None] + x, sd, b[seg, None] + c[:, None] * x, c[:, None] * sd)
    if h1:
        stationary(np.arange(n - h1, n + 1), n - h1, n)
    v_first = np.concatenate([f[0] for f in firsts])
    a_first = np.concatenate([f[1] for f in firsts])
    v_last = np.concatenate([f[0] for f in lasts])
    a_last = np.concatenate([f[1] for f in lasts])
    jerk = np.concatenate(jerks)
    ck = _make_check(
        np.concatenate(vs),
        np.concatenate(accs),
        (v_first[0], a_first[0], v_last[-1], a_last[-1]),
        v_last[:-1] - v_first[1:],
        a_last[:-1] - a_first[1:],
        vmax,
        amax,
        np.max(np.abs(jerk), axis=0),
    )
    # The jerk at the nodes of the moving segments, as COPP constrains it.
    k_nodes = np.arange(h0, n - h1 + 1)
    sk = np.sqrt(a[k_nodes])[:, None]
    q1, q2, q3 = (spl(ss[k_nodes], k) for k in (1, 2, 3))
    c_all = (b[1:] - b[:-1]) / np.diff(ss)
    worst = 0.0
    for side in (-1, 0):  # c of the segment left of the node, then right of it
        idx = k_nodes + side
        ok = (idx >= h0) & (idx < n - h1)
        cc = c_all[np.clip(idx, 0, n - 1)][:, None]
        jn = sk * (q3 * sk * sk + 3.0 * q2 * b[k_nodes, None] + q1 * cc)
        if ok.any():
            worst = max(worst, float(np.max(np.abs(jn[ok]) / jmax)))
    return JerkCheck(ck, float(np.max(np.abs(jerk) / jmax)), worst)


# --------------------------------------------------------------------------------------------
# Ruckig, stopping at every point
# --------------------------------------------------------------------------------------------


@dataclass
class RuckigResult:
    duration: float
    segments: list[Any] = field(default_factory=list)


def ruckig_plan(
    points: np.ndarray, vmax: np.ndarray, amax: np.ndarray, jmax: np.ndarray
) -> RuckigResult:
    """One Ruckig rest-to-rest trajectory per segment of the polyline, phase-synchronised (so
    it moves along the straight segment), jerk limited by ``jmax`` per axis."""
    rk = AVAILABLE["ruckig"]
    d = points.shape[1]
    otg = rk.Ruckig(d)
    inp = rk.InputParameter(d)
    inp.max_velocity = vmax.tolist()
    inp.max_acceleration = amax.tolist()
    inp.max_jerk = jmax.tolist()
    inp.synchronization = rk.Synchronization.Phase
    rows = points.tolist()
    segs = []
    total = 0.0
    for k in range(len(rows) - 1):
        inp.current_position = rows[k]
        inp.target_position = rows[k + 1]
        traj = rk.Trajectory(d)
        res = otg.calculate(inp, traj)
        if res not in (rk.Result.Working, rk.Result.Finished):
            raise RuntimeError(f"ruckig failed on segment {k}: {res}")
        segs.append(traj)
        total += traj.duration
    return RuckigResult(total, segs)


def ruckig_check(result: RuckigResult, vmax: np.ndarray, amax: np.ndarray) -> Check:
    """Ruckig's segments sampled at :data:`SAMPLES` times each (``Trajectory.at_time``). Every
    segment starts and ends at rest with zero acceleration, so the joins are continuous; inside
    a segment the jerk is bounded, so the acceleration is continuous (C2)."""
    frac = np.linspace(0.0, 1.0, SAMPLES)
    vs, as_, first, last = [], [], [], []
    for traj in result.segments:
        dur = traj.duration
        samples = [traj.at_time(float(f * dur)) for f in frac]
        v = np.array([s[1] for s in samples])
        a = np.array([s[2] for s in samples])
        vs.append(v)
        as_.append(a)
        first.append((v[0], a[0]))
        last.append((v[-1], a[-1]))
    v = np.concatenate(vs)
    a = np.concatenate(as_)
    v_jumps = np.array([last[k][0] - first[k + 1][0] for k in range(len(vs) - 1)])
    a_jumps = np.array([last[k][1] - first[k + 1][1] for k in range(len(vs) - 1)])
    ends = (first[0][0], first[0][1], last[-1][0], last[-1][1])
    return _make_check(v, a, ends, v_jumps, a_jumps, vmax, amax, ruckig_jerk(result))


def ruckig_jerk(result: RuckigResult) -> np.ndarray:
    """Peak |jerk| per axis of Ruckig's segments, exactly: the jerk of every phase of positive
    length in its profiles (``Trajectory.profiles[section][axis].j`` and ``.t``)."""
    peak = None
    for traj in result.segments:
        for section in traj.profiles:
            js = np.array(
                [max((abs(j) for j, t in zip(pr.j, pr.t) if t > 0), default=0.0) for pr in section]
            )
            peak = js if peak is None else np.maximum(peak, js)
    return np.zeros(0) if peak is None else peak


# --------------------------------------------------------------------------------------------
# Contour error against a polyline
# --------------------------------------------------------------------------------------------


def _to_polyline(points: np.ndarray, poly: np.ndarray, tree: cKDTree, k: int) -> np.ndarray:
    """Distance of every point to the polyline ``poly``: exact point-to-segment distances to
    the segments at the ``k`` vertices nearest to it (``tree`` holds the vertices)."""
    m = poly.shape[0]
    _, idx = tree.query(points, k=min(k, m))
    idx = np.asarray(idx).reshape(points.shape[0], -1)
    seg = np.clip(np.concatenate([idx - 1, idx], axis=1), 0, m - 2)
    out = np.empty(points.shape[0])
    for lo in range(0, points.shape[0], 20_000):
        p = points[lo : lo + 20_000, None, :]
        a, b = poly[seg[lo : lo + 20_000]], poly[seg[lo : lo + 20_000] + 1]
        ab = b - a
        u = np.clip(
            np.einsum("pkd,pkd->pk", p - a, ab)
            / np.maximum(np.einsum("pkd,pkd->pk", ab, ab), 1e-300),
            0.0,
            1.0,
        )
        out[lo : lo + 20_000] = np.min(np.linalg.norm(p - a - u[..., None] * ab, axis=-1), axis=1)
    return out


def polyline_hausdorff(curve: np.ndarray, poly: np.ndarray, k: int = 8) -> float:
    """Sampled Hausdorff distance (both directions) between a curve given by dense samples
    ``curve`` (taken as the polyline through them) and the polyline ``poly``: the largest
    distance of a curve sample from ``poly`` and of a point of ``poly`` (its vertices and three
    points inside every segment) from the curve's polyline. Exact point-to-segment distances
    to the segments at the ``k`` nearest vertices (a k-d tree), so it runs in O(n log n);
    ``knotshift.contour.deviation`` certifies the same quantity, in about 5 s on 10,000
    segments."""
    curve = np.asarray(curve, float)
    poly = np.asarray(poly, float)
    fwd = _to_polyline(curve, poly, cKDTree(poly), k)
    inner = (
        poly[:-1, None, :]
        + (poly[1:] - poly[:-1])[:, None, :] * np.array([0.25, 0.5, 0.75])[None, :, None]
    )
    probe = np.concatenate([poly, inner.reshape(-1, poly.shape[1])])
    back = _to_polyline(probe, curve, cKDTree(curve), k)
    return float(max(np.max(fwd), np.max(back)))
