"""Planned trajectories: a clamped B-spline on [0, duration] plus what the planner did."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from . import _core
from ._bspline import BSpline
from ._inputs import as_norm, as_real

if TYPE_CHECKING:  # pragma: no cover
    from .kinematics import TwoLinkArm


@dataclass(frozen=True)
class PlanStats:
    """What the planner did.

    Attributes
    ----------
    initial_duration : float
        Duration of the uniformly stretched initial knots (the uniform-scaling baseline).
    duration : float
        Duration of the result.
    sweeps : int
        Sweeps of the knot shift that were run.
    knots_removed : int
        Knots (with their control points) removed where an interval reached ``eta``.
    constraint_evaluations : int
        Constraint evaluations (one per trial interval length or removal candidate).
    converged : bool
        Whether the sweeps stopped because a sweep shortened the motion by less than
        ``1e-9`` relative (``False``: ``max_sweeps`` was reached first).
    wall_time : float
        Planning wall time in seconds.
    newton_steps : int
        Newton steps of the interior-point method (0 with ``method="sweep"``).
    """

    initial_duration: float
    duration: float
    sweeps: int
    knots_removed: int
    constraint_evaluations: int
    converged: bool
    wall_time: float
    newton_steps: int = 0


@dataclass(frozen=True)
class VerifyReport:
    r"""What :meth:`Trajectory.verify` found.

    Attributes
    ----------
    ok : bool
        Every rule holds.
    velocity_ratio, acceleration_ratio : float
        Exact :math:`\max |\dot x| / V` and :math:`\max |\ddot x| / A` (worst axis).
    jerk_ratio : float
        Exact :math:`\max |\dddot x| / J` (worst axis); 0 when the plan had no jerk bound.
    rest_residual : float
        Largest velocity or acceleration component at the two ends.
    min_interval : float
        Shortest interior knot interval.
    finite : bool
        All knots and control points finite.
    problems : list of str
        One line per broken rule (empty when ``ok``).
    """

    ok: bool
    velocity_ratio: float
    acceleration_ratio: float
    rest_residual: float
    min_interval: float
    finite: bool
    problems: list[str]
    jerk_ratio: float = 0.0


class Trajectory(BSpline):
    r"""A planned rest-to-rest motion: a clamped spline :math:`x : [0, T] \to \mathbb{R}^d`.

    Outside ``[0, duration]`` the machine is at rest, so evaluation there returns the end
    position and zero derivatives.

    Attributes
    ----------
    duration : float
        :math:`T = t_{N+1} - t_3`.
    stats : PlanStats
        What the planner did.
    points : numpy.ndarray
        The programmed points as given, shape (M, d).
    vmax, amax : numpy.ndarray or None
        The bounds the plan was made for (per axis, or one entry with ``norm="euclidean"``).
    jmax : numpy.ndarray or None
        The jerk bound, if the plan had one.
    norm : str
        ``"axis"`` or ``"euclidean"``.
    removed_points : tuple of int
        Row indices of ``points`` whose control point knot removal took out.
    merged_points : tuple of int
        Row indices of ``points`` dropped because they repeat the row before them exactly.
    arm : TwoLinkArm or None
        The arm whose joint space the motion was planned in (``plan(..., arm=arm)``).
    """

    __slots__ = (
        "stats",
        "points",
        "vmax",
        "amax",
        "jmax",
        "norm",
        "removed_points",
        "merged_points",
        "arm",
    )
    _hold = True

    @classmethod
    def _make(
        cls,
        inner: _core.BSpline,
        *,
        stats: PlanStats,
        points: np.ndarray,
        vmax: np.ndarray | None,
        amax: np.ndarray | None,
        norm: str,
        removed_points: Any = (),
        merged_points: Any = (),
        arm: TwoLinkArm | None = None,
        jmax: np.ndarray | None = None,
    ) -> Trajectory:
        obj = cls._wrap(inner)
        obj.jmax = jmax
        obj.stats = stats
        obj.points = points
        obj.vmax = vmax
        obj.amax = amax
        obj.norm = norm
        obj.removed_points = tuple(int(i) for i in removed_points)
        obj.merged_points = tuple(int(i) for i in merged_points)
        obj.arm = arm
        return obj

    @property
    def duration(self) -> float:
        """Duration of the motion in seconds."""
        a, b = self.domain
        return b - a

    def sample(self, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Sample the motion on a fixed controller cycle.

        Parameters
        ----------
        dt : float
            Cycle time, positive.

        Returns
        -------
        t, position, velocity, acceleration : numpy.ndarray
            ``t = 0, dt, 2 dt, ...`` while below the duration, then the end time itself (the end
            point is always included); the other arrays have shape ``(len(t), d)``.
        """
        t = self.times(dt)
        return t, self(t, 0), self(t, 1), self(t, 2)

    def times(self, dt: float) -> np.ndarray:
        """The sample times of :meth:`sample`: ``0, dt, 2 dt, ...`` below the duration, then
        the duration itself.

        Parameters
        ----------
        dt : float
            Cycle time, positive.

        Returns
        -------
        numpy.ndarray
        """
        dt = as_real(dt, "dt")
        if not (math.isfinite(dt) and dt > 0):
            raise _core.ParameterError(f"dt = {dt}: must be a positive finite number (seconds)")
        total = self.duration
        n = int(math.floor(total / dt))
        if n > 50_000_000:
            raise _core.ParameterError(
                f"dt = {dt}: gives {n} samples over {total:g} s; use a larger cycle time"
            )
        t = dt * np.arange(n + 1, dtype=np.float64)
        t = t[t < total * (1 - 1e-12)]
        return np.append(t, total)

    def _arm(self, arm: TwoLinkArm | None) -> TwoLinkArm | None:
        from .kinematics import TwoLinkArm

        arm = self.arm if arm is None else arm
        if arm is not None and not isinstance(arm, TwoLinkArm):
            raise _core.ParameterError(f"arm = {arm!r}: must be a knotshift.TwoLinkArm or None")
        if arm is None and self.dim != 2:
            raise _core.ShapeError(
                f"trajectory: has {self.dim} axes; the working point needs a planar path (2 "
                "axes) or the arm that maps the joints to the plane"
            )
        if arm is not None and self.dim != 2:
            raise _core.ShapeError(f"trajectory: has {self.dim} axes; a two-joint arm needs 2")
        return arm

    def cartesian(
        self, t: Any, arm: TwoLinkArm | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""Position, velocity and acceleration of the working point at the times ``t``.

        For a joint-space motion :math:`\varphi(t)`: :math:`p = f(\varphi)`,
        :math:`\dot p = J(\varphi)\,\dot\varphi`,
        :math:`\ddot p = J(\varphi)\,\ddot\varphi + \dot J\,\dot\varphi`
        (:meth:`TwoLinkArm.motion`); for a planar Cartesian motion the motion itself.

        Parameters
        ----------
        t : array_like, shape (n,)
            Times (held at the end states outside ``[0, duration]``).
        arm : TwoLinkArm, optional
            Default :attr:`arm` (``None``: the motion is Cartesian already).

        Returns
        -------
        position, velocity, acceleration : numpy.ndarray, shape (n, 2)
        """
        arm = self._arm(arm)
        ts = np.ascontiguousarray(np.asarray(t, dtype=np.float64).reshape(-1))
        pos, vel, acc = self(ts, 0), self(ts, 1), self(ts, 2)
        if arm is None:
            return pos, vel, acc
        return arm.motion(pos, vel, acc)

    def path_velocity(
        self, arm: TwoLinkArm | None = None, t: Any = None, *, dt: float = 0.001
    ) -> tuple[np.ndarray, np.ndarray]:
        r"""The path velocity: the Cartesian speed :math:`|\dot p(t)| = |J(\varphi)
        \dot\varphi|` of the working point over time (Fig. 2, bottom).

        Parameters
        ----------
        arm : TwoLinkArm, optional
            The arm of a joint-space motion; default :attr:`arm` (``None`` for a Cartesian
            planar motion).
        t : array_like, optional
            Times; default :meth:`times` ``(dt)``.
        dt : float, default 0.001
            Sample spacing when ``t`` is not given.

        Returns
        -------
        t, speed : numpy.ndarray, shape (n,)
        """
        ts = self.times(dt) if t is None else np.asarray(t, dtype=np.float64).reshape(-1)
        _, vel, _ = self.cartesian(ts, arm)
        return ts, np.hypot(vel[:, 0], vel[:, 1])

    def path_acceleration(
        self, arm: TwoLinkArm | None = None, t: Any = None, *, dt: float = 0.001
    ) -> tuple[np.ndarray, np.ndarray]:
        r"""The path acceleration: the rate of change of the path velocity,
        :math:`\frac{d}{dt} |\dot p| = \dot p \cdot \ddot p / |\dot p|` (the tangential
        part of :math:`\ddot p`; zero where the working point is at rest).

        Parameters
        ----------
        arm, t, dt
            As for :meth:`path_velocity`.

        Returns
        -------
        t, acceleration : numpy.ndarray, shape (n,)
        """
        ts = self.times(dt) if t is None else np.asarray(t, dtype=np.float64).reshape(-1)
        _, vel, acc = self.cartesian(ts, arm)
        speed = np.hypot(vel[:, 0], vel[:, 1])
        dot = vel[:, 0] * acc[:, 0] + vel[:, 1] * acc[:, 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            out = np.where(speed > 0, dot / speed, 0.0)
        return ts, out

    def contour_error(
        self, contour: Any = None, arm: TwoLinkArm | None = None, *, atol: float | None = None
    ) -> float:
        r"""The contour error: the Hausdorff distance, in Cartesian units, between the executed
        working-point path and the programmed contour (see :func:`knotshift.contour.deviation`
        for the method and its certified accuracy ``atol``).

        Parameters
        ----------
        contour : Contour or array_like of shape (M, 2), optional
            The programmed contour (an array: the polyline through it). Default: the polyline
            through :attr:`points` (mapped to the plane by the arm).
        arm : TwoLinkArm, optional
            Default :attr:`arm`.
        atol : float, optional
            Absolute accuracy, default ``1e-9`` of the contour's size.

        Returns
        -------
        float
        """
        from .contour import deviation

        return deviation(self, contour, self._arm(arm), atol=atol).hausdorff

    def _norm(self, norm: str | None) -> str:
        return self.norm if norm is None else as_norm(norm)

    def max_velocity(self, norm: str | None = None) -> np.ndarray | float:
        r"""Exact maximum of the velocity over the motion.

        The velocity of a cubic spline is a quadratic spline, so on each knot span its maximum is
        at an end or at a stationary point computed in closed form (per axis) or as the root of a
        cubic (Euclidean norm).

        Parameters
        ----------
        norm : {"axis", "euclidean"}, optional
            Defaults to the plan's norm.

        Returns
        -------
        numpy.ndarray or float
            Per axis :math:`\max_t |\dot x_i(t)|`, shape (d,), or :math:`\max_t \|\dot x(t)\|_2`.
        """
        norm = self._norm(norm)
        out = self._inner.max_derivative_norm(1, norm)
        return float(out[0]) if norm == "euclidean" else out

    def max_acceleration(self, norm: str | None = None) -> np.ndarray | float:
        r"""Exact maximum of the acceleration, by (7): the acceleration is piecewise linear, so
        its maximum is attained at a knot.

        Returns
        -------
        numpy.ndarray or float
            Per axis, shape (d,), or the Euclidean maximum.
        """
        norm = self._norm(norm)
        out = self._inner.max_derivative_norm(2, norm)
        return float(out[0]) if norm == "euclidean" else out

    def max_jerk(self, norm: str | None = None) -> np.ndarray | float:
        r"""Exact maximum of the jerk: a cubic's jerk is constant on each knot span,
        :math:`\dddot x = 6 x^{(3)}_k`.

        Returns
        -------
        numpy.ndarray or float
            Per axis, shape (d,), or the Euclidean maximum.
        """
        norm = self._norm(norm)
        if self.degree != 3:
            raise _core.ParameterError(f"max_jerk: needs a cubic (degree is {self.degree})")
        x3 = 6.0 * np.asarray(self._inner.derivative_control_points()[2])
        if norm == "euclidean":
            return float(np.max(np.linalg.norm(x3, axis=1)))
        return np.max(np.abs(x3), axis=0)

    def verify(self, eta: float | None = None) -> VerifyReport:
        r"""Re-check the motion from its coefficients, independently of how it was planned.

        Checks that every knot and control point is finite, the interior knots strictly
        increase (C2), every knot interval is at least ``eta`` (when given), the motion is at
        rest at both ends, and :math:`\max_t |\dot x|` (exact: the velocity is a quadratic
        spline), :math:`\max_t |\ddot x|` (exact, (7)) and, with a jerk bound,
        :math:`\max_t |\dddot x|` (exact: piecewise constant) are within the bounds to
        ``1 + 1e-9``.

        Returns
        -------
        VerifyReport
            ``ok`` and the measured ratios; ``problems`` names every broken rule.
        """
        if self.amax is None or self.degree != 3:
            raise _core.ParameterError(
                "verify: needs a cubic motion planned with velocity and acceleration bounds"
            )
        r = _core.verify(
            self._inner,
            np.asarray(self.vmax, dtype=np.float64),
            np.asarray(self.amax, dtype=np.float64),
            self.norm,
            None if eta is None else as_real(eta, "eta"),
            None if self.jmax is None else np.asarray(self.jmax, dtype=np.float64),
        )
        return VerifyReport(**r)

    def to_scipy(self) -> Any:
        """The motion as a :class:`scipy.interpolate.BSpline` on ``[0, duration]``."""
        return super().to_scipy()

    def _state(self) -> dict[str, Any]:
        return {
            "stats": asdict(self.stats),
            "points": self.points,
            "vmax": self.vmax,
            "amax": self.amax,
            "jmax": self.jmax,
            "norm": self.norm,
            "removed_points": self.removed_points,
            "merged_points": self.merged_points,
            "arm": self.arm,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_trajectory, (self.knots, self.control_points, self.degree, self._state()))

    def __eq__(self, other: object) -> bool:
        eq = super().__eq__(other)
        if eq is NotImplemented or not eq:
            return eq
        assert isinstance(other, Trajectory)
        # Equal motions planned from equal inputs; the measured wall time is not compared.
        same_stats = replace(self.stats, wall_time=0.0) == replace(other.stats, wall_time=0.0)
        return same_stats and np.array_equal(self.points, other.points)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        s = self.stats
        return (
            f"Trajectory(duration={self.duration:.6g} s, dim={self.dim}, "
            f"points={len(self.points)}, "
            f"control_points={self.control_points.shape[0]}, norm={self.norm!r}, "
            f"initial_duration={s.initial_duration:.6g} s, sweeps={s.sweeps}, "
            f"knots_removed={s.knots_removed}, converged={s.converged})"
        )


def _rebuild_trajectory(
    knots: np.ndarray, control_points: np.ndarray, degree: int, state: dict[str, Any]
) -> Trajectory:
    inner = _core.BSpline(knots, control_points, degree)
    state = dict(state)
    state["stats"] = PlanStats(**state["stats"])
    return Trajectory._make(inner, **state)
