"""The planners' Python entry points."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._inputs import as_bound, as_count, as_flag, as_method, as_norm, as_points, as_real
from ._trajectory import PlanStats, Trajectory
from .kinematics import TwoLinkArm


def plan(
    points: Any,
    vmax: Any,
    amax: Any,
    *,
    eta: float = 0.005,
    eps: float = 1e-6,
    remove_knots: bool = True,
    tolerance: float | None = None,
    norm: str = "axis",
    max_sweeps: int = 1000,
    arm: TwoLinkArm | None = None,
    method: str = "interior-point",
    jmax: Any = None,
    exact_velocity: bool = False,
    decimate: bool = True,
    multistart: bool = False,
) -> Trajectory:
    r"""Plan a rest-to-rest C2 motion through the programmed points (Hoffmann & Sauer 2006).

    The motion is the clamped cubic B-spline :math:`x(t) = \sum_j x_j N^3_j(t \mid T)` whose
    control points are the programmed points, the first and last tripled so that it starts and
    ends at rest. Its knots start uniform, stretched by the smallest factor that makes the
    bounds hold, and are then shifted by sweeps of one-sided bisection: each interval
    :math:`h_{j-1} = t_j - t_{j-1}` shrinks (and every later knot with it) until a constraint it
    touches is within ``eps`` of its bound or it reaches ``eta``. The constraints are those of
    problem (8),

    .. math::

        3 |x^{(1)}_k| \le V, \qquad 6 |x^{(2)}_k| \le A,

    with the derivative control points of (5) and (6); the acceleration bound is exact (7), the
    velocity bound conservative (convex hull). Where an interval reaches ``eta``, the knot and
    its control point are removed if every bound still holds (and the curve stays within
    ``tolerance`` of the programmed polyline, when given).

    Parameters
    ----------
    points : array_like, shape (M, d)
        Programmed path points, ``M >= 2``. Exactly repeated consecutive rows are merged
        (reported in ``Trajectory.merged_points``).
    vmax, amax : float or array_like, shape (d,)
        Velocity and acceleration bounds: per axis with ``norm="axis"`` (joint limits, a scalar
        applies to every axis), a scalar with ``norm="euclidean"`` (a Cartesian limit).
    eta : float, default 0.005
        Floor on every knot interval in seconds (the controller's reaction time): every
        difference of the returned knots, as floats, is at least ``eta``.
    eps : float, default 1e-6
        Relative tolerance of a binding constraint: bisection stops at value/bound in
        ``[1 - eps, 1]``.
    remove_knots : bool, default True
        Try knot removal where an interval reaches ``eta``.
    tolerance : float, optional
        Largest distance, in the units of ``points``, a knot removal may put the curve from the
        polyline through ``points``: every point of each changed curve piece (17 samples and a
        branch and bound between them), to the rounding of 64 ulps of the coordinates.
    norm : {"axis", "euclidean"}, default "axis"
        How the bounds measure a vector.
    method : {"interior-point", "sweep"}, default "interior-point"
        ``"sweep"`` is the paper's algorithm as described above. ``"interior-point"`` solves
        problem (8) in all intervals jointly, minimising :math:`\sum_i h_i` subject to the same
        constraints (and ``jmax``) by a log-barrier method whose Newton steps are banded
        solves (every constraint touches at most four consecutive intervals, five with a jerk
        bound), then runs the sweep from its result so that the bounds hold with equality; it
        also runs the sweep from the uniform start and keeps the shorter motion, so it is never
        longer than ``"sweep"``. On the example paths it is 5% to 65% shorter, at several
        times the planning time (``stats.newton_steps`` counts its steps).
    jmax : float or array_like, shape (d,), optional
        Jerk bound (per axis, or a scalar; Euclidean with ``norm="euclidean"``). The jerk of a
        cubic is constant on each knot span, :math:`\dddot x = 6 x^{(3)}_k` with
        :math:`x^{(3)}_k = (x^{(2)}_k - x^{(2)}_{k-1}) / h_k`, so
        :math:`6 |x^{(3)}_k| \le J` bounds it exactly.
    exact_velocity : bool, default False
        Bound the velocity by its exact maximum on each knot span (the velocity is a quadratic
        spline: on span :math:`[t_s, t_{s+1}]` it is the quadratic Bezier curve with end points
        its values at the knots and middle point :math:`3 x^{(1)}_{s-1}`) instead of through
        the control polygon, :math:`3 |x^{(1)}_k| \le V`, which is conservative. With
        ``norm="axis"`` the interior-point method solves problem (8) with the exact bound
        itself: per span and axis, :math:`|b(u)| \le V` on :math:`[0, 1]` holds exactly when
        the quadratics :math:`V \mp b(u)` are nonnegative there, whose barrier it uses. It
        gains most on sparse points where the velocity binds (5% to 35% shorter on sparse
        random walks and 12- to 20-point circles, about 1% on a 40-point figure eight, nothing
        on dense paths, where the polygon is tight), at 7 to 37 times the planning time, 10
        times at the median (benches/bench_exact_velocity.py). With ``norm="euclidean"`` the
        barrier keeps the polygon bound and only the polishing sweeps use the exact one. With
        either norm the method also runs on the polygon bound, as without ``exact_velocity``
        (with ``multistart``, both with and without it), continues from that on the exact bound
        and keeps the shorter motion, so the exact bound never lengthens it (the interior-point
        method also takes the sweep method's result into account, so it stays no longer than
        that).
    decimate : bool, default True
        With ``method="interior-point"``, ``remove_knots`` and no ``tolerance``: where the
        programmed points are so dense that long runs of knot intervals sit at the floor
        ``eta`` (the motion is then bounded by ``(N + 1) eta``, not by the velocity or
        acceleration bounds), thin each run of at least 32 floor intervals at once by its
        stride :math:`s` (groups of :math:`s` intervals merge; :math:`s` the median over the
        run of :math:`\min(1 / r_v, 1 / \sqrt{r_a})`, the speed-up the bounds leave, 2 to
        64), stretch time uniformly until every bound holds, and solve problem (8) again from
        there; repeated while it shortens the motion, undone where it does not. Single
        removals cannot do this: each leaves one long interval among floor intervals, where
        the acceleration jumps. On 10,000 CAM points (``examples.cam_like``) the motion goes
        from 50.04 s to 13.72 s, on 100,000 from 206.6 s to 14.83 s, on 20,000 points of a
        circle from 100.04 s to 6.74 s (BENCHMARKS.md, "Floor decimation on dense paths",
        has TOPP-RA's on the same points). The curve moves with the points it drops (no
        contour tolerance applies: give ``tolerance`` to bound that). ``False`` keeps to
        single removals (and turns the online planner's thinning off).
    multistart : bool, default False
        With ``method="interior-point"``: also run the barrier method (with its polishing
        sweeps and removals) from the sweep method's result, not only where that result is
        shorter than the method's from the uniform stretch, and keep the shortest motion.
        Problem (8) is not convex, so the two starts can end in different local optima; this
        is never longer than the default and costs about 1.6 times the planning time (median).
        It pays with knot removal, where the sweeps' removals are a better start than the
        barrier's: on 500 seeded random paths (walks, smooth, box, circles and triangles,
        smooth with 2% noise) 26 came out more than 1% shorter, by up to 17.5%, 23 of them
        among the 100 noisy smooth paths (measured paths: digitised or teleoperated); the
        Fig. 2 triangle 4.0591 -> 3.9584 s (2.5%). In all 26 the default's motion kept every
        knot where the sweep method's removed 3 to 62 (its ``stats.knots_removed``): a hint of
        where to try it. Without knot removal 1 of the 500 gained more than 1%
        (benches/bench_multistart.py prints these tables). No effect with
        ``method="sweep"``; with ``exact_velocity`` it applies to the run on the exact bound
        (the candidate on the polygon bound is the default's).
    max_sweeps : int, default 1000
        Cap on the sweeps; ``stats.converged`` says whether the convergence test stopped them.
    arm : TwoLinkArm, optional
        Plan in the joint space of this arm: ``points`` are joint angles in radians (shape
        (M, 2), e.g. ``arm.inverse(cartesian_points)``), ``vmax``, ``amax`` joint bounds in
        rad/s and rad/s^2, and ``tolerance`` is in Cartesian units: the working point
        :math:`f(x(t))` must stay within it of the polyline through the working points
        :math:`f(p_j)` of the programmed points (``f`` = ``arm.forward``; for points from
        ``arm.inverse`` these are the Cartesian points to rounding). Between samples the
        check bounds the working point's speed by :math:`(l_1 + l_2) V_1 + l_2 V_2`. The arm
        is kept as ``Trajectory.arm`` (for :meth:`Trajectory.path_velocity` and
        :meth:`Trajectory.contour_error`).

    Returns
    -------
    Trajectory
        Within the bounds everywhere, at rest at both ends, no longer than the uniform start.

    Raises
    ------
    ShapeError, NonFiniteError, BoundError, ParameterError
        All subclasses of :class:`KnotshiftError` (a ``ValueError``), naming the argument,
        index and rule.

    Examples
    --------
    >>> import numpy as np, knotshift
    >>> s = np.linspace(0, 2 * np.pi, 40)
    >>> traj = knotshift.plan(np.c_[np.cos(s), np.sin(s)], vmax=1.0, amax=2.0)
    >>> bool(traj.duration < traj.stats.initial_duration)
    True
    """
    pts = as_points(points)
    norm = as_norm(norm)
    v = as_bound(vmax, "vmax")
    a = as_bound(amax, "amax")
    eta_f = as_real(eta, "eta")
    eps_f = as_real(eps, "eps")
    tol = None if tolerance is None else as_real(tolerance, "tolerance")
    sweeps = as_count(max_sweeps, "max_sweeps", 1)
    j = None if jmax is None else as_bound(jmax, "jmax")
    if arm is not None and not isinstance(arm, TwoLinkArm):
        raise _core.ParameterError(f"arm = {arm!r}: must be a knotshift.TwoLinkArm or None")
    inner, stats, removed, merged = _core.plan(
        pts,
        v,
        a,
        eta_f,
        eps_f,
        as_flag(remove_knots, "remove_knots"),
        tol,
        norm,
        sweeps,
        as_method(method),
        None if arm is None else arm._inner,
        j,
        as_flag(exact_velocity, "exact_velocity"),
        as_flag(decimate, "decimate"),
        as_flag(multistart, "multistart"),
    )
    return Trajectory._make(
        inner,
        stats=PlanStats(**stats),
        points=pts.copy(),
        vmax=_broadcast(v, pts.shape[1], norm),
        amax=_broadcast(a, pts.shape[1], norm),
        norm=norm,
        removed_points=removed,
        merged_points=merged,
        arm=arm,
        jmax=None if j is None else _broadcast(j, pts.shape[1], norm),
    )


def _broadcast(bound: np.ndarray, d: int, norm: str) -> np.ndarray:
    return np.full(d, bound[0]) if norm == "axis" and bound.size == 1 else bound.copy()


def plan_quadratic(points: Any, vmax: Any, *, norm: str = "axis") -> Trajectory:
    r"""The velocity-only quadratic spline of section 2, time optimal in closed form by (12).

    With control points :math:`x_0, \dots, x_N` (the programmed points) and clamped knots, the
    velocity is piecewise linear with coefficients
    :math:`2 (x_j - x_{j-1}) / (t_{j+2} - t_j)`, so each knot is chosen as small as its
    constraint allows:

    .. math::

        t_{j+2} = \max\{t_{j+1},\; t_j + 2 |x_j - x_{j-1}| / V\}.

    (The paper writes the cubic's factor 3; the quadratic's is 2.) There is no acceleration
    bound, so the motion starts and ends at speed, not at rest, and the velocity may jump at a
    double knot. With two points a midpoint is inserted.

    Parameters
    ----------
    points : array_like, shape (M, d)
    vmax : float or array_like, shape (d,)
    norm : {"axis", "euclidean"}, default "axis"

    Returns
    -------
    Trajectory
        Of degree 2; ``stats.sweeps == 0``.
    """
    pts = as_points(points)
    norm = as_norm(norm)
    v = as_bound(vmax, "vmax")
    inner = _core.plan_quadratic(pts, v, norm)
    knots = inner.knots
    duration = float(knots[-1] - knots[0])
    stats = PlanStats(duration, duration, 0, 0, 0, True, 0.0)
    return Trajectory._make(
        inner,
        stats=stats,
        points=pts.copy(),
        vmax=_broadcast(v, pts.shape[1], norm),
        amax=None,
        norm=norm,
    )
