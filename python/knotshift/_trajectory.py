"""Planned trajectories: a clamped B-spline on [0, duration] plus what the planner did."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from . import _core
from ._bspline import BSpline
from ._inputs import as_norm, as_real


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
    """

    initial_duration: float
    duration: float
    sweeps: int
    knots_removed: int
    constraint_evaluations: int
    converged: bool
    wall_time: float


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
    norm : str
        ``"axis"`` or ``"euclidean"``.
    removed_points : tuple of int
        Row indices of ``points`` whose control point knot removal took out.
    merged_points : tuple of int
        Row indices of ``points`` dropped because they repeat the row before them exactly.
    """

    __slots__ = ("stats", "points", "vmax", "amax", "norm", "removed_points", "merged_points")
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
    ) -> Trajectory:
        obj = cls._wrap(inner)
        obj.stats = stats
        obj.points = points
        obj.vmax = vmax
        obj.amax = amax
        obj.norm = norm
        obj.removed_points = tuple(int(i) for i in removed_points)
        obj.merged_points = tuple(int(i) for i in merged_points)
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
        t = np.append(t, total)
        return t, self(t, 0), self(t, 1), self(t, 2)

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

    def to_scipy(self) -> Any:
        """The motion as a :class:`scipy.interpolate.BSpline` on ``[0, duration]``."""
        return super().to_scipy()

    def _state(self) -> dict[str, Any]:
        return {
            "stats": asdict(self.stats),
            "points": self.points,
            "vmax": self.vmax,
            "amax": self.amax,
            "norm": self.norm,
            "removed_points": self.removed_points,
            "merged_points": self.merged_points,
        }

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild_trajectory, (self.knots, self.control_points, self.degree, self._state()))

    def __eq__(self, other: object) -> bool:
        eq = super().__eq__(other)
        if eq is NotImplemented or not eq:
            return eq
        assert isinstance(other, Trajectory)
        return self.stats == other.stats and np.array_equal(self.points, other.points)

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
