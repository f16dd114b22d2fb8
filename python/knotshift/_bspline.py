"""The Python face of the core's clamped B-spline."""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _core
from ._inputs import as_count, as_float_array, as_points


class BSpline:
    r"""A clamped B-spline curve :math:`x(t) = \sum_{j=0}^{N} x_j N_j^p(t \mid T)` in
    :math:`\mathbb{R}^d`.

    Parameters
    ----------
    knots : array_like, shape (N + p + 2,)
        Non-decreasing knots :math:`t_0, \dots, t_{N+p+1}`; the first and the last ``p + 1``
        equal (clamped), every interior knot of multiplicity at most ``p``.
    control_points : array_like, shape (N + 1, d) or (N + 1,)
        Control points :math:`x_j`. One-dimensional input gives a scalar-valued spline.
    degree : int, default 3
        Polynomial degree ``p`` (the paper's splines are cubic).

    Raises
    ------
    KnotError, ShapeError, NonFiniteError
        For invalid knots, shapes, NaN or inf; the message names the index and the rule.

    Notes
    -----
    Evaluation uses de Boor's algorithm in the Rust core with the GIL released. Derivative
    control points follow the paper's (5) and (6):
    :math:`x^{(1)}_j = (x_j - x_{j-1}) / (t_{j+3} - t_j)`,
    :math:`x^{(2)}_j = (x^{(1)}_j - x^{(1)}_{j-1}) / (t_{j+2} - t_j)`, so that
    :math:`\dot x = 3 \sum x^{(1)}_j N^2_j` and :math:`\ddot x = 6 \sum x^{(2)}_j N^1_j`.
    """

    __slots__ = ("_inner", "_scalar")
    _hold = False

    def __init__(self, knots: Any, control_points: Any, degree: int = 3) -> None:
        t = as_float_array(knots, "knots")
        if t.ndim != 1:
            raise _core.ShapeError(f"knots: must be a 1-D array, got shape {t.shape}")
        cps = as_float_array(control_points, "control_points")
        scalar = cps.ndim == 1
        if scalar:
            cps = cps.reshape(-1, 1)
        cps = as_points(cps, "control_points")
        degree = as_count(degree, "degree", 1)
        self._inner = _core.BSpline(np.ascontiguousarray(t), cps, degree)
        self._scalar = scalar

    @classmethod
    def _wrap(cls, inner: _core.BSpline, scalar: bool = False) -> BSpline:
        obj = cls.__new__(cls)
        obj._inner = inner
        obj._scalar = scalar
        return obj

    @property
    def knots(self) -> np.ndarray:
        """The knot vector (a copy)."""
        return self._inner.knots

    @property
    def control_points(self) -> np.ndarray:
        """The control points, shape (N + 1, d) (a copy)."""
        cps = self._inner.control_points
        return cps[:, 0] if self._scalar else cps

    @property
    def degree(self) -> int:
        """Polynomial degree ``p``."""
        return self._inner.degree

    @property
    def dim(self) -> int:
        """Dimension ``d`` of the curve."""
        return self._inner.dim

    @property
    def domain(self) -> tuple[float, float]:
        """The parameter interval :math:`[t_p, t_{N+1}]`."""
        k = self._inner.knots
        return float(k[self.degree]), float(k[-1])

    def __call__(self, t: Any, nu: int = 0) -> np.ndarray:
        r"""Evaluate the ``nu``-th derivative :math:`x^{(\nu)}(t)`.

        Parameters
        ----------
        t : float or array_like
            Times inside the domain (a :class:`BSpline` raises :class:`DomainError` outside it;
            a :class:`Trajectory` holds its end states there).
        nu : int, default 0
            Order of the derivative (0 position, 1 velocity, 2 acceleration, 3 jerk).

        Returns
        -------
        numpy.ndarray
            Shape ``np.shape(t) + (d,)`` (``np.shape(t)`` for a scalar-valued spline).
        """
        nu = as_count(nu, "nu", 0)
        ts = as_float_array(t, "t")
        flat = np.ascontiguousarray(ts.reshape(-1))
        out = self._inner.evaluate(flat, nu, self._hold)
        if self._scalar:
            return out[:, 0].reshape(ts.shape)
        return out.reshape(ts.shape + (self.dim,))

    def derivative_control_points(self) -> list[np.ndarray]:
        r"""The paper's derivative control points :math:`x^{(1)}, \dots, x^{(p)}`.

        Returns
        -------
        list of numpy.ndarray
            Entry ``m - 1`` has shape ``(N + 1 - m, d)``; row ``r`` holds :math:`x^{(m)}_{m+r}`,
            with :math:`x^{(m)}_j = (x^{(m-1)}_j - x^{(m-1)}_{j-1}) / (t_{j+p+1-m} - t_j)`. For
            the cubic these are (5), (6) and the jerk coefficients
            (:math:`\dddot x = 6 x^{(3)}_j` on :math:`[t_j, t_{j+1})`).
        """
        out = self._inner.derivative_control_points()
        return [m[:, 0] for m in out] if self._scalar else out

    def greville(self) -> np.ndarray:
        r"""Greville abscissae :math:`\xi_j = (t_{j+1} + \dots + t_{j+p}) / p`."""
        return self._inner.greville()

    def to_scipy(self) -> Any:
        """The same curve as a :class:`scipy.interpolate.BSpline` (requires scipy)."""
        try:
            from scipy.interpolate import BSpline as ScipyBSpline
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise ImportError("to_scipy() needs scipy: pip install knotshift[scipy]") from exc
        return ScipyBSpline(self.knots, self.control_points, self.degree, extrapolate=False)

    def __reduce__(self) -> tuple[Any, ...]:
        return (BSpline, (self.knots, self.control_points, self.degree))

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return (
            self.degree == other.degree
            and np.array_equal(self.knots, other.knots)
            and np.array_equal(self.control_points, other.control_points)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        a, b = self.domain
        n = self.control_points.shape[0]
        return (
            f"BSpline(degree={self.degree}, dim={self.dim}, control_points={n}, "
            f"domain=[{a:g}, {b:g}])"
        )
