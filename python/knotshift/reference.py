"""The planner in plain NumPy: the specification the Rust core is held to.

Every step of :func:`knotshift.plan` is written out here as readably as the arithmetic allows,
with the paper's equation numbers (Hoffmann & Sauer, "A spline optimization problem from
robotics", 2006, and ``shared/paper/NOTES.md``). The parity tests run both implementations on the
same inputs and require the same knots, durations and removed points. The operations are done in
the same order as in Rust (sums of knot intervals left to right, Euclidean norms by a sequential
sum of squares), so the two agree to rounding, not merely to a tolerance.

Notation: programmed points ``p_0..p_{M-1}``; control points ``x_0..x_N`` with ``N = M + 3``
(first and last point tripled, NOTES 1); knots ``t_0..t_{N+4}``; the planner keeps the
*intervals* ``h[i] = t_{i+1} - t_i`` (``N + 4`` of them, zero at the clamped ends) so that
shrinking one interval moves every later knot with it (NOTES 3).

Two methods, as in Rust: ``method="sweep"`` (the paper's sweeps of one-sided bisection) and
``method="interior-point"`` (the default: a primal log-barrier method on problem (8) in all
intervals jointly, :func:`optimize_intervals` and :func:`improve_jointly`, after
``optimize.rs`` and ``plan.rs``). The barrier's Newton steps are written as scalar loops in the
same order of operations as Rust (banded Cholesky included), so they too agree to rounding.

Beyond the paper, as in Rust: a jerk bound ``jmax`` (``6 |x^(3)_k| <= J`` on every span, exact:
:func:`jerk_ratio_in`; a fifth interval in the barrier's window) and ``exact_velocity`` (the
velocity's exact maximum on each span, :func:`exact_velocity_in`, instead of the control
polygon of (5)); tests/test_parity_options.py holds both to the core.

This module needs NumPy only (no native code), except :meth:`ReferencePlan.to_trajectory` and
the error classes of :mod:`knotshift` it raises for an unknown ``method``, a bad ``jmax`` or
``exact_velocity`` (Rust's messages).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

#: Relative decrease of the duration below which the sweeps stop.
CONVERGENCE_TOL = 1e-9
#: Hard cap on bisection steps for one interval.
MAX_BISECTION_STEPS = 200
#: shift.rs HELD_BRACKET: next to a guarded piece the bracket stops within this times eps.
HELD_BRACKET = 1e-3
#: Samples per changed curve piece in the removal's tolerance check (ends included).
SAMPLES_PER_PIECE = 16
#: How far left of the lowest changed interval plan.rs starts the next sweep (see
#: :func:`sweep_to_fixpoint`); with a jerk or exact velocity bound ``SWEEP_REACH_JERK``.
SWEEP_REACH = 6
SWEEP_REACH_JERK = 8


# --------------------------------------------------------------------------------------------
# B-splines
# --------------------------------------------------------------------------------------------


def derivative_control_points(knots: Any, control_points: Any, degree: int = 3) -> list[np.ndarray]:
    r"""The paper's derivative control points, (5) and (6) and on.

    :math:`x^{(m)}_j = (x^{(m-1)}_j - x^{(m-1)}_{j-1}) / (t_{j+p+1-m} - t_j)` for
    ``j = m..N``, ``m = 1..p``, with :math:`x^{(0)} = x`. For the cubic: (5)
    :math:`x^{(1)}_j = (x_j - x_{j-1})/(t_{j+3} - t_j)`, (6)
    :math:`x^{(2)}_j = (x^{(1)}_j - x^{(1)}_{j-1})/(t_{j+2} - t_j)`, and the jerk coefficients
    :math:`x^{(3)}_j`; :math:`\dot x = 3\sum x^{(1)}_j N^2_j`, :math:`\ddot x = 6 \sum x^{(2)}_j
    N^1_j`. Entry ``m - 1`` has shape ``(N + 1 - m, d)``. A zero denominator gives a zero row.
    """
    t = np.asarray(knots, dtype=np.float64)
    prev = np.asarray(control_points, dtype=np.float64)
    p = degree
    out = []
    for m in range(1, p + 1):
        rows = []
        for r in range(prev.shape[0] - 1):
            j = m + r
            den = t[j + p + 1 - m] - t[j]
            rows.append((prev[r + 1] - prev[r]) / den if den > 0 else np.zeros_like(prev[r]))
        cur = np.array(rows).reshape(len(rows), *prev.shape[1:])
        out.append(cur)
        prev = cur
    return out


def find_span(knots: np.ndarray, degree: int, n: int, t: float) -> int:
    """Index ``s`` with ``t_s <= t < t_{s+1}`` (the last non-empty span at the right end)."""
    s = degree + int(np.searchsorted(knots[degree + 1 : n + 1], t, side="right"))
    return min(s, n - 1)


def de_boor(knots: np.ndarray, cps: np.ndarray, degree: int, s: int, t: float) -> np.ndarray:
    """De Boor's algorithm with the polynomial piece of span ``s``."""
    p = degree
    work = [cps[s - p + r].copy() for r in range(p + 1)]
    for level in range(1, p + 1):
        for r in range(p, level - 1, -1):
            i = s - p + r
            left, right = knots[i], knots[i + p + 1 - level]
            den = right - left
            alpha = (t - left) / den if den > 0 else 0.0
            work[r] = (1.0 - alpha) * work[r - 1] + alpha * work[r]
    return work[p]


def derivative_spline(
    knots: np.ndarray, cps: np.ndarray, degree: int
) -> tuple[np.ndarray, np.ndarray, int]:
    """The derivative as a spline of degree ``p - 1`` on ``t_1..t_{N+p}`` (standard scaling)."""
    p = degree
    coef = np.zeros((cps.shape[0] - 1, cps.shape[1]))
    for j in range(cps.shape[0] - 1):
        den = knots[j + p + 1] - knots[j + 1]
        if den > 0:
            coef[j] = p / den * (cps[j + 1] - cps[j])
    return knots[1:-1], coef, p - 1


def evaluate(knots: Any, control_points: Any, t: Any, nu: int = 0, degree: int = 3) -> np.ndarray:
    """The ``nu``-th derivative at the times ``t`` (inside the domain), shape ``(len(t), d)``."""
    k = np.asarray(knots, dtype=np.float64)
    c = np.asarray(control_points, dtype=np.float64)
    c = c.reshape(c.shape[0], -1)
    p = degree
    ts = np.atleast_1d(np.asarray(t, dtype=np.float64))
    if nu > p:
        return np.zeros((ts.size, c.shape[1]))
    for _ in range(nu):
        k, c, p = derivative_spline(k, c, p)
    n = c.shape[0]
    return np.array([de_boor(k, c, p, find_span(k, p, n, float(x)), float(x)) for x in ts])


def greville(knots: Any, degree: int = 3) -> np.ndarray:
    r"""Greville abscissae :math:`\xi_j = (t_{j+1} + \dots + t_{j+p}) / p`, ``j = 0..N``."""
    t = np.asarray(knots, dtype=np.float64)
    n = t.size - degree - 1
    return np.array([t[j + 1 : j + degree + 1].sum() / degree for j in range(n)])


# --------------------------------------------------------------------------------------------
# Constraints of problem (8), as ratios value / bound (feasible: <= 1)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Limits:
    """Bounds divided by the factors of (8): ``vlim = V / 3``, ``alim = A / 6`` and, with a jerk
    bound, ``jlim = J / 6`` (constraints.rs ``Limits``). ``exact_velocity``: bound the velocity
    by its exact maximum on each span (:func:`exact_velocity_in`) instead of the control
    polygon of (5)."""

    norm: str
    vlim: np.ndarray
    alim: np.ndarray
    jlim: np.ndarray | None = None
    exact_velocity: bool = False

    @staticmethod
    def make(
        vmax: Any,
        amax: Any,
        norm: str,
        d: int,
        jmax: Any = None,
        exact_velocity: bool = False,
    ) -> Limits:
        v = np.atleast_1d(np.asarray(vmax, dtype=np.float64))
        a = np.atleast_1d(np.asarray(amax, dtype=np.float64))
        if norm == "axis":
            v = np.broadcast_to(v, (d,)).copy()
            a = np.broadcast_to(a, (d,)).copy()
        elif norm != "euclidean" or v.size != 1 or a.size != 1:
            raise ValueError(f"norm = {norm!r} with vmax {v.shape}, amax {a.shape}")
        if not (
            np.all(np.isfinite(v)) and np.all(v > 0) and np.all(np.isfinite(a)) and np.all(a > 0)
        ):
            raise ValueError("bounds must be positive finite numbers")
        jlim = None
        if jmax is not None:
            jlim = check_bound("jmax", as_bound(jmax, "jmax"), norm, d) / 6.0
        return Limits(norm, v / 3.0, a / 6.0, jlim, bool(exact_velocity))

    def scaled(self, factor: float) -> Limits:
        """The same limits times ``factor`` (elementwise; constraints.rs ``Limits::scaled``)."""
        jlim = None if self.jlim is None else self.jlim * factor
        return Limits(self.norm, self.vlim * factor, self.alim * factor, jlim, self.exact_velocity)

    def for_rounding(self, margin: float, eta: float) -> Limits:
        """The limits a plan is made against so that its bounds hold on the returned absolute
        knots (constraints.rs ``Limits::for_rounding``): every bound times ``1 - margin``, the
        jerk bound times ``1 - margin (1 + A / (J eta))`` per axis (the jerk's difference of
        accelerations over an interval amplifies the interval's rounding by about
        ``A / (J h)``), at most ``1e-3``."""
        out = self.scaled(1.0 - margin)
        if self.jlim is None:
            return out
        jlim = np.empty_like(self.jlim)
        for i, ji in enumerate(self.jlim):
            a = self.alim[min(i, len(self.alim) - 1)]
            m = min(margin * (1.0 + a / (ji * eta)), 1e-3)
            jlim[i] = ji * (1.0 - m)
        return Limits(out.norm, out.vlim, out.alim, jlim, out.exact_velocity)

    def without_exact_velocity(self) -> Limits:
        """The same limits with the control-polygon velocity bound of (5)."""
        return Limits(self.norm, self.vlim, self.alim, self.jlim, False)


#: Smallest and largest bound the core accepts (constraints.rs ``MIN_BOUND``, ``MAX_BOUND``).
MIN_BOUND = 1e-290
MAX_BOUND = 1e290


def rust_debug(value: float) -> str:
    """A float as Rust's ``{:?}`` prints it (the core's error messages): the shortest digits,
    as Python's ``repr``, with Rust's exponent form (``1e300``, ``1.5e-7``) and ``NaN``/``inf``."""
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    text = repr(float(value))
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    return text


def as_bound(value: Any, name: str) -> np.ndarray:
    """``knotshift._inputs.as_bound``: a scalar or 1-D bound as a 1-D float64 array, with the
    same :class:`knotshift.ShapeError` for complex, non-numeric and higher-rank input."""
    from ._core import ShapeError

    try:
        raw = np.asarray(value)
        if np.iscomplexobj(raw):
            raise ShapeError(f"{name}: complex values are not allowed; pass real numbers")
        if raw.dtype.kind in "USV":
            shown = f" = {value!r}" if raw.ndim == 0 else f" (dtype {raw.dtype})"
            raise ShapeError(f"{name}{shown}: strings and bytes are not numbers")
        arr = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ShapeError):
            raise
        raise ShapeError(f"{name}: cannot be read as an array of floats ({exc})") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ShapeError(f"{name}: must be a scalar or a 1-D array, got shape {arr.shape}")
    return arr


def check_bound(arg: str, values: np.ndarray, norm: str, d: int) -> np.ndarray:
    """constraints.rs ``check_bound``: lengths (a scalar or ``d`` entries per axis, a scalar
    Euclidean), every entry positive, finite and in ``[MIN_BOUND, MAX_BOUND]``; the same
    :class:`knotshift.ShapeError` / :class:`knotshift.BoundError` messages. A scalar is
    broadcast to ``d`` entries per axis."""
    from ._core import BoundError, ShapeError

    n = values.size
    if norm == "axis":
        if n != 1 and n != d:
            raise ShapeError(
                f"{arg}: has length {n}; with norm='axis' it must be a scalar or have one "
                f"entry per axis (d = {d})"
            )
    elif n != 1:
        raise ShapeError(f"{arg}: has length {n}; with norm='euclidean' it must be a scalar")
    for index, value in enumerate(values.tolist()):
        if not (math.isfinite(value) and value > 0.0):
            raise BoundError(
                f"{arg}[{index}] = {rust_debug(value)}: bounds must be positive finite numbers"
            )
        if not MIN_BOUND <= value <= MAX_BOUND:
            raise BoundError(
                f"{arg}[{index}] = {rust_debug(value)}: bounds must lie between 1e-290 and "
                "1e290 (beyond, double precision cannot hold the constraints exactly; rescale "
                "the units)"
            )
    if norm == "axis" and n == 1:
        return np.full(d, values[0])
    return values.copy()


def _speed_bound(self: Limits) -> float:
    """Upper bound on the Euclidean speed of a motion within the limits: ``V`` (Euclidean) or
    ``sqrt(sum V_i^2)`` (per axis), summed left to right."""
    if self.norm == "euclidean":
        return 3.0 * float(self.vlim[0])
    s = 0.0
    for v in self.vlim.tolist():
        w = 3.0 * v
        s += w * w
    return math.sqrt(s)


Limits.speed_bound = _speed_bound  # type: ignore[attr-defined]


def norm_ratio(v: np.ndarray, lim: np.ndarray, norm: str) -> float:
    """``|v| / lim``: per axis the largest ``|v_i| / lim_i``; Euclidean
    ``m sqrt(sum (v_i / m)^2) / lim`` with ``m = max |v_i|`` (no underflow or overflow; squares
    summed left to right). A NaN ratio (an overflowed difference) counts as infinite."""
    if norm == "axis":
        with np.errstate(invalid="ignore", over="ignore"):
            r = np.abs(v) / lim
        out = float(np.nan if np.any(np.isnan(r)) else np.max(r))
    else:
        vals = v.tolist()
        m = max((abs(c) for c in vals), default=0.0)
        if any(math.isnan(c) for c in vals):
            m = math.nan
        if m == 0.0:
            out = 0.0
        elif not math.isfinite(m):
            out = m
        else:
            s = 0.0
            for c in vals:
                y = c / m
                s += y * y
            out = m * math.sqrt(s) / float(lim[0])
    return math.inf if math.isnan(out) else out


def span(h: list[float], a: int, b: int) -> float:
    """``t_b - t_a`` as the left-to-right sum ``h[a] + ... + h[b-1]``."""
    s = h[a]
    for v in h[a + 1 : b]:
        s += v
    return s


def first_derivative_point(x: list[np.ndarray], h: list[float], k: int) -> np.ndarray:
    """(5): ``x^(1)_k = (x_k - x_{k-1}) / (t_{k+3} - t_k)``."""
    return (x[k] - x[k - 1]) / span(h, k, k + 3)


def second_derivative_point(
    x1_prev: np.ndarray, x1_k: np.ndarray, h: list[float], k: int
) -> np.ndarray:
    """(6): ``x^(2)_k = (x^(1)_k - x^(1)_{k-1}) / (t_{k+2} - t_k)``."""
    return (x1_k - x1_prev) / span(h, k, k + 2)


def third_derivative_point(
    x2_prev: np.ndarray, x2_k: np.ndarray, h: list[float], k: int
) -> np.ndarray:
    """The jerk coefficient ``x^(3)_k = (x^(2)_k - x^(2)_{k-1}) / h_k``: the jerk ``6 x^(3)_k``
    on span ``[t_k, t_{k+1}]`` (the jerk of a cubic is constant there)."""
    return (x2_k - x2_prev) / h[k]


def _fmax(a: float, b: float) -> float:
    """Rust's ``f64::max``: the other operand where one is NaN."""
    if a != a:
        return b
    if b != b:
        return a
    return b if b > a else a


def _fmin(a: float, b: float) -> float:
    """Rust's ``f64::min``: the other operand where one is NaN."""
    if a != a:
        return b
    if b != b:
        return a
    return b if b < a else a


#: Machine epsilon of float64 (Rust's ``f64::EPSILON``).
EPS = float(np.finfo(np.float64).eps)


def _take(m: float, r: float) -> float:
    """The core's running maximum ``if r > m || r.is_nan() { m = r (NaN as inf) }``."""
    if r != r:
        return math.inf
    return r if r > m else m


def jerk_ratio_in(x: list[np.ndarray], h: list[float], limits: Limits, lo: int, hi: int) -> float:
    """Largest jerk ratio ``6 |x^(3)_k| / J`` for ``k = lo..hi`` clipped to ``3..N``
    (constraints.rs ``jerk_ratio_in``); 0 without a jerk bound. ``x^(3)_k`` reads
    ``h_{k-2..k+2}``."""
    if limits.jlim is None:
        return 0.0
    big_n = len(x) - 1
    lo, hi = max(lo, 3), min(hi, big_n)
    if lo > hi:
        return 0.0
    x1a = first_derivative_point(x, h, lo - 2)
    x1b = first_derivative_point(x, h, lo - 1)
    x2p = second_derivative_point(x1a, x1b, h, lo - 1)
    m = 0.0
    for k in range(lo, hi + 1):
        x1a, x1b = x1b, first_derivative_point(x, h, k)
        x2 = second_derivative_point(x1a, x1b, h, k)
        x3 = third_derivative_point(x2p, x2, h, k)
        m = _take(m, norm_ratio(x3, limits.jlim, limits.norm))
        x2p = x2
    return m


def cbrt(v: float) -> float:
    """The cube root correctly rounded to nearest, as Rust's ``f64::cbrt`` (the core links the
    CORE-MATH port of compiler-builtins' libm, which is correctly rounded; glibc's ``cbrt``
    behind :func:`math.cbrt` is not): glibc's result moved by an ulp while a rounding midpoint,
    cubed exactly, lies on the wrong side of ``v``."""
    if v == 0.0 or not math.isfinite(v):
        return math.cbrt(v)
    a = abs(v)
    exact = Fraction(a)
    y = math.cbrt(a)
    while True:
        below = math.nextafter(y, 0.0)
        if ((Fraction(y) + Fraction(below)) / 2) ** 3 > exact:
            y = below
            continue
        above = math.nextafter(y, math.inf)
        if ((Fraction(y) + Fraction(above)) / 2) ** 3 < exact:
            y = above
            continue
        return y if v > 0 else -y


def _signum(v: float) -> float:
    """Rust's ``f64::signum`` (``-1.0`` for ``-0.0``, NaN for NaN)."""
    return v if v != v else math.copysign(1.0, v)


def _dot(x: list[float], y: list[float]) -> float:
    s = 0.0
    for a, b in zip(x, y):
        s += a * b
    return s


#: Bisection steps for a root of the Euclidean stationarity cubic (extrema.rs ``ROOT_STEPS``).
ROOT_STEPS = 100


def stationary_points(a: list[float], b: list[float], c: list[float]) -> list[float]:
    """extrema.rs ``stationary_points``: the roots in ``(0, 1)`` of ``g(u) = (a + b u + c u^2) .
    (b + 2 c u)`` (half the derivative of ``|a + b u + c u^2|^2``), each by 100 bisection steps
    on a piece of ``[0, 1]`` where ``g`` is monotone (split at the roots of ``g'``)."""
    g0 = _dot(a, b)
    g1 = _dot(b, b) + 2.0 * _dot(a, c)
    g2 = 3.0 * _dot(b, c)
    g3 = 2.0 * _dot(c, c)

    def g(u: float) -> float:
        return ((g3 * u + g2) * u + g1) * u + g0

    cuts = [0.0, 1.0]
    qa, qb, qc = 3.0 * g3, 2.0 * g2, g1
    if qa != 0.0:
        disc = qb * qb - 4.0 * qa * qc
        if disc >= 0.0:
            r = math.sqrt(disc)
            for u in ((-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)):
                if 0.0 < u < 1.0:
                    cuts.append(u)
    elif qb != 0.0:
        u = -qc / qb
        if 0.0 < u < 1.0:
            cuts.append(u)
    cuts.sort()
    out = []
    for lo, hi in zip(cuts, cuts[1:]):
        glo, ghi = g(lo), g(hi)
        if glo == 0.0:
            out.append(lo)
            continue
        if _signum(glo) == _signum(ghi):
            continue
        for _ in range(ROOT_STEPS):
            mid = 0.5 * (lo + hi)
            if _signum(g(mid)) == _signum(glo):
                lo = mid
            else:
                hi = mid
        out.append(0.5 * (lo + hi))
    return out


def _bezier_at(u: float, b0: list[float], b1: list[float], b2: list[float]) -> np.ndarray:
    """The quadratic Bezier curve ``(1-u)^2 b0 + 2 u (1-u) b1 + u^2 b2``, per axis."""
    w = 1.0 - u
    return np.array([w * w * p + 2.0 * u * w * q + u * u * r for p, q, r in zip(b0, b1, b2)])


def exact_velocity_in(
    x: list[np.ndarray], h: list[float], limits: Limits, slo: int, shi: int
) -> float:
    """Exact ``max |x'(t)| / V`` over the spans ``[t_s, t_{s+1}]``, ``s = slo..shi`` clipped to
    ``3..N`` (constraints.rs ``exact_velocity_in``). On span ``s`` the velocity is the quadratic
    Bezier curve ``3 (b0, b1, b2)``, ``b0 = (h_s x^(1)_{s-2} + h_{s-1} x^(1)_{s-1}) / (h_{s-1} +
    h_s)``, ``b1 = x^(1)_{s-1}``, ``b2 = (h_{s+1} x^(1)_{s-1} + h_s x^(1)_s) / (h_s +
    h_{s+1})``; its maximum is at an end or at a stationary point (closed form per axis,
    :func:`stationary_points` for the Euclidean norm; beyond 8 axes the Euclidean bound falls
    back to the span's control polygon). Span ``s`` reads ``h_{s-2..s+2}``."""
    big_n = len(x) - 1
    slo, shi = max(slo, 3), min(shi, big_n)
    if slo > shi:
        return 0.0
    d = len(x[0])
    vlim = limits.vlim
    lims = vlim.tolist()
    p0 = first_derivative_point(x, h, slo - 2).tolist()
    p1 = first_derivative_point(x, h, slo - 1).tolist()
    m = 0.0
    for s in range(slo, shi + 1):
        p2 = first_derivative_point(x, h, s).tolist()
        hl, hs, hr = h[s - 1], h[s], h[s + 1]
        wl, wr = 1.0 / (hl + hs), 1.0 / (hs + hr)
        if limits.norm == "axis":
            for a in range(d):
                b0 = (hs * p0[a] + hl * p1[a]) * wl
                b1 = p1[a]
                b2 = (hr * p1[a] + hs * p2[a]) * wr
                v = _fmax(abs(b0), abs(b2))
                den = b0 - 2.0 * b1 + b2
                if den != 0.0:
                    u = (b0 - b1) / den
                    if 0.0 < u < 1.0:
                        w = 1.0 - u
                        v = _fmax(v, abs(w * w * b0 + 2.0 * u * w * b1 + u * u * b2))
                m = _take(m, v / lims[a])
        else:
            # The Bezier points of each axis (Rust recomputes them per use: the same values).
            b0s = [(hs * p0[a] + hl * p1[a]) * wl for a in range(d)]
            b2s = [(hr * p1[a] + hs * p2[a]) * wr for a in range(d)]
            best = 0.0
            for u in (0.0, 1.0):
                best = _fmax(best, norm_ratio(_bezier_at(u, b0s, p1, b2s), vlim, "euclidean"))
            if d <= 8:
                ca, cb, cc = [0.0] * d, [0.0] * d, [0.0] * d
                scale = 0.0
                for a in range(d):
                    ca[a] = b0s[a]
                    cb[a] = 2.0 * (p1[a] - b0s[a])
                    cc[a] = b0s[a] - 2.0 * p1[a] + b2s[a]
                    scale = _fmax(_fmax(_fmax(scale, abs(ca[a])), abs(cb[a])), abs(cc[a]))
                if scale > 0.0 and math.isfinite(scale):
                    for a in range(d):
                        ca[a] /= scale
                        cb[a] /= scale
                        cc[a] /= scale
                    for u in stationary_points(ca, cb, cc)[:5]:
                        q = _bezier_at(u, b0s, p1, b2s)
                        best = _fmax(best, norm_ratio(q, vlim, "euclidean"))
            else:
                # Beyond 8 axes: the control polygon (conservative) for this span.
                for q in (p0, p1, p2):
                    best = _fmax(best, norm_ratio(np.array(q), vlim, "euclidean"))
            m = _take(m, best)
        p0, p1 = p1, p2
    return m


def ratios_between(
    x: list[np.ndarray], h: list[float], limits: Limits, lo: int, hi: int
) -> tuple[float, float]:
    """Largest velocity ratio of ``x^(1)_k`` and acceleration ratio of ``x^(2)_k`` for ``k =
    lo..hi`` (acceleration from ``k = 2``); with the exact velocity bound, the velocity instead
    over the spans reading ``x^(1)_lo..x^(1)_hi`` (``lo..hi + 2``)."""
    rv = ra = 0.0
    prev = first_derivative_point(x, h, lo - 1) if lo >= 2 else None
    if limits.exact_velocity:
        rv = exact_velocity_in(x, h, limits, lo, hi + 2)
    for k in range(lo, hi + 1):
        cur = first_derivative_point(x, h, k)
        if not limits.exact_velocity:
            rv = _fmax(rv, norm_ratio(cur, limits.vlim, limits.norm))
        if k >= 2:
            acc = second_derivative_point(prev, cur, h, k)
            ra = _fmax(ra, norm_ratio(acc, limits.alim, limits.norm))
        prev = cur
    return rv, ra


def all_ratios(x: list[np.ndarray], h: list[float], limits: Limits) -> tuple[float, float]:
    """Largest velocity ratio (``k = 1..N``, or the exact span maxima) and acceleration ratio
    (``k = 2..N``), the jerk ratio (``k = 3..N``) folded into the second."""
    big_n = len(x) - 1
    rv, ra = ratios_between(x, h, limits, 1, big_n)
    return rv, _fmax(ra, jerk_ratio_in(x, h, limits, 3, big_n))


def touched_ratio(x: list[np.ndarray], h: list[float], i: int, limits: Limits) -> float:
    """Largest ratio among the constraints interval ``h[i]`` touches (NOTES 4): ``x^(1)_k`` for
    ``k = i-2..i`` and ``x^(2)_k`` for ``k = i-2..i+1``, clipped to ``1..N`` and ``2..N``. With
    the exact velocity bound the polygon part is left out (:meth:`State.ratio_with` checks the
    spans ``i-2..i+2`` instead)."""
    big_n = len(x) - 1
    lo1 = i - 3 if i >= 4 else 1
    hi1 = min(i + 1, big_n)
    x1 = {k: first_derivative_point(x, h, k) for k in range(lo1, hi1 + 1)}
    m = 0.0
    if not limits.exact_velocity:
        for k in range(max(i - 2, 1), min(i, big_n) + 1):
            m = _fmax(m, norm_ratio(x1[k], limits.vlim, limits.norm))
    for k in range(max(i - 2, 2, lo1 + 1), min(i + 1, big_n) + 1):
        acc = second_derivative_point(x1[k - 1], x1[k], h, k)
        m = _fmax(m, norm_ratio(acc, limits.alim, limits.norm))
    return m


# --------------------------------------------------------------------------------------------
# The planner's steps
# --------------------------------------------------------------------------------------------


def dedupe_points(points: np.ndarray) -> tuple[np.ndarray, list[int], list[int]]:
    """Merge exactly repeated consecutive rows. Returns kept rows, their input indices, and the
    dropped indices."""
    keep = [0]
    merged = []
    for r in range(1, points.shape[0]):
        if np.array_equal(points[r], points[r - 1]):
            merged.append(r)
        else:
            keep.append(r)
    if len(keep) < 2:
        raise ValueError("all points are identical; there is no motion to plan")
    return points[keep], keep, merged


def tripled_control_points(points: np.ndarray) -> tuple[list[np.ndarray], list[int]]:
    """NOTES 1: ``x_0 = x_1 = x_2 = p_0``, interior points, ``x_{N-2} = x_{N-1} = x_N = p_{M-1}``,
    so that velocity and acceleration vanish at both ends."""
    m = points.shape[0]
    x = [points[0].copy(), points[0].copy()] + [points[r].copy() for r in range(m)]
    x += [points[m - 1].copy(), points[m - 1].copy()]
    origin = [0, 0, *range(m), m - 1, m - 1]
    return x, origin


def rounding_margin(h: list[float], eta: float) -> float:
    """``16 eps T0 / eta`` for the initial intervals (duration ``T0``): more than three times
    the relative rounding a returned interval can suffer; refused beyond ``1e-4``."""
    t0 = 0.0
    for v in h:
        t0 += v
    margin = 16.0 * float(np.finfo(np.float64).eps) * t0 / eta
    if not margin <= 1e-4:
        raise ValueError(f"the motion is too long for intervals of {eta} s in double precision")
    return margin


def initial_intervals(x: list[np.ndarray], limits: Limits, eta: float) -> list[float]:
    """NOTES 2 and section 3: clamped uniform knots ``h_3 = ... = h_N = lambda`` with the smallest
    ``lambda`` making the bounds hold (velocity scales with ``1/lambda``, acceleration with
    ``1/lambda^2``, jerk with ``1/lambda^3``) and every interval at least ``eta``."""
    big_n = len(x) - 1
    h = [0.0] * 3 + [1.0] * (big_n - 2) + [0.0] * 3
    rv, ra = ratios_between(x, h, limits, 1, big_n)
    rj = jerk_ratio_in(x, h, limits, 3, big_n)
    lam = _fmax(_fmax(_fmax(rv, math.sqrt(ra)), cbrt(rj)), eta)
    for _ in range(64):
        if not math.isfinite(lam):
            break
        h = [0.0] * 3 + [lam] * (big_n - 2) + [0.0] * 3
        rv, ra = all_ratios(x, h, limits)
        if rv <= 1.0 and ra <= 1.0:
            return h
        lam *= 1.0 + 4.0 * np.finfo(np.float64).eps
    raise ValueError("no finite uniform stretch makes the bounds hold")


@dataclass
class State:
    """Control points (one row per entry), intervals, and each control point's programmed index."""

    x: list[np.ndarray]
    h: list[float]
    origin: list[int]
    #: Per piece ``s`` (indexed like ``h``): changed by an accepted removal under a contour
    #: tolerance, so later knot shifts must keep it within the tolerance.
    guarded: list[bool] = field(default_factory=list)
    evals: int = 0

    def __post_init__(self) -> None:
        if not self.guarded:
            self.guarded = [False] * len(self.h)

    @property
    def big_n(self) -> int:
        return len(self.x) - 1

    def duration(self) -> float:
        s = 0.0
        for v in self.h:
            s += v
        return s

    def ratio_with(self, i: int, value: float, limits: Limits) -> float:
        """Touched ratio if ``h[i]`` were ``value`` (shift.rs ``ratio_with``): with the exact
        velocity bound also the velocity on spans ``i-2..i+2``, with a jerk bound the jerk on
        spans ``i-2..i+2`` (each reads ``h_{s-2..s+2}``)."""
        old = self.h[i]
        self.h[i] = value
        r = touched_ratio(self.x, self.h, i, limits)
        if limits.exact_velocity:
            r = _fmax(r, exact_velocity_in(self.x, self.h, limits, max(i - 2, 0), i + 2))
        if limits.jlim is not None:
            r = _fmax(r, jerk_ratio_in(self.x, self.h, limits, max(i - 2, 0), i + 2))
        self.h[i] = old
        self.evals += 1
        return r

    def touches_guarded(self, i: int) -> bool:
        """Whether interval ``i`` touches a guarded piece ``s = i-2..i+2``."""
        return any(self.guarded[s] for s in range(max(i - 2, 3), min(i + 2, self.big_n) + 1))

    def guarded_within(self, i: int, value: float, contour: Contour) -> bool:
        """With ``h[i] = value``, is every guarded piece ``s = i-2..i+2`` within tolerance?"""
        pieces = [s for s in range(max(i - 2, 3), min(i + 2, self.big_n) + 1) if self.guarded[s]]
        if not pieces:
            return True
        old = self.h[i]
        self.h[i] = value
        ok = all(contour.piece_within(self.x, self.h, self.origin, s) for s in pieces)
        self.h[i] = old
        return ok

    def knots(self, eta: float) -> np.ndarray:
        """The absolute knots: cumulative sums by :func:`knot_after` (shift.rs) with the floor
        ``eta``."""
        t = [0.0]
        acc = 0.0
        for v in self.h:
            acc = knot_after(acc, v, eta)
            t.append(acc)
        return np.array(t)


def knot_after(t: float, h: float, floor: float) -> float:
    """shift.rs ``knot_after``: ``t + h``, raised by an ulp (at most four times) where rounding
    would put ``s - t`` of a nonzero interval below ``floor``, so that every knot difference is
    at least ``eta``."""
    s = t + h
    if h > 0.0 and s - t < floor:
        for _ in range(4):
            if s - t >= floor or not (math.isfinite(s) and s > 0.0):
                break
            s = math.nextafter(s, math.inf)
    return s


def relax_interval(
    state: State,
    i: int,
    limits: Limits,
    eta: float,
    eps: float,
    contour: Contour | None = None,
    bracket: str = "bisection",
) -> str:
    """Section 3, (13): shrink ``h[i]`` (the paper's knot ``t_j``, ``j = i + 1``) by one-sided
    bisection (NOTES 7) until a touched constraint is within ``eps`` of its bound, or to ``eta``.
    Next to a removed knot (with a contour tolerance) the guarded pieces must stay within it.
    With ``bracket="illinois"`` the bracket is searched by :func:`relax_illinois` instead (the
    interior-point method's polishing sweeps).

    Returns ``"binding"`` (nothing to gain), ``"shrunk"`` or ``"floor"`` (at ``eta``).
    """
    h0 = state.h[i]
    r0 = state.ratio_with(i, h0, limits)
    if r0 >= 1.0 - eps:
        return "binding"
    if h0 <= eta:
        return "floor"

    def feasible(value: float) -> tuple[bool, float]:
        r = state.ratio_with(i, value, limits)
        ok = r <= 1.0 and (contour is None or state.guarded_within(i, value, contour))
        return ok, r

    ok_eta, r_eta = feasible(eta)
    if ok_eta:
        state.h[i] = eta
        return "floor"
    # Next to a guarded piece the contour, not a bound, can hold the interval (no ratio reaches
    # 1 - eps): the search stops once its bracket is within HELD_BRACKET eps of its feasible
    # end, and h0 (1 - eps) is tried first (where the contour holds the interval, that ends it).
    held = contour is not None and state.touches_guarded(i)
    if held:
        probe = h0 * (1.0 - eps)
        if probe > eta and not feasible(probe)[0]:
            return "shrunk"
    if bracket == "illinois":
        return relax_illinois(state, i, limits, eta, eps, contour, r0, r_eta, held)
    lo, hi = eta, h0  # hi is always feasible, lo never
    for _ in range(MAX_BISECTION_STEPS):
        mid = 0.5 * (lo + hi)
        if not (lo < mid < hi) or (held and hi - lo <= HELD_BRACKET * eps * hi):
            break
        ok, r = feasible(mid)
        if ok:
            hi = mid
            if r >= 1.0 - eps:
                break
        else:
            lo = mid
    state.h[i] = hi
    return "shrunk"


def relax_illinois(
    state: State,
    i: int,
    limits: Limits,
    eta: float,
    eps: float,
    contour: Contour | None,
    r0: float,
    r_eta: float,
    held: bool = False,
) -> str:
    """shift.rs ``relax_illinois``: :func:`relax_interval`'s bracket ``[eta, h_i]`` (``h_i``
    feasible with ratio ``r0 < 1 - eps``, ``eta`` not, with ratio ``r_eta``) searched by regula
    falsi with the Illinois modification on ``f = ratio - (1 - eps / 2)``, safeguarded by
    bisection: the midpoint unless the secant point lies inside the bracket by 1 % of its width,
    and no secant after a step that failed to halve the bracket. A contour rejection or a
    non-finite ratio gives no slope (bisect next). The guarantee is bisection's, one-sided.
    ``held``: a guarded piece touches the interval (the bracket stops within relative
    ``HELD_BRACKET eps``)."""
    target = 1.0 - 0.5 * eps
    lo, hi = eta, state.h[i]
    flo = r_eta - target if math.isfinite(r_eta) and r_eta > 1.0 else math.nan
    fhi = r0 - target
    side = 0  # which end stayed twice in a row (Illinois halving)
    width = hi - lo
    for _ in range(MAX_BISECTION_STEPS):
        if math.isfinite(flo) and flo > 0.0 and fhi < 0.0:
            secant = hi - fhi * (hi - lo) / (fhi - flo)
        else:
            secant = math.nan
        margin = 0.01 * (hi - lo)
        if math.isfinite(secant) and lo + margin < secant < hi - margin:
            mid = secant
        else:
            mid = 0.5 * (lo + hi)
        if not (lo < mid < hi) or (held and hi - lo <= HELD_BRACKET * eps * hi):
            break
        r = state.ratio_with(i, mid, limits)
        ok = r <= 1.0 and (contour is None or state.guarded_within(i, mid, contour))
        if ok:
            hi = mid
            fhi = r - target
            if r >= 1.0 - eps:
                break
            if side == 1:
                flo *= 0.5
            side = 1
        else:
            lo = mid
            flo = r - target if math.isfinite(r) and r > 1.0 else math.nan
            if side == -1:
                fhi *= 0.5
            side = -1
        # Bisection safeguard: the bracket must at least halve every two steps.
        w = hi - lo
        if w > 0.5 * width:
            flo = math.nan
        width = min(max(w, 0.0), width)
    state.h[i] = hi
    return "shrunk"


def distance_to_polyline(q: np.ndarray, points: np.ndarray, lo: int, hi: int) -> float:
    """Distance from ``q`` to the polyline through ``points[lo..=hi]``."""
    if lo == hi:
        s = 0.0
        for c in (q - points[lo]).tolist():
            s += c * c
        return math.sqrt(s)
    best = math.inf
    for k in range(lo, hi):
        best = min(best, segment_distance(q, points, k))
    return best


def eval_piece(x: list[np.ndarray], h: list[float], s: int, tau: float) -> np.ndarray:
    """The cubic piece on ``[t_s, t_{s+1}]`` at ``t_s + tau`` by de Boor, from ``x_{s-3..s}``
    and knots relative to ``t_s``."""
    u = [
        -(h[s - 2] + h[s - 1]),
        -h[s - 1],
        0.0,
        h[s],
        h[s] + h[s + 1],
        h[s] + h[s + 1] + h[s + 2],
    ]
    work = [x[s - 3 + r].copy() for r in range(4)]
    for level in range(1, 4):
        for r in range(3, level - 1, -1):
            left, right = u[r - 1], u[r + 3 - level]
            den = right - left
            alpha = (tau - left) / den if den > 0 else 0.0
            work[r] = (1.0 - alpha) * work[r - 1] + alpha * work[r]
    return work[3]


#: Most distance evaluations of :meth:`Contour.piece_within`'s refinement per piece (beyond
#: its samples); a piece whose bound is not proved within them counts as outside.
MAX_REFINE_EVALUATIONS = 512

#: Most halvings of one sample interval in :meth:`Contour.piece_within`.
MAX_REFINE_DEPTH = 48


def segment_distance(q: np.ndarray, points: np.ndarray, k: int) -> float:
    """Distance from ``q`` to the segment from ``points[k]`` to ``points[k + 1]`` (contour.rs
    ``segment_distance``)."""
    a, b = points[k], points[k + 1]
    vv = wv = 0.0
    for vi, wi in zip((b - a).tolist(), (q - a).tolist()):
        vv += vi * vi
        wv += wi * vi
    tau = min(max(wv / vv, 0.0), 1.0) if vv > 0 else 0.0
    s = 0.0
    for qi, ai, bi in zip(q.tolist(), a.tolist(), b.tolist()):
        r = qi - ai - tau * (bi - ai)
        s += r * r
    return math.sqrt(s)


def nearest_segment(q: np.ndarray, points: np.ndarray, lo: int, hi: int, seed: int) -> tuple:
    """contour.rs ``nearest``: the distance to the polyline through ``points[lo..=hi]`` (``lo <
    hi``) and a segment at that distance: ``seed`` first, then ``lo..hi`` in order, a segment
    replacing the best only if strictly nearer."""
    best, best_k = segment_distance(q, points, seed), seed
    if best == 0.0:
        return best, best_k
    for k in range(lo, hi):
        dist = segment_distance(q, points, k)
        if dist < best:
            best, best_k = dist, k
    return best, best_k


def distance_within(
    q: np.ndarray, points: np.ndarray, lo: int, hi: int, enough: float, hint: int
) -> tuple:
    """contour.rs ``distance_within``: the distance to the polyline, or, if segment ``hint``
    or one next to it lies within ``enough``, that segment's distance; with the segment used
    (the new hint)."""
    if lo == hi:
        return distance_to_polyline(q, points, lo, hi), hint
    start = min(max(hint, lo), hi - 1)
    for k in (start, start + 1, start - 1):
        if lo <= k < hi:
            dist = segment_distance(q, points, k)
            if dist <= enough:
                return dist, k
    return nearest_segment(q, points, lo, hi, start)


def piece_acceleration(x: list[np.ndarray], h: list[float], s: int) -> float:
    """contour.rs ``piece_acceleration``: the largest Euclidean norm of ``x''`` on piece ``s``,
    at one of its ends: ``6 (D_k / S_k - D_{k-1} / S_{k-1}) / P_k`` for ``k = s - 1, s``."""
    best = 0.0
    for k in (s - 1, s):
        s0 = h[k - 1] + h[k] + h[k + 1]
        s1 = h[k] + h[k + 1] + h[k + 2]
        pk = h[k] + h[k + 1]
        sq = 0.0
        for x2, x1, x0 in zip(x[k].tolist(), x[k - 1].tolist(), x[k - 2].tolist()):
            d0 = x1 - x0
            d1 = x2 - x1
            a = 6.0 * (d1 / s1 - d0 / s0) / pk
            sq += a * a
        best = _fmax(best, math.sqrt(sq))
    return best


@dataclass(frozen=True)
class Contour:
    """The contour tolerance: pieces changed by a removal must stay within ``tol`` of the
    polyline through ``points``. ``speed`` bounds the Euclidean speed of a feasible motion.

    With ``arm = (l1, l2)`` the curve is in the joint space of a two-joint arm: each sample is
    mapped to the working point (:func:`forward_kinematics`) before its distance to the
    Cartesian polyline ``points`` is measured, and ``speed`` bounds the working point's speed."""

    tol: float
    points: np.ndarray
    speed: float
    arm: tuple[float, float] | None = None

    def piece_within(self, x: list[np.ndarray], h: list[float], origin: list[int], s: int) -> bool:
        """contour.rs ``piece_within``: piece ``s`` within tolerance of the polyline through
        the programmed points of ``x_{s-4..s+1}``, everywhere (up to 64 ulps of the
        coordinates): ``SAMPLES_PER_PIECE + 1`` samples, and between two samples a branch and
        bound that halves an interval while its upper bound on the distance could break the
        tolerance. On ``[a, b]`` the bound is the least of the Lipschitz bound ``(f_a + f_b) /
        2 + speed (b - a) / 2`` and (without an arm) ``max(g_a, g_b) + acc (b - a)^2 / 8`` for
        the segment of either end (``g``: both ends' distances to it, ``acc``: the piece's
        largest ``|x''|``). Undecided within ``MAX_REFINE_EVALUATIONS`` or
        ``MAX_REFINE_DEPTH`` halvings: outside (conservative)."""
        lo = origin[max(s - 4, 0)]
        hi = origin[min(s + 1, len(origin) - 1)]
        hs = h[s]
        scale = self.tol
        for r in range(s - 3, s + 1):
            for v in x[r].tolist():
                scale = _fmax(scale, abs(v))
        noise = 64.0 * EPS * scale
        if self.arm is None:
            local = 0.0
            for k in range(s - 2, s + 1):
                sq = 0.0
                for vi in (x[k] - x[k - 1]).tolist():
                    sq += vi * vi
                local = _fmax(local, 3.0 * math.sqrt(sq) / (h[k] + h[k + 1] + h[k + 2]))
            speed = _fmin(local, self.speed)
            acc: float | None = piece_acceleration(x, h, s)
        else:
            speed = self.speed
            acc = None
        enough = self.tol
        hint = [lo]

        def measure(tau: float) -> tuple:
            q = eval_piece(x, h, s, tau)
            if self.arm is not None:
                q = forward_kinematics(self.arm, q)
            dist, hint[0] = distance_within(q, self.points, lo, hi, enough, hint[0])
            return q, dist, hint[0]

        def bound(
            pa: np.ndarray, pb: np.ndarray, fa: float, fb: float, ka: int, kb: int, length: float
        ) -> float:
            out = 0.5 * (fa + fb) + 0.5 * speed * length
            if acc is not None and lo < hi:
                curve = acc * length * length * 0.125
                for k in (ka, kb):
                    g = _fmax(
                        segment_distance(pa, self.points, k), segment_distance(pb, self.points, k)
                    )
                    out = _fmin(out, g + curve)
            return out

        evaluations = 0
        prev: tuple = ()
        prev_tau = 0.0
        for step in range(SAMPLES_PER_PIECE + 1):
            tau = hs * (step / SAMPLES_PER_PIECE)
            cur = measure(tau)
            if cur[1] > self.tol:
                return False
            if step > 0:
                stack = [(prev_tau, tau, prev, cur, 0)]
                while stack:
                    a, b, (pa, fa, ka), (pb, fb, kb), depth = stack.pop()
                    if bound(pa, pb, fa, fb, ka, kb, b - a) + noise <= self.tol:
                        continue
                    if evaluations >= MAX_REFINE_EVALUATIONS or depth >= MAX_REFINE_DEPTH:
                        return False
                    m = 0.5 * (a + b)
                    if not a < m < b:
                        return False
                    evaluations += 1
                    mid = measure(m)
                    if mid[1] > self.tol:
                        return False
                    stack.append((m, b, mid, (pb, fb, kb), depth + 1))
                    stack.append((a, m, (pa, fa, ka), mid, depth + 1))
            prev, prev_tau = cur, tau
        return True


def forward_kinematics(arm: tuple[float, float], phi: np.ndarray) -> np.ndarray:
    """The paper's kinematic transformation (section 1): ``x = l1 cos(phi1) + l2 cos(phi1 +
    phi2)``, ``y = l1 sin(phi1) + l2 sin(phi1 + phi2)`` (scalar libm calls, as in Rust)."""
    l1, l2 = arm
    p1, p2 = float(phi[0]), float(phi[1])
    p12 = p1 + p2
    return np.array(
        [l1 * math.cos(p1) + l2 * math.cos(p12), l1 * math.sin(p1) + l2 * math.sin(p12)]
    )


def arm_speed_bound(arm: tuple[float, float], limits: Limits) -> float:
    """Upper bound on the working point's speed for joint speeds within ``limits``: ``|p'| <=
    l1 |w1| + l2 |w1 + w2|``, so ``(l1 + l2) V1 + l2 V2`` per axis and ``sqrt((l1 + l2)^2 +
    l2^2) V`` for a Euclidean bound."""
    l1, l2 = arm
    if limits.norm == "axis":
        return (l1 + l2) * (3.0 * float(limits.vlim[0])) + l2 * (3.0 * float(limits.vlim[1]))
    return math.sqrt((l1 + l2) * (l1 + l2) + l2 * l2) * (3.0 * float(limits.vlim[0]))


def removable(state: State, j: int) -> bool:
    """The tripled end points ``x_0..x_2`` and ``x_{N-2}..x_N`` are never removed."""
    return 3 <= j and j + 3 <= state.big_n


def try_remove(state: State, j: int, limits: Limits, contour: Contour | None) -> bool:
    """NOTES 8: remove knot ``t_j`` and control point ``x_j`` (merging ``h_{j-1}`` and ``h_j``)
    if every changed constraint still holds and, with a contour tolerance, every changed curve
    piece (``s = j-3..j+2``) stays within it (measured on samples); those pieces are then
    guarded. Applies it if accepted."""
    x = state.x[:j] + state.x[j + 1 :]
    h = state.h[: j - 1] + [state.h[j - 1] + state.h[j]] + state.h[j + 1 :]
    origin = state.origin[:j] + state.origin[j + 1 :]
    n_new = len(x) - 1
    state.evals += 1
    # Changed constraints: x^(1)_k, k = j-3..j, and x^(2)_k, k = j-3..j+1.
    k_lo = max(j - 4, 1)
    prev = None
    for k in range(k_lo, min(j + 1, n_new) + 1):
        x1 = first_derivative_point(x, h, k)
        if (
            not limits.exact_velocity
            and j - 3 <= k <= j
            and norm_ratio(x1, limits.vlim, limits.norm) > 1.0
        ):
            return False
        if k > k_lo and k >= 2 and k >= j - 3:
            x2 = second_derivative_point(prev, x1, h, k)
            if norm_ratio(x2, limits.alim, limits.norm) > 1.0:
                return False
        prev = x1
    # With the exact velocity bound, the velocity on spans s = j-3..j+2 (it reads the changed
    # x^(1) or the merged interval); with a jerk bound, the jerk on the same spans.
    lo, hi = max(j - 3, 3), min(j + 2, n_new)
    if limits.exact_velocity and lo <= hi and exact_velocity_in(x, h, limits, lo, hi) > 1.0:
        return False
    if limits.jlim is not None and lo <= hi and jerk_ratio_in(x, h, limits, lo, hi) > 1.0:
        return False
    changed = range(max(j - 3, 3), min(j + 2, n_new) + 1)
    if contour is not None:
        if not all(contour.piece_within(x, h, origin, s) for s in changed):
            return False
    guarded = state.guarded[: j - 1] + [state.guarded[j - 1] or state.guarded[j]]
    guarded += state.guarded[j + 1 :]
    if contour is not None:
        for s in changed:
            guarded[s] = True
    state.x, state.h, state.origin, state.guarded = x, h, origin, guarded
    return True


#: removal.rs ``MIN_DECIMATION_RUN``: shorter runs of floor intervals are not decimated.
MIN_DECIMATION_RUN = 32
#: removal.rs ``MIN_DECIMATION_SHARE``: the merged intervals' least share of the duration.
MIN_DECIMATION_SHARE = 0.2


#: removal.rs ``MAX_DECIMATION_STRIDE``.
MAX_DECIMATION_STRIDE = 64


def run_stride(state: State, limits: Limits, lo: int, hi: int) -> int:
    """removal.rs ``run_stride``: the median over the constraints ``k = lo..hi`` of a floor run
    of ``min(1 / r_v, 1 / sqrt(r_a))`` (control polygon), truncated, clamped to ``2..=64``."""
    top = float(MAX_DECIMATION_STRIDE)
    prev = first_derivative_point(state.x, state.h, lo - 1)
    gains = []
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in range(lo, hi + 1):
            cur = first_derivative_point(state.x, state.h, k)
            acc = second_derivative_point(prev, cur, state.h, k)
            rv = norm_ratio(cur, limits.vlim, limits.norm)
            ra = norm_ratio(acc, limits.alim, limits.norm)
            inv_v = 1.0 / rv if rv != 0.0 else math.inf
            root = math.sqrt(ra) if ra >= 0.0 else math.nan
            inv_a = 1.0 / root if root != 0.0 else math.inf
            g = _fmin(inv_v, inv_a)
            gains.append(top if g != g else _fmin(g, top))
            prev = cur
    gains.sort()
    g = gains[len(gains) // 2]
    return min(max(int(g), 2), MAX_DECIMATION_STRIDE)


def decimate_floor_runs(state: State, limits: Limits, eta: float) -> int:
    """removal.rs ``decimate_floor_runs``: in every run of at least ``MIN_DECIMATION_RUN``
    consecutive intervals at the floor ``eta`` (if the merged intervals take at least
    ``MIN_DECIMATION_SHARE`` of the duration), merge each group of ``s`` intervals from the
    run's start (``s = run_stride``, at most the run's length; ``x_{i+1}..x_{i+s-1}`` go); then,
    if a bound broke, scale every interval by ``r (1 + 1e-9)``, ``r = max(r_v, sqrt(r_a),
    cbrt(r_j))`` (velocity, acceleration and jerk scale with ``1/r``, ``1/r^2``, ``1/r^3``).
    Returns the number removed; 0 leaves the state unchanged. No contour check (the caller
    decimates only without a tolerance)."""
    n = state.big_n
    remove = [False] * (n + 1)
    count = merged = 0
    q = 3
    while q <= n:
        if state.h[q] > eta:
            q += 1
            continue
        start = q
        while q <= n and state.h[q] <= eta:
            q += 1
        if q - start >= MIN_DECIMATION_RUN:
            stride = min(run_stride(state, limits, start, q - 1), q - start)
            i = start
            while i + stride <= q:
                before = count
                for j in range(i + 1, i + stride):
                    if removable(state, j):
                        remove[j] = True
                        count += 1
                if count > before:
                    merged += count - before + 1
                i += stride
    if count == 0 or float(merged) * eta < MIN_DECIMATION_SHARE * state.duration():
        return 0
    x = [state.x[m] for m in range(n + 1) if not remove[m]]
    origin = [state.origin[m] for m in range(n + 1) if not remove[m]]
    h: list[float] = []
    guarded: list[bool] = []
    m = 0
    while m < len(state.h):
        total, g = state.h[m], state.guarded[m]
        m += 1
        while m < len(remove) and remove[m]:
            total += state.h[m]
            g = g or state.guarded[m]
            m += 1
        h.append(total)
        guarded.append(g)
    nn = len(x) - 1
    state.evals += 1
    rv, ra = ratios_between(x, h, limits, 1, nn)
    rj = jerk_ratio_in(x, h, limits, 3, nn)
    stretch = _fmax(_fmax(rv, math.sqrt(ra)), cbrt(rj))
    if not math.isfinite(stretch):
        return 0
    if stretch > 1.0:
        factor = stretch * (1.0 + 1e-9)
        for i in range(3, nn + 1):
            h[i] *= factor
        state.evals += 1
        rv, ra = ratios_between(x, h, limits, 1, nn)
        rj = jerk_ratio_in(x, h, limits, 3, nn)
        if not (rv <= 1.0 and ra <= 1.0 and rj <= 1.0):
            return 0
    state.x, state.h, state.origin, state.guarded = x, h, origin, guarded
    return count


# --------------------------------------------------------------------------------------------
# The interior-point method (optimize.rs, banded.rs, plan.rs: improve_jointly)
# --------------------------------------------------------------------------------------------

#: The method names :func:`plan` accepts (``Method::from_str`` in plan.rs).
METHODS = ("interior-point", "sweep")
#: Relative slack of the barrier's start: the given intervals times ``1 + START_SLACK``.
START_SLACK = 0.05
#: Growth of the barrier weight ``tau`` per centring (the first step after it starts its line
#: search at ``1 / TAU_GROWTH``: along the central path's tangent).
TAU_GROWTH = 100.0
#: The first weight puts the barrier's gap ``m / tau`` at this fraction of the start's duration.
INITIAL_GAP = 0.1
#: When rounding stops the Newton steps early, the result still counts as converged if the gap
#: ``m / tau`` is below this fraction of the duration.
STALLED_GAP = 1e-6
#: Most Newton steps of one centring.
MAX_CENTRING = 30
#: The last centring (the weight that meets the gap target) stops when the Newton decrement
#: ``g^T H^-1 g`` is below this.
CENTRED = 1e-3
#: The centrings before it stop when the decrement is below this (optimize.rs CENTRED_PATH).
CENTRED_PATH = 1.0
#: Armijo constant of the line search.
ARMIJO = 1e-4
#: Halvings of the line search's step before it gives up.
MAX_BACKTRACKS = 60
#: Stop when the barrier's gap ``m / tau`` is below this fraction of the duration (optimize.rs
#: ``BARRIER_GAP``).
BARRIER_GAP = 1e-6
#: Cap on the Newton steps of one barrier solve.
MAX_NEWTON = 500
#: Half-bandwidth of the barrier's Hessian: every constraint touches at most four consecutive
#: intervals (five with a jerk bound: ``BAND_JERK``).
BAND = 3
BAND_JERK = 4
#: Most rounds of barrier solve and knot removal in :func:`improve_jointly`.
MAX_JOINT_ROUNDS = 4
#: plan.rs ``MAX_DECIMATIONS``: most floor decimations in one :func:`improve_jointly`.
MAX_DECIMATIONS = 24


def _ln(v: float) -> float:
    """``f64::ln``: ``-inf`` at zero, NaN below (``math.log`` raises there)."""
    if v > 0.0:
        return math.log(v)
    return -math.inf if v == 0.0 else math.nan


def _method_error(method: Any) -> Exception:
    """The :class:`knotshift.ParameterError` Rust's ``Method::from_str`` (a name) or
    ``knotshift._inputs.as_method`` (not a string) raises."""
    from ._core import ParameterError

    if not isinstance(method, str):
        return ParameterError(f"method = {method!r}: must be 'interior-point' or 'sweep'")
    return ParameterError(
        f"method = '{method}': unknown method; expected 'interior-point' (problem (8) in all "
        "intervals jointly) or 'sweep' (the paper's one-interval bisection)"
    )


def cholesky_banded(a: list[float], n: int, bw: int, shift: float, rel: float) -> list | None:
    """banded.rs: the Cholesky factor ``L`` of ``A + shift I + rel diag(|A|)`` for a symmetric
    band matrix stored row by row (entry ``(i, i - b)`` at ``a[i * (bw + 1) + b]``, ``b =
    0..bw``), in the same layout, followed by the reciprocals of its diagonal (``n`` more
    entries); ``None`` if it is not (numerically) positive definite. ``L[i][j] = (A[i][j] -
    sum_{k < j} L[i][k] L[j][k]) (1 / L[j][j])``, summed in order of ``k``; the diagonal's
    square sum is subtracted after the row's other entries."""
    w = bw + 1
    out = [0.0] * (n * w)
    inv = [0.0] * n
    for i in range(n):
        j0 = max(i - bw, 0)
        row = i * w
        for j in range(j0, i):
            t = a[row + (i - j)]
            for k in range(j0, j):
                t -= out[row + (i - k)] * out[j * w + (j - k)]
            out[row + (i - j)] = t * inv[j]
        s = a[row]
        s = s + shift + rel * abs(s)
        for k in range(j0, i):
            v = out[row + (i - k)]
            s -= v * v
        if not (s > 0.0 and math.isfinite(s)):
            return None
        root = math.sqrt(s)
        out[row] = root
        inv[i] = 1.0 / root
    return out + inv


def solve_banded(factor: list[float], n: int, bw: int, rhs: list[float]) -> None:
    """Solves ``L L^T z = rhs`` in place for a factor from :func:`cholesky_banded`
    (multiplying by the stored reciprocals of the diagonal)."""
    w = bw + 1
    inv = factor[n * w :]
    for i in range(n):
        s = rhs[i]
        for k in range(max(i - bw, 0), i):
            s -= factor[i * w + (i - k)] * rhs[k]
        rhs[i] = s * inv[i]
    for i in range(n - 1, -1, -1):
        s = rhs[i]
        for k in range(i + 1, min(i + bw + 1, n)):
            s -= factor[k * w + (k - i)] * rhs[k]
        rhs[i] = s * inv[i]


def accel_form(
    dl0: float, dl1: float, ip: float, i0: float, i1: float
) -> tuple[float, tuple[float, float, float], tuple[float, ...]]:
    """One acceleration ratio ``r = ((D_k / S_k - D_{k-1} / S_{k-1}) / P_k) / lim`` from the
    scaled differences ``dl0 = D_{k-1} / lim``, ``dl1 = D_k / lim`` and the inverses ``ip =
    1/P_k``, ``i0 = 1/S_{k-1}``, ``i1 = 1/S_k``; with its gradient in the forms ``(P, S_{k-1},
    S_k)`` and its second derivative as ``[PP, PS0, PS1, S0S0, S0S1, S1S1]`` (``S0S1`` is
    zero)."""
    u0 = dl0 * i0
    u1 = dl1 * i1
    r = (u1 - u0) * ip
    rp = -r * ip
    rs0 = u0 * i0 * ip
    rs1 = -u1 * i1 * ip
    return (
        r,
        (rp, rs0, rs1),
        (-2.0 * rp * ip, -rs0 * ip, -rs1 * ip, -2.0 * rs0 * i0, 0.0, -2.0 * rs1 * i1),
    )


def jerk_axis_span(
    dl0: list[float], dl1: list[float], dl2: list[float], beta: list[float], h: list[float], k: int
) -> tuple[list[float], list[float]] | None:
    """optimize.rs ``jerk_axis_span``: the per-axis jerk terms ``sum_a -ln(w_a^2 - dr_a^2)`` of
    span ``k`` (``w_a = beta_a h_k``, ``dr_a = r_{k,a} - r_{k-1,a}``), gradient and packed lower
    Hessian in the window ``h_{k-2}..h_{k+2}``; ``None`` if some ``|dr_a| >= w_a``.

    ``dr = (C - B) / P_k - (B - A) / P_{k-1}`` is linear in ``z = (A, B, C) = (D_{k-2} / (lim
    S_{k-2}), D_{k-1} / (lim S_{k-1}), D_k / (lim S_k))`` for fixed forms, so the sums over the
    axes need fourteen running sums (``sum psi_dr z``, ``sum psi_drdr z z^T``, ``sum psi_drw
    beta z``, ``sum psi_w beta``, ``sum psi_ww beta^2``) and one map to the window per span."""
    ip0 = 1.0 / (h[k - 1] + h[k])
    ip1 = 1.0 / (h[k] + h[k + 1])
    is0 = 1.0 / (h[k - 2] + h[k - 1] + h[k])
    is1 = 1.0 / (h[k - 1] + h[k] + h[k + 1])
    is2 = 1.0 / (h[k] + h[k + 1] + h[k + 2])
    wk = h[k]
    gz = [0.0, 0.0, 0.0]
    qz = [0.0] * 6  # (AA, AB, AC, BB, BC, CC)
    cz = [0.0, 0.0, 0.0]
    sw = sww = 0.0
    ok = True
    for a in range(len(beta)):
        z = (dl0[a] * is0, dl1[a] * is1, dl2[a] * is2)
        dr = (z[2] - z[1]) * ip1 - (z[1] - z[0]) * ip0
        b = beta[a]
        w = b * wk
        q = (w - dr) * (w + dr)
        if not (q > 0.0 and w > abs(dr)):
            ok = False
            continue
        iq = 1.0 / q
        f1 = 2.0 * dr * iq
        f2 = 2.0 * (w * w + dr * dr) * iq * iq
        fx = -4.0 * dr * w * iq * iq * b
        sw += -2.0 * w * iq * b
        sww += f2 * b * b
        for j in range(3):
            gz[j] += f1 * z[j]
            cz[j] += fx * z[j]
        e0, e1, e2 = f2 * z[0], f2 * z[1], f2 * z[2]
        qz[0] += e0 * z[0]
        qz[1] += e0 * z[1]
        qz[2] += e0 * z[2]
        qz[3] += e1 * z[1]
        qz[4] += e1 * z[2]
        qz[5] += e2 * z[2]
    if not ok:
        return None
    # The window gradient of dr is N z (N = E^T M: the forms' derivatives summed over the
    # window positions each form reads).
    ip0_2, ip1_2 = ip0 * ip0, ip1 * ip1
    ms0, ms1, ms2 = -ip0 * is0, (ip0 + ip1) * is1, -ip1 * is2
    na = -ip0_2 + ms0
    nb1 = ip0_2 + ms1
    nc3 = -ip1_2 + ms2
    nrow = [
        (ms0, 0.0, 0.0),
        (na, nb1, 0.0),
        (na, nb1 + ip1_2, nc3),
        (0.0, ip1_2 + ms1, nc3),
        (0.0, 0.0, ms2),
    ]
    qf = ((qz[0], qz[1], qz[2]), (qz[1], qz[3], qz[4]), (qz[2], qz[4], qz[5]))
    g = [0.0] * 5
    cw = [0.0] * 5
    nq = [[0.0, 0.0, 0.0] for _ in range(5)]
    for u in range(5):
        r = nrow[u]
        g[u] = r[0] * gz[0] + r[1] * gz[1] + r[2] * gz[2]
        cw[u] = r[0] * cz[0] + r[1] * cz[1] + r[2] * cz[2]
        for j in range(3):
            nq[u][j] = r[0] * qf[0][j] + r[1] * qf[1][j] + r[2] * qf[2][j]
    g[2] += sw
    hw = [0.0] * 15
    for u in range(5):
        base = u * (u + 1) // 2
        for v in range(u + 1):
            hw[base + v] = nq[u][0] * nrow[v][0] + nq[u][1] * nrow[v][1] + nq[u][2] * nrow[v][2]
    hw[3] += cw[0]
    hw[4] += cw[1]
    hw[5] += 2.0 * cw[2] + sww
    hw[8] += cw[3]
    hw[12] += cw[4]
    # The Hessian of dr in the forms times sum psi_dr z, mapped to the window.
    ga, gb, gc = gz
    d_p0 = 2.0 * ip0_2 * ip0 * (ga - gb)
    d_p1 = 2.0 * ip1_2 * ip1 * (gc - gb)
    x02 = ip0_2 * is0 * ga
    x03 = -ip0_2 * is1 * gb
    x13 = -ip1_2 * is1 * gb
    x14 = ip1_2 * is2 * gc
    d_s0 = 2.0 * ip0 * is0 * is0 * ga
    d_s1 = -2.0 * (ip0 + ip1) * is1 * is1 * gb
    d_s2 = 2.0 * ip1 * is2 * is2 * gc
    r_p0 = (x02, d_p0 + x02 + x03, d_p0 + x02 + x03, x03, 0.0)
    r_p1 = (0.0, x13, d_p1 + x13 + x14, d_p1 + x13 + x14, x14)
    r_s0 = (d_s0, x02 + d_s0, x02 + d_s0, 0.0, 0.0)
    r_s1 = (0.0, x03 + d_s1, x03 + x13 + d_s1, x13 + d_s1, 0.0)
    r_s2 = (0.0, 0.0, x14 + d_s2, x14 + d_s2, d_s2)
    for v in range(5):
        p0, p1, s0, s1, s2 = r_p0[v], r_p1[v], r_s0[v], r_s1[v], r_s2[v]
        rows = (s0, p0 + s0 + s1, p0 + p1 + s0 + s1 + s2, p1 + s1 + s2, s2)
        for u in range(v, 5):
            hw[u * (u + 1) // 2 + v] += rows[u]
    return g, hw


def accel_axis_point(
    dl0: list[float], dl1: list[float], ip: float, i0: float, i1: float
) -> tuple[list[float], list[float]] | None:
    """optimize.rs ``accel_axis_point``: the per-axis acceleration terms ``sum_a -ln(1 -
    r_a^2)`` of one point, gradient and Hessian in the forms ``(P, S_{k-1}, S_k)`` from nine
    running sums over the axes, ``A_x = sum psi' x`` and ``B_xy = sum psi'' x y`` for ``x, y``
    in ``(r, u0, u1)`` (``u0 = D_{k-1} / (lim S_{k-1})``, ``u1 = D_k / (lim S_k)``, ``psi' =
    2 r / q``, ``psi'' = 2 (1 + r^2) / q^2``, ``q = 1 - r^2``); ``None`` if some ``|r| >= 1``."""
    a_r = a_0 = a_1 = 0.0
    b_rr = b_r0 = b_r1 = b_00 = b_01 = b_11 = 0.0
    ok = True
    for l0, l1 in zip(dl0, dl1):
        u0 = l0 * i0
        u1 = l1 * i1
        r = (u1 - u0) * ip
        q = 1.0 - r * r
        if not q > 0.0:
            ok = False
            continue
        iq = 1.0 / q
        d1p = 2.0 * r * iq
        d2p = 2.0 * (1.0 + r * r) * iq * iq
        a_r += d1p * r
        a_0 += d1p * u0
        a_1 += d1p * u1
        e_r, e_0, e_1 = d2p * r, d2p * u0, d2p * u1
        b_rr += e_r * r
        b_r0 += e_r * u0
        b_r1 += e_r * u1
        b_00 += e_0 * u0
        b_01 += e_0 * u1
        b_11 += e_1 * u1
    if not ok:
        return None
    ip2 = ip * ip
    return (
        [-ip * a_r, i0 * ip * a_0, -i1 * ip * a_1],
        [
            ip2 * (b_rr + 2.0 * a_r),
            -i0 * ip2 * (b_r0 + a_0),
            i1 * ip2 * (b_r1 + a_1),
            i0 * i0 * ip * (ip * b_00 - 2.0 * a_0),
            -i0 * i1 * ip2 * b_01,
            i1 * i1 * ip * (ip * b_11 + 2.0 * a_1),
        ],
    )


def _accumulate(hm: list[float], w1: float, g: Any, w2: float, hr: Any) -> None:
    """``hm += w1 g g^T + w2 hr`` on a symmetric 3x3 stored as ``[00, 01, 02, 11, 12, 22]``."""
    hm[0] += w1 * g[0] * g[0] + w2 * hr[0]
    hm[1] += w1 * g[0] * g[1] + w2 * hr[1]
    hm[2] += w1 * g[0] * g[2] + w2 * hr[2]
    hm[3] += w1 * g[1] * g[1] + w2 * hr[3]
    hm[4] += w1 * g[1] * g[2] + w2 * hr[4]
    hm[5] += w1 * g[2] * g[2] + w2 * hr[5]


class LogSum:
    """``sum ln g`` with few logarithms (optimize.rs ``LogSum``): factors in ``[1e-100,
    1e100]`` are multiplied into a running product, which is logged and reset when it leaves
    that range; other factors are logged on their own."""

    def __init__(self) -> None:
        self.prod = 1.0
        self.sum = 0.0

    def push(self, g: float) -> None:
        if 1e-100 <= g <= 1e100:
            self.prod *= g
            if not (1e-100 <= self.prod <= 1e100):
                self.sum += _ln(self.prod)
                self.prod = 1.0
        else:
            self.sum += _ln(g)

    def ln(self) -> float:
        return self.sum + _ln(self.prod)


def window4(g: Any, hm: Any) -> tuple[tuple[float, ...], tuple[tuple[float, ...], ...]]:
    """optimize.rs ``window4``: a form-space gradient ``g`` and Hessian ``hm`` of an
    acceleration point ``k`` mapped to its four intervals ``h_{k-1}..h_{k+2}`` (``P = {k,
    k+1}``, ``S_{k-1} = {k-1, k, k+1}``, ``S_k = {k, k+1, k+2}``): the 0/1 sums."""
    gsum = g[0] + g[1] + g[2]
    # Row sums of the full symmetric [[PP, PS0, PS1], [PS0, S0S0, S0S1], [PS1, S0S1, S1S1]].
    rs = (hm[0] + hm[1] + hm[2], hm[1] + hm[3] + hm[4], hm[2] + hm[4] + hm[5])
    tot = rs[0] + rs[1] + rs[2]
    return (g[1], gsum, gsum, g[2]), (
        (hm[3], rs[1], rs[1], hm[4]),
        (rs[1], tot, tot, rs[2]),
        (rs[1], tot, tot, rs[2]),
        (hm[4], rs[2], rs[2], hm[5]),
    )


class Jet5:
    """A value with its gradient and Hessian (lower triangle, packed ``(u, v)``, ``v <= u``, at
    ``u (u + 1) / 2 + v``) in the five intervals of a span's window (jet.rs ``Jet5``: the same
    operations in the same order)."""

    __slots__ = ("v", "g", "h")

    def __init__(self, v: float, g: list[float] | None = None, h: list[float] | None = None):
        self.v = v
        self.g = g if g is not None else [0.0] * 5
        self.h = h if h is not None else [0.0] * 15

    @staticmethod
    def linear(value: float, positions: tuple[int, ...]) -> Jet5:
        j = Jet5(value)
        for p in positions:
            j.g[p] = 1.0
        return j

    def mul(self, o: Jet5) -> Jet5:
        g = [self.v * o.g[u] + o.v * self.g[u] for u in range(5)]
        h = [0.0] * 15
        idx = 0
        for u in range(5):
            for v in range(u + 1):
                h[idx] = (
                    self.v * o.h[idx] + o.v * self.h[idx] + self.g[u] * o.g[v] + o.g[u] * self.g[v]
                )
                idx += 1
        return Jet5(self.v * o.v, g, h)

    def chain(self, f0: float, f1: float, f2: float) -> Jet5:
        g = [f1 * self.g[u] for u in range(5)]
        h = [0.0] * 15
        idx = 0
        for u in range(5):
            for v in range(u + 1):
                h[idx] = f1 * self.h[idx] + f2 * self.g[u] * self.g[v]
                idx += 1
        return Jet5(f0, g, h)

    def recip(self) -> Jet5:
        r = 1.0 / self.v
        return self.chain(r, -r * r, 2.0 * r * r * r)

    def sqrt(self) -> Jet5:
        s = math.sqrt(self.v)
        d1 = 0.5 / s
        return self.chain(s, d1, -0.5 * d1 / self.v)


def sym3_index(i: int, j: int) -> int:
    """Index of ``(i, j)`` in a packed symmetric 3x3 (``00, 01, 02, 11, 12, 22``)."""
    a, b = (i, j) if i <= j else (j, i)
    return ((0, 1, 2), (1, 3, 4), (2, 4, 5))[a][b]


def bernstein_factors(p: list[float]) -> tuple | None:
    """optimize.rs ``bernstein_factors``: the barrier of ``p(u) = p0 (1-u)^2 + 2 p1 u (1-u) + p2
    u^2 >= 0`` on ``[0, 1]``, ``-ln D - ln E`` with ``D = p0 p2 - t^2``, ``E = p1 - t`` at the
    minimising ``t = (p1 - S) / 3``, ``S = sqrt(p1^2 + 3 p0 p2)`` (as ``-p0 p2 / (p1 + S)``
    where ``p1 > 0``): ``(D, E, (gradient, packed Hessian))`` in ``p``, or ``None`` unless
    ``p0, p2, D, E > 0``. (``p`` is nonnegative on ``[0, 1]`` exactly when ``Q = [[p0, t], [t,
    p2]]`` is positive semidefinite and ``p1 >= t`` for some ``t``.)"""
    p0, p1, p2 = p
    if not (p0 > 0.0 and p2 > 0.0):
        return None
    pp = p0 * p2
    root = math.sqrt(p1 * p1 + 3.0 * pp)
    t = -pp / (p1 + root) if p1 > 0.0 else (p1 - root) / 3.0
    dd = pp - t * t
    e = p1 - t
    if not (dd > 0.0 and e > 0.0):
        return None
    idd, ie = 1.0 / dd, 1.0 / e
    id2, ie2 = idd * idd, ie * ie
    grad = [-p2 * idd, -ie, -p0 * idd]
    gpp = [p2 * p2 * id2, 0.0, t * t * id2, ie2, 0.0, p0 * p0 * id2]
    gtp = [-2.0 * t * p2 * id2, -ie2, -2.0 * t * p0 * id2]
    gtt = 2.0 * idd + 4.0 * t * t * id2 + ie2
    igtt = 1.0 / gtt
    hess = [
        gpp[0] - gtp[0] * gtp[0] * igtt,
        gpp[1] - gtp[0] * gtp[1] * igtt,
        gpp[2] - gtp[0] * gtp[2] * igtt,
        gpp[3] - gtp[1] * gtp[1] * igtt,
        gpp[4] - gtp[1] * gtp[2] * igtt,
        gpp[5] - gtp[2] * gtp[2] * igtt,
    ]
    return dd, e, (grad, hess)


def exact_forms(h: list[float], s: int) -> list[float]:
    """Span ``s``'s eight velocity forms ``z`` (optimize.rs ``Barrier::exact_forms``), in which
    the rescaled Bernstein coefficients of ``p = 1 + sg b`` are linear (:func:`exact_coefficients`):
    ``z0 = h_{s-1} + h_s``, ``z1 = R = sqrt((h_{s-1} + h_s)(h_s + h_{s+1}))``, ``z2 = h_s +
    h_{s+1}``, ``z3 = h_s / S_{s-2}``, ``z4 = h_{s-1} / S_{s-1}``, ``z5 = R / S_{s-1}``, ``z6 =
    h_{s+1} / S_{s-1}``, ``z7 = h_s / S_s``."""
    hl, hs, hr = h[s - 1], h[s], h[s + 1]
    al, ar = hl + hs, hs + hr
    r = math.sqrt(al * ar)
    is0 = 1.0 / (h[s - 2] + hl + hs)
    is1 = 1.0 / (hl + hs + hr)
    is2 = 1.0 / (hs + hr + h[s + 2])
    return [al, r, ar, hs * is0, hl * is1, r * is1, hr * is1, hs * is2]


def exact_jets(h: list[float], s: int) -> list[Jet5]:
    """:func:`exact_forms` with their derivatives in the window ``h_{s-2}..h_{s+2}``."""
    hl, hs, hr = h[s - 1], h[s], h[s + 1]
    al = Jet5.linear(hl + hs, (1, 2))
    ar = Jet5.linear(hs + hr, (2, 3))
    r = al.mul(ar).sqrt()
    is0 = Jet5.linear(h[s - 2] + hl + hs, (0, 1, 2)).recip()
    is1 = Jet5.linear(hl + hs + hr, (1, 2, 3)).recip()
    is2 = Jet5.linear(hs + hr + h[s + 2], (2, 3, 4)).recip()
    jl, js, jr = Jet5.linear(hl, (1,)), Jet5.linear(hs, (2,)), Jet5.linear(hr, (3,))
    return [al, r, ar, js.mul(is0), jl.mul(is1), r.mul(is1), jr.mul(is1), js.mul(is2)]


def exact_coefficients(z: list[float], rows: tuple[float, float, float], sg: float) -> list[float]:
    """The rescaled Bernstein coefficients ``(P0, P1, P2)`` for one axis (``rows = (l_{s-2},
    l_{s-1}, l_s)``, ``l_k = D_k / (V/3)``) and sign ``sg``."""
    l0, l1, l2 = rows
    return [
        z[0] + sg * (l0 * z[3] + l1 * z[4]),
        z[1] + sg * (l1 * z[5]),
        z[2] + sg * (l1 * z[6] + l2 * z[7]),
    ]


class Barrier:
    """The barrier problem over one state's control points (optimize.rs ``Barrier``).

    Variables: the intervals ``h_3..h_N`` not frozen (``free``). Constraint functions ``g >= 0``:
    velocity ``S_k - c_k`` (``c_k = |D_k| / (V/3)``, only where ``D_k != 0``), acceleration
    ``1 - r^2`` per axis (``= (1 - r)(1 + r)``) or ``1 - |r|^2`` (Euclidean) where ``D_{k-1}``
    or ``D_k`` is non-zero, and the floor ``h_i - eta``; with a jerk bound also ``w^2 -
    dr^2`` per axis or ``w^2 - |dr|^2`` (Euclidean) on span ``k = 3..N``, ``w = (J/A) h_k``,
    ``dr = r_k - r_{k-1}``, where ``D_{k-2..k}`` is not all zero; a constraint that reads no
    free interval is left out (a constant). With ``exact_velocity`` and per-axis bounds
    (``exact``, optimize.rs ``exact_in_barrier``) the velocity is bounded exactly instead of by
    the polygon of (5): per span ``s = 3..N``, axis and sign, :func:`bernstein_factors`'
    barrier of the rescaled Bernstein coefficients of ``1 -+ b`` (:func:`exact_forms`, window
    ``h_{s-2..s+2}``); with the Euclidean norm the velocity stays the polygon bound
    (:func:`optimize_intervals` stretches the start until it holds).
    ``terms`` counts ``m`` as Rust does (per axis ``2 d`` for every acceleration and jerk
    point in the barrier). The Hessian's half-bandwidth ``bw`` is 3, or 4 with a jerk bound
    (the jerk on span ``k`` reads ``h_{k-2..k+2}``)."""

    def __init__(self, state: State, limits: Limits, eta: float, frozen: list[bool]) -> None:
        big_n = state.big_n
        x = [row.tolist() for row in state.x]
        d = len(x[0])
        self.big_n = big_n
        self.d = d
        self.eta = eta
        self.axis = limits.norm == "axis"
        self.free = [
            3 <= i <= big_n and not (frozen[i] if i < len(frozen) else False)
            for i in range(big_n + 4)
        ]
        free = self.free

        def touches(lo: int, hi: int) -> bool:
            # A constraint on fixed intervals only is a constant: it stays out of the barrier
            # (it may sit exactly at its bound, where its logarithm would be infinite).
            return any(free[i] for i in range(lo, hi + 1))

        terms = sum(1 for f in free if f)
        self.exact = exact_in_barrier(limits)
        self.vel = [0.0] * (big_n + 1)
        for k in range(1, big_n + 1):
            c = norm_ratio(state.x[k] - state.x[k - 1], limits.vlim, limits.norm)
            if self.exact or not touches(k, k + 2):
                c = 0.0
            self.vel[k] = c
            if c > 0.0:
                terms += 1
        # dl[k][a] = D_k / (A/6) per axis (the Euclidean bound for every axis), k = 1..N.
        alim = [float(v) for v in limits.alim]
        self.dl = [[0.0] * d for _ in range(big_n + 1)]
        for k in range(1, big_n + 1):
            for a in range(d):
                lim = alim[a] if self.axis else alim[0]
                self.dl[k][a] = (x[k][a] - x[k - 1][a]) / lim
        # accel[k], k = 2..N: the acceleration point moves at all (D_{k-1} or D_k non-zero)
        # and reads a free interval.
        per_point = 2 * d if self.axis else 1
        moving = [
            k >= 2 and any(self.dl[k][a] != 0.0 or self.dl[k - 1][a] != 0.0 for a in range(d))
            for k in range(big_n + 1)
        ]
        self.accel = [False] * (big_n + 1)
        for k in range(2, big_n + 1):
            self.accel[k] = moving[k] and touches(k - 1, k + 2)
            if self.accel[k]:
                terms += per_point
        # With a jerk bound: beta = (J/6) / (A/6) per axis (one for the Euclidean bound), so
        # the jerk on span k in the units of r is |r_k - r_{k-1}| <= beta h_k.
        self.beta = None
        self.jerk = [False] * (big_n + 1)
        if limits.jlim is not None:
            self.beta = [float(j / a) for j, a in zip(limits.jlim, limits.alim)]
            for k in range(3, big_n + 1):
                self.jerk[k] = (moving[k] or moving[k - 1]) and touches(k - 2, k + 2)
                if self.jerk[k]:
                    terms += per_point
        # With exact: dv[k][a] = D_k / (V/3); espan[s]: span s's terms are in the barrier (an
        # axis moves on it and its window h_{s-2..s+2} reads a free interval).
        self.dv: list[list[float]] = []
        self.espan = [0] * (big_n + 1)
        if self.exact:
            vlim = [float(v) for v in limits.vlim]
            self.dv = [[0.0] * d for _ in range(big_n + 1)]
            for k in range(1, big_n + 1):
                for a in range(d):
                    self.dv[k][a] = (x[k][a] - x[k - 1][a]) / vlim[a]
            for s in range(3, big_n + 1):
                moving = sum(
                    1 for a in range(d) if any(self.dv[k][a] != 0.0 for k in range(s - 2, s + 1))
                )
                if moving > 0 and touches(s - 2, s + 2):
                    self.espan[s] = 1
                    # Two signs per moving axis, each a barrier of parameter 3.
                    terms += 6 * moving
        self.bw = BAND_JERK if (self.beta is not None or self.exact) else BAND
        self.terms = terms

    def _add_accel_window(
        self, k: int, g: list[float], hm: list[float], grad: list[float], hess: list[float]
    ) -> None:
        """Adds the form-space gradient and Hessian of the acceleration term at ``k`` to the
        window ``h_{k-1}..h_{k+2}`` (:func:`window4`)."""
        gw, hw = window4(g, hm)
        w1 = self.bw + 1
        for w in range(4):
            iw = k - 1 + w
            if not self.free[iw]:
                continue
            grad[iw] += gw[w]
            for v in range(w + 1):
                iv = k - 1 + v
                if self.free[iv]:
                    hess[iw * w1 + (iw - iv)] += hw[w][v]

    def value(self, h: list[float]) -> float:
        """The barrier part ``-sum log g(h)`` of ``phi`` (``inf`` outside the strict interior),
        its logarithms taken by :class:`LogSum` in the order of optimize.rs ``value``. Keeping
        ``tau sum h`` out of the value lets the line search difference it exactly."""
        big_n, free, d = self.big_n, self.free, self.d
        logs = LogSum()
        for i in range(3, big_n + 1):
            if free[i]:
                g = h[i] - self.eta
                if not g > 0.0:
                    return math.inf
                logs.push(g)
        for k in range(1, big_n + 1):
            c = self.vel[k]
            if c != 0.0:
                g = h[k] + h[k + 1] + h[k + 2] - c
                if not g > 0.0:
                    return math.inf
                logs.push(g)
        for k in range(2, big_n + 1):
            if not self.accel[k]:
                continue
            ip = 1.0 / (h[k] + h[k + 1])
            i0 = 1.0 / (h[k - 1] + h[k] + h[k + 1])
            i1 = 1.0 / (h[k] + h[k + 1] + h[k + 2])
            r0, r1 = self.dl[k - 1], self.dl[k]
            if self.axis:
                # -ln(1 - r) - ln(1 + r) = -ln(1 - r^2) per axis; the point's factors (each in
                # (0, 1]) multiplied first, pushed one at a time if that underflows.
                prod = 1.0
                for a in range(d):
                    r = (r1[a] * i1 - r0[a] * i0) * ip
                    q = 1.0 - r * r
                    if not q > 0.0:
                        return math.inf
                    prod *= q
                if prod >= 1e-280:
                    logs.push(prod)
                else:
                    for a in range(d):
                        r = (r1[a] * i1 - r0[a] * i0) * ip
                        logs.push(1.0 - r * r)
            else:
                sum_sq = 0.0
                for a in range(d):
                    r = (r1[a] * i1 - r0[a] * i0) * ip
                    sum_sq += r * r
                q = 1.0 - sum_sq
                if not q > 0.0:
                    return math.inf
                logs.push(q)
        if self.exact and not self._exact_value(h, logs):
            return math.inf
        if self.beta is not None:
            beta = self.beta
            for k in range(3, big_n + 1):
                if not self.jerk[k]:
                    continue
                if self.axis:
                    for a in range(d):
                        w = beta[a] * h[k]
                        dr = self.r(h, k, a) - self.r(h, k - 1, a)
                        q = (w - dr) * (w + dr)
                        if not (q > 0.0 and w > abs(dr)):
                            return math.inf
                        logs.push(q)
                else:
                    w = beta[0] * h[k]
                    sq = 0.0
                    for a in range(d):
                        dr = self.r(h, k, a) - self.r(h, k - 1, a)
                        sq += dr * dr
                    q = w * w - sq
                    if not q > 0.0:
                        return math.inf
                    logs.push(q)
        v = -logs.ln()
        return math.inf if math.isnan(v) else v

    def _exact_value(self, h: list[float], logs: LogSum) -> bool:
        """Pushes the exact velocity terms' factors (optimize.rs ``exact_value``): per span,
        axis and sign, :func:`bernstein_factors`' ``D`` and ``E``; ``False`` outside their
        domain."""
        for s in range(3, self.big_n + 1):
            if not self.espan[s]:
                continue
            z = exact_forms(h, s)
            for a in range(self.d):
                lv = (self.dv[s - 2][a], self.dv[s - 1][a], self.dv[s][a])
                if lv[0] == 0.0 and lv[1] == 0.0 and lv[2] == 0.0:
                    continue
                for sg in (-1.0, 1.0):
                    f = bernstein_factors(exact_coefficients(z, lv, sg))
                    if f is None:
                        return False
                    logs.push(f[0])
                    logs.push(f[1])
        return True

    def _exact_derivs(self, h: list[float], grad: list[float], hess: list[float]) -> bool:
        """Adds the exact velocity terms' gradient and Hessian (optimize.rs ``exact_derivs``):
        per span, the derivatives in the eight forms summed over axes and signs, mapped to the
        window once by the forms' :class:`Jet5`; ``False`` outside their domain."""
        of = (0, 1, 2, 0, 0, 1, 2, 2)
        for s in range(3, self.big_n + 1):
            if not self.espan[s]:
                continue
            z = exact_forms(h, s)
            fa = [0.0] * 8
            fm = [0.0] * 36
            any_axis = False
            for a in range(self.d):
                lv = (self.dv[s - 2][a], self.dv[s - 1][a], self.dv[s][a])
                if lv[0] == 0.0 and lv[1] == 0.0 and lv[2] == 0.0:
                    continue
                any_axis = True
                for sg in (-1.0, 1.0):
                    f = bernstein_factors(exact_coefficients(z, lv, sg))
                    if f is None:
                        return False
                    fg, fh = f[2]
                    q = (1.0, 1.0, 1.0, sg * lv[0], sg * lv[1], sg * lv[1], sg * lv[1], sg * lv[2])
                    idx = 0
                    for u in range(8):
                        fa[u] += fg[of[u]] * q[u]
                        for v in range(u + 1):
                            fm[idx] += fh[sym3_index(of[u], of[v])] * q[u] * q[v]
                            idx += 1
            if not any_axis:
                continue
            jets = exact_jets(h, s)
            g5 = [0.0] * 5
            h5 = [0.0] * 15
            for j, jet in enumerate(jets):
                for u in range(5):
                    g5[u] += fa[j] * jet.g[u]
                for i in range(15):
                    h5[i] += fa[j] * jet.h[i]
            y = [[0.0] * 5 for _ in range(8)]
            for j in range(8):
                for k in range(8):
                    m = fm[j * (j + 1) // 2 + k] if k <= j else fm[k * (k + 1) // 2 + j]
                    for v in range(5):
                        y[j][v] += m * jets[k].g[v]
            idx = 0
            for u in range(5):
                for v in range(u + 1):
                    x = 0.0
                    for j in range(8):
                        x += jets[j].g[u] * y[j][v]
                    h5[idx] += x
                    idx += 1
            self._add_window5(s, g5, h5, grad, hess)
        return True

    def r(self, h: list[float], k: int, a: int) -> float:
        """``r_{k,a}``: acceleration point ``k`` over its bound on axis ``a`` (signed)."""
        ip = 1.0 / (h[k] + h[k + 1])
        i0 = 1.0 / (h[k - 1] + h[k] + h[k + 1])
        i1 = 1.0 / (h[k] + h[k + 1] + h[k + 2])
        return (self.dl[k][a] * i1 - self.dl[k - 1][a] * i0) * ip

    def _add_jerk(self, h: list[float], k: int, grad: list[float], hess: list[float]) -> bool:
        """Adds the barrier of the Euclidean jerk bound on span ``k`` (window
        ``h_{k-2}..h_{k+2}``, optimize.rs ``add_jerk``): ``-ln(w^2 - |dr|^2)``, ``w = beta
        h_k``, ``dr = r_k - r_{k-1}`` (per axis: :func:`jerk_axis_span`); gradient and lower
        triangle of the Hessian (packed ``(u, v)``, ``v <= u``, at ``u (u + 1) / 2 + v``).
        ``False`` if not strictly feasible."""
        d, beta = self.d, self.beta
        ip1 = 1.0 / (h[k] + h[k + 1])
        i01 = 1.0 / (h[k - 1] + h[k] + h[k + 1])
        i11 = 1.0 / (h[k] + h[k + 1] + h[k + 2])
        ip0 = 1.0 / (h[k - 1] + h[k])
        i00 = 1.0 / (h[k - 2] + h[k - 1] + h[k])
        i10 = 1.0 / (h[k - 1] + h[k] + h[k + 1])
        g = [0.0] * 5
        hw = [0.0] * 15
        # sum dr grad dr, sum (grad dr grad dr^T + dr hess dr), sum dr^2.
        eg = [0.0] * 5
        eh = [0.0] * 15
        esum = 0.0
        for a in range(d):
            dl0, dl1, dl2 = self.dl[k - 2][a], self.dl[k - 1][a], self.dl[k][a]
            if dl0 == 0.0 and dl1 == 0.0 and dl2 == 0.0:
                continue
            r1, rg1, rh1 = accel_form(dl1, dl2, ip1, i01, i11)
            r0, rg0, rh0 = accel_form(dl0, dl1, ip0, i00, i10)
            g1, h1 = window4(rg1, rh1)
            g0, h0 = window4(rg0, rh0)
            # dr = r_k - r_{k-1}: r_k on window positions 1..4, r_{k-1} on 0..3.
            dr = r1 - r0
            gd = [0.0] * 5
            for w in range(4):
                gd[w + 1] += g1[w]
                gd[w] -= g0[w]

            def hd(u: int, v: int, h1: Any = h1, h0: Any = h0) -> float:
                x = 0.0
                if u >= 1 and v >= 1:
                    x += h1[u - 1][v - 1]
                if u <= 3 and v <= 3:
                    x -= h0[u][v]
                return x

            esum += dr * dr
            idx = 0
            for u in range(5):
                eg[u] += dr * gd[u]
                for v in range(u + 1):
                    eh[idx] += gd[u] * gd[v] + dr * hd(u, v)
                    idx += 1
        w = beta[0] * h[k]
        q = w * w - esum
        if not q > 0.0:
            return False
        iq = 1.0 / q
        gq = [-2.0 * eg[u] for u in range(5)]
        gq[2] += 2.0 * w * beta[0]
        idx = 0
        for u in range(5):
            g[u] = -gq[u] * iq
            for v in range(u + 1):
                hq = -2.0 * eh[idx]
                if u == 2 and v == 2:
                    hq += 2.0 * beta[0] * beta[0]
                hw[idx] = (gq[u] * gq[v] * iq - hq) * iq
                idx += 1
        self._add_window5(k, g, hw, grad, hess)
        return True

    def _add_window5(
        self, k: int, g: list[float], hw: list[float], grad: list[float], hess: list[float]
    ) -> None:
        """Adds a jerk term's window gradient and packed lower Hessian (window
        ``h_{k-2}..h_{k+2}``) to the free rows and columns."""
        w1 = self.bw + 1
        idx = 0
        for u in range(5):
            iu = k - 2 + u
            fu = self.free[iu]
            if fu:
                grad[iu] += g[u]
            for v in range(u + 1):
                iv = k - 2 + v
                if fu and self.free[iv]:
                    hess[iu * w1 + (iu - iv)] += hw[idx]
                idx += 1

    def derivs(self, h: list[float], tau: float, grad: list[float], hess: list[float]) -> bool:
        """Gradient and band Hessian of ``phi = tau sum h + barrier`` at a strictly feasible
        ``h`` into ``grad``, ``hess`` (zeroed here; rows of fixed intervals left zero), in the
        order of optimize.rs ``derivs``. ``False`` if ``h`` is not strictly feasible."""
        big_n, free, d = self.big_n, self.free, self.d
        w1 = self.bw + 1
        for i in range(len(grad)):
            grad[i] = 0.0
        for i in range(len(hess)):
            hess[i] = 0.0
        for i in range(3, big_n + 1):
            if not free[i]:
                continue
            g = h[i] - self.eta
            if not g > 0.0:
                return False
            ig = 1.0 / g
            grad[i] += tau - ig
            hess[i * w1] += ig * ig
        for k in range(1, big_n + 1):
            c = self.vel[k]
            if c == 0.0:
                continue
            g = h[k] + h[k + 1] + h[k + 2] - c
            if not g > 0.0:
                return False
            ig = 1.0 / g
            g2 = ig * ig
            for a in range(k, k + 3):
                if not free[a]:
                    continue
                grad[a] -= ig
                for b in range(k, a + 1):
                    if free[b]:
                        hess[a * w1 + (a - b)] += g2
        for k in range(2, big_n + 1):
            if not self.accel[k]:
                continue
            ip = 1.0 / (h[k] + h[k + 1])
            i0 = 1.0 / (h[k - 1] + h[k] + h[k + 1])
            i1 = 1.0 / (h[k] + h[k + 1] + h[k + 2])
            r0, r1 = self.dl[k - 1], self.dl[k]
            g = [0.0, 0.0, 0.0]
            hm = [0.0] * 6
            if self.axis:
                acc = accel_axis_point(r0, r1, ip, i0, i1)
                if acc is None:
                    return False
                g, hm = acc
            else:
                # psi = -ln q, q = 1 - sum r_a^2.
                sum_sq = 0.0
                rsum = [0.0, 0.0, 0.0]  # sum r grad r
                rh2 = [0.0] * 6  # sum (grad r grad r^T + r hess r)
                for a in range(d):
                    if r0[a] == 0.0 and r1[a] == 0.0:
                        continue
                    r, rg, rh = accel_form(r0[a], r1[a], ip, i0, i1)
                    sum_sq += r * r
                    for u in range(3):
                        rsum[u] += r * rg[u]
                    _accumulate(rh2, 1.0, rg, r, rh)
                q = 1.0 - sum_sq
                if not q > 0.0:
                    return False
                iq = 1.0 / q
                for u in range(3):
                    g[u] = 2.0 * rsum[u] * iq
                _accumulate(hm, 4.0 * iq * iq, rsum, 0.0, (0.0,) * 6)
                for e in range(6):
                    hm[e] += 2.0 * rh2[e] * iq
            self._add_accel_window(k, g, hm, grad, hess)
        if self.exact and not self._exact_derivs(h, grad, hess):
            return False
        if self.beta is not None:
            for k in range(3, big_n + 1):
                if not self.jerk[k]:
                    continue
                if self.axis:
                    span = jerk_axis_span(
                        self.dl[k - 2], self.dl[k - 1], self.dl[k], self.beta, h, k
                    )
                    if span is None:
                        return False
                    self._add_window5(k, span[0], span[1], grad, hess)
                elif not self._add_jerk(h, k, grad, hess):
                    return False
        return True


def newton_direction(
    hess: list[float], grad: list[float], n: int, last_delta: list[float], bw: int = BAND
) -> list[float] | None:
    """``-H^{-1} g``. An indefinite ``H`` is shifted to ``H + delta diag(|H|)``, ``delta``
    growing fourfold from a quarter of the last shift that worked (``last_delta[0]``, updated),
    at least ``1e-10``; ``None`` beyond ``delta = 1e6`` or for a non-finite direction."""
    delta = 0.0
    while True:
        factor = cholesky_banded(hess, n, bw, 0.0, delta)
        if factor is not None:
            break
        delta = max(0.25 * last_delta[0], 1e-10) if delta == 0.0 else delta * 4.0
        if delta > 1e6:
            return None
    last_delta[0] = delta
    direction = [-g for g in grad]
    solve_banded(factor, n, bw, direction)
    if not all(math.isfinite(v) for v in direction):
        return None
    return direction


@dataclass
class BarrierOutcome:
    """What :func:`optimize_intervals` did."""

    newton_steps: int = 0
    #: Barrier (and derivative) evaluations, line search included.
    evaluations: int = 0
    #: Whether the gap target was reached (rather than ``max_newton`` or a stalled line search).
    converged: bool = False
    #: Whether the intervals were replaced (shorter and exactly feasible).
    improved: bool = False


def _seq_sum(values: Any) -> float:
    """Left-to-right sum (Python's ``sum`` may compensate; Rust's does not)."""
    s = 0.0
    for v in values:
        s += v
    return s


def optimize_intervals(
    state: State,
    limits: Limits,
    eta: float,
    frozen: list[bool],
    gap: float = BARRIER_GAP,
    max_newton: int = MAX_NEWTON,
) -> BarrierOutcome:
    """optimize.rs: minimise the duration over the free intervals jointly (problem (8)) by a
    primal log-barrier method: ``phi(h) = tau sum h - sum log g(h)``.

    Start: the (feasible) intervals times ``1 + START_SLACK`` (frozen ones unchanged), ``tau =
    m / (INITIAL_GAP T0)``. Centring: up to ``MAX_CENTRING`` Newton steps (band Cholesky,
    regularised by :func:`newton_direction`), each with an Armijo backtracking line search
    (halving, at most ``MAX_BACKTRACKS``) that differences the barrier value exactly (``tau
    alpha sum dir + (v - value)``); it stops at a decrement ``-g^T dir < CENTRED`` (at the
    weight that meets the gap target, judged from the duration as the centring starts;
    ``CENTRED_PATH`` before it), a non-descent direction, or a stalled line search (``alpha <
    1e-12``). Then stop if ``m / tau
    <= gap T``, or after a stall (converged if ``m / tau <= STALLED_GAP T``), else ``tau *=
    TAU_GROWTH``; the first Newton step after that is ``TAU_GROWTH`` times the central path's
    tangent in ``1 / tau``, so its line search starts at ``alpha = 1 / TAU_GROWTH``. The
    state's intervals are replaced only by exactly feasible ones (:func:`all_ratios` ``<= 1``,
    every interval ``>= eta``) with a shorter duration."""
    out = BarrierOutcome()
    big_n = state.big_n
    n = big_n + 4
    duration0 = state.duration()
    # With the exact velocity bound and the Euclidean norm the barrier bounds the velocity
    # through the control polygon (conservative), which the state may exceed: stretch the
    # start until it holds. Per axis the barrier has the exact bound itself.
    stretch = 1.0
    if limits.exact_velocity and not exact_in_barrier(limits):
        rv, _ = all_ratios(state.x, state.h, limits.without_exact_velocity())
        if not math.isfinite(rv) or (rv > 1.0 and any(frozen)):
            return out
        stretch = _fmax(rv, 1.0)
    h = [v * stretch * (1.0 + START_SLACK) for v in state.h]
    bar = Barrier(state, limits, eta, frozen)
    if not any(bar.free):
        return out
    for i in range(n):
        if not bar.free[i]:
            h[i] = state.h[i]
    m = float(bar.terms)
    grad = [0.0] * n
    bw = bar.bw
    hess = [0.0] * (n * (bw + 1))
    # The first weight puts the barrier's gap at INITIAL_GAP of the duration.
    tau = m / (duration0 * INITIAL_GAP)
    value = bar.value(h)
    out.evaluations += 1
    if not math.isfinite(value):
        return out
    stalled = False
    last_delta = [0.0]
    first_after_growth = False
    done = False
    # The iterate after each centring, newest last: the fallbacks of the exact check.
    centres: list[list[float]] = []
    while not done:
        # CENTRED at the weight that meets the gap target (judged from the duration as the
        # centring starts), CENTRED_PATH before it.
        centred = CENTRED if m / tau <= gap * _seq_sum(h) else CENTRED_PATH
        # optimize.rs fuses a step's derivative pass into the line search before it where that
        # line search's step is followed by another at this weight (Barrier::line_search, the
        # same numbers): that pass is not counted again.
        fused = False
        for rnd in range(MAX_CENTRING):
            if out.newton_steps >= max_newton:
                done = True
                break
            if not bar.derivs(h, tau, grad, hess):
                done = True
                break
            if not fused:
                out.evaluations += 1
            for i in range(n):
                if not bar.free[i]:
                    hess[i * (bw + 1)] += 1.0
                    grad[i] = 0.0
            direction = newton_direction(hess, grad, n, last_delta, bw)
            if direction is None:
                done = True
                break
            out.newton_steps += 1
            slope = _seq_sum(g * p for g, p in zip(grad, direction))
            if not slope < 0.0:
                break
            dir_sum = _seq_sum(direction[i] for i in range(n) if bar.free[i])
            # After tau grew, the Newton step from the old centre is TAU_GROWTH times the
            # tangent of the central path in 1 / tau: start the line search there.
            alpha = 1.0 / TAU_GROWTH if first_after_growth else 1.0
            first_after_growth = False
            # Barrier::value_with_derivs: not with the exact velocity bound or a Euclidean jerk
            # bound.
            another = (
                not bar.exact
                and (bar.beta is None or bar.axis)
                and -slope >= centred
                and rnd + 1 < MAX_CENTRING
                and out.newton_steps < max_newton
            )
            accepted = False
            for _ in range(MAX_BACKTRACKS):
                trial = [h[i] + alpha * direction[i] for i in range(n)]
                v = bar.value(trial)
                out.evaluations += 1
                if tau * alpha * dir_sum + (v - value) <= ARMIJO * alpha * slope:
                    h, value = trial, v
                    accepted = True
                    break
                alpha *= 0.5
            fused = another and accepted
            if not accepted or alpha < 1e-12:
                # No representable progress (the value is rounded at this weight).
                stalled = True
                break
            if -slope < centred:
                break
        if done:
            break
        duration = _seq_sum(h)
        centres.append(list(h))
        if m / tau <= gap * duration:
            out.converged = True
            break
        if stalled:
            # Rounding ended the path; still converged if the gap is small.
            out.converged = m / tau <= STALLED_GAP * duration
            break
        tau *= TAU_GROWTH
        first_after_growth = True
    if not centres or centres[-1] != h:
        centres.append(list(h))
    # Accept only an exactly feasible, shorter result: the last iterate, or where it fails the
    # exact check the newest centre that passes it (near the bounds the barrier's own rounding
    # can leave a ratio an ulp above 1 by all_ratios').
    for cand in reversed(centres):
        duration = _seq_sum(cand)
        floor_ok = all(cand[i] >= eta for i in range(3, big_n + 1))
        if not (floor_ok and duration < duration0):
            continue
        rv, ra = all_ratios(state.x, cand, limits)
        if rv <= 1.0 and ra <= 1.0:
            state.h = cand
            out.improved = True
            break
    return out


def sweep_to_fixpoint(
    state: State,
    limits: Limits,
    eta: float,
    eps: float,
    remove_knots: bool,
    contour: Contour | None,
    max_sweeps: int,
    bracket: str = "bisection",
) -> tuple[int, int, bool]:
    """Section 3: sweep ``i = 3..N`` (the paper's ``j = i + 1 = 4..N+1``; the last interval is
    shrunk too): relax each interval (13); where it reaches ``eta``, try knot removal (NOTES 8)
    and, if accepted, relax the merged interval again. Stop when a sweep removes nothing and
    shortens the motion by ``<= 1e-9`` relative, or after ``max_sweeps``. ``bracket``: how each
    relaxation searches (:func:`relax_interval`). Returns ``(sweeps, knots removed,
    converged)``.

    Every sweep here runs in full. plan.rs starts a later sweep ``SWEEP_REACH`` intervals
    (``SWEEP_REACH_JERK`` with a jerk or exact velocity bound) left of the lowest interval the
    previous one changed, claiming that the intervals further left find exactly what they found
    before; the full sweep checks that claim (if one of them changed anything, the knots would
    differ from Rust's), and its constraint evaluations there are not counted, so that
    ``state.evals`` counts what Rust counts."""
    duration = state.duration()
    sweeps = removed_total = 0
    converged = False
    reach = SWEEP_REACH_JERK if limits.jlim is not None or limits.exact_velocity else SWEEP_REACH
    start = 3
    for sweep in range(1, max_sweeps + 1):
        removed_now = 0
        lowest_changed = math.inf
        i = 3
        while i <= state.big_n:
            before, evals = state.h[i], state.evals
            outcome = relax_interval(state, i, limits, eta, eps, contour, bracket)
            if state.h[i] != before:
                lowest_changed = min(lowest_changed, i)
            j = i + 1
            removed = (
                outcome == "floor"
                and remove_knots
                and removable(state, j)
                and try_remove(state, j, limits, contour)
            )
            if i < start:
                state.evals = evals  # Rust does not visit interval i in this sweep
            if removed:
                removed_now += 1
                lowest_changed = min(lowest_changed, i)
                continue
            i += 1
        sweeps = sweep
        removed_total += removed_now
        now = state.duration()
        decrease = duration - now
        duration = now
        if removed_now == 0 and decrease <= CONVERGENCE_TOL * now:
            converged = True
            break
        start = max(lowest_changed - reach, 3)
    return sweeps, removed_total, converged


@dataclass
class JointOutcome:
    """What :func:`improve_jointly` did."""

    newton_steps: int = 0
    #: Polishing sweeps run after the barrier method.
    sweeps: int = 0
    #: Knots the polishing sweeps and removal passes removed.
    removed: int = 0
    #: Whether the barrier method met its gap and the polishing sweeps converged (last round).
    converged: bool = True


def exact_in_barrier(limits: Limits) -> bool:
    """optimize.rs ``exact_in_barrier``: the barrier bounds the velocity exactly (with
    ``exact_velocity`` and per-axis bounds)."""
    return bool(limits.exact_velocity) and limits.norm == "axis"


def polygon_start(
    x: list[np.ndarray], origin: list[int], user_limits: Limits, eta: float
) -> tuple[State, Limits] | None:
    """plan.rs ``polygon_start``: the start and the limits of :func:`plan` on the polygon
    velocity bound, as it makes them without ``exact_velocity`` (uniform intervals, the bounds
    shrunk by its own rounding margin), or ``None`` if there are none."""
    poly = user_limits.without_exact_velocity()
    try:
        margin = rounding_margin(initial_intervals(x, poly, eta), eta)
        limits = poly.for_rounding(margin, eta)
        h = initial_intervals(x, limits, eta)
    except ValueError:
        return None
    return State(list(x), h, list(origin)), limits


def decimates(decimate: bool, remove_knots: bool, contour: Contour | None) -> bool:
    """plan.rs ``decimates``: floor decimation runs with the option, knot removal and no
    contour tolerance (it does not check the contour)."""
    return bool(decimate) and remove_knots and contour is None


def improve_jointly(
    state: State,
    limits: Limits,
    eta: float,
    eps: float,
    remove_knots: bool,
    contour: Contour | None,
    max_sweeps: int,
    decimate: bool = True,
) -> JointOutcome:
    """plan.rs ``improve_jointly``, on a feasible state: rounds of

    1. :func:`optimize_intervals` over every interval not within two of a guarded piece (the
       contour error of a guarded piece depends on ``h_{s-2..s+2}``);
    2. sweeps from the result (:func:`sweep_to_fixpoint`, brackets by regula falsi), which push
       the constraints the barrier left strictly inside to equality (``eps``) and may remove
       knots;
    3. with ``remove_knots``, a removal pass over every interval at the floor ``eta``;
    4. with ``decimate``, ``remove_knots`` and no contour: :func:`decimate_floor_runs`, then the
       next round from its stretch; if that round ends no shorter than the state before the
       decimation, that state comes back and the rounds go on from it without decimation;

    repeated while knots go, at most ``MAX_JOINT_ROUNDS`` times (rounds after a decimation do
    not count). Barrier evaluations count as constraint evaluations (``state.evals``)."""
    out = JointOutcome()
    before = None  # (x, h, origin, guarded, converged, removed) before the last decimation
    rounds = decimations = 0
    decimating = decimates(decimate, remove_knots, contour)
    while True:
        n = len(state.h)
        frozen = [False] * n
        for s, guarded in enumerate(state.guarded):
            if guarded:
                for f in range(max(s - 2, 0), min(s + 3, n)):
                    frozen[f] = True
        bo = optimize_intervals(state, limits, eta, frozen)
        state.evals += bo.evaluations
        out.newton_steps += bo.newton_steps
        # The polishing sweeps search their brackets by regula falsi (plan.rs).
        sweeps, polished, converged = sweep_to_fixpoint(
            state, limits, eta, eps, remove_knots, contour, max_sweeps, bracket="illinois"
        )
        out.sweeps += sweeps
        out.removed += polished
        out.converged = bo.converged and converged
        removed = polished
        if remove_knots:
            i = 3
            while i <= state.big_n:
                if (
                    state.h[i] <= eta
                    and removable(state, i + 1)
                    and try_remove(state, i + 1, limits, contour)
                ):
                    removed += 1
                    out.removed += 1
                i += 1
        if before is not None:
            x, h, origin, guarded, was_converged, was_removed = before
            before = None
            if state.duration() >= _seq_sum(h):
                # The decimation did not pay: back to the state before it, and on from there as
                # without decimation (the same state, round count and removals).
                out.removed -= (len(x) - 1) - state.big_n
                state.x, state.h, state.origin, state.guarded = x, h, origin, guarded
                out.converged = was_converged
                removed = was_removed
                decimating = False
        else:
            rounds += 1
        if decimating and decimations < MAX_DECIMATIONS:
            snapshot = (
                list(state.x), list(state.h), list(state.origin), list(state.guarded),
                out.converged, removed,
            )  # fmt: skip
            k = decimate_floor_runs(state, limits, eta)
            if k > 0:
                decimations += 1
                out.removed += k
                before = snapshot
                continue  # solve from the stretch
        if removed == 0 or rounds >= MAX_JOINT_ROUNDS:
            break
    return out


# --------------------------------------------------------------------------------------------
# The planner
# --------------------------------------------------------------------------------------------


@dataclass
class ReferencePlan:
    """What :func:`plan` returns: plain arrays and numbers."""

    knots: np.ndarray
    control_points: np.ndarray
    stats: dict[str, Any]
    removed_points: list[int] = field(default_factory=list)
    merged_points: list[int] = field(default_factory=list)

    @property
    def duration(self) -> float:
        return float(self.knots[-1] - self.knots[0])

    def to_trajectory(self) -> Any:
        """The result as a :class:`knotshift.BSpline` (needs the native module)."""
        from ._bspline import BSpline

        return BSpline(self.knots, self.control_points, 3)


def _polygon_then_exact_sweeps(
    state: State,
    poly: Limits,
    limits: Limits,
    eta: float,
    eps: float,
    remove_knots: bool,
    contour: Contour | None,
    max_sweeps: int,
) -> tuple[int, int, bool]:
    """plan.rs ``polygon_then_exact_sweeps``: sweeps on the polygon bound ``poly``, then on the
    exact ``limits`` from their result; sweeps and removed knots of both, and convergence."""
    first = sweep_to_fixpoint(state, poly, eta, eps, remove_knots, contour, max_sweeps)
    then = sweep_to_fixpoint(state, limits, eta, eps, remove_knots, contour, max_sweeps)
    return first[0] + then[0], first[1] + then[1], first[2] and then[2]


def _interior_point(
    state: State,
    limits: Limits,
    eta: float,
    eps: float,
    remove_knots: bool,
    contour: Contour | None,
    max_sweeps: int,
    decimate: bool = True,
    multistart: bool = False,
) -> tuple[State, int, int, int, bool, int, Any]:
    """plan.rs ``interior_point_on``: the sweeps on a copy, the barrier rounds
    (:func:`improve_jointly`) from the uniform stretch and, where the sweeps' result is shorter
    (or with ``multistart``), from that result too; the shortest wins. Returns the state,
    Newton steps, sweeps, removed knots, convergence and constraint evaluations
    (``state.evals`` after the polishing sweeps' own counting, as Rust's one counter), and
    plan.rs ``FloorSweep``: where the sweeps reached the floor and decimation ran the barrier
    anyway, a copy of the sweeps' result with their (sweeps, removed, converged), else
    ``None``."""
    copy = State(list(state.x), list(state.h), list(state.origin), list(state.guarded))
    swept = sweep_to_fixpoint(copy, limits, eta, eps, remove_knots, contour, max_sweeps)
    # The barrier keeps every knot (h_3..h_N, each >= eta), so it cannot go below
    # (N - 2) eta; where the sweeps (with their removals) are already there, skip it, unless
    # floor decimations can go below.
    floor = float(state.big_n - 2) * eta
    decimating = decimates(decimate, remove_knots, contour)
    at_floor = copy.duration() <= floor
    if at_floor and not decimating:
        return (copy, 0, *swept, state.evals + copy.evals, None)
    floor_sweep = None
    if at_floor:
        floor_copy = State(list(copy.x), list(copy.h), list(copy.origin), list(copy.guarded))
        floor_sweep = (floor_copy, *swept)
    ip = improve_jointly(state, limits, eta, eps, remove_knots, contour, max_sweeps, decimate)
    newton_steps = ip.newton_steps
    sweeps, removed_total, converged = ip.sweeps, ip.removed, ip.converged
    evals = state.evals + copy.evals  # one counter in Rust
    ip_wins = state.duration() <= copy.duration()
    if multistart or not ip_wins:
        # The problem is not convex, and the sweeps' removals can pay: the barrier from the
        # sweeps' result too; keep the best.
        again = State(list(copy.x), list(copy.h), list(copy.origin), list(copy.guarded))
        ip2 = improve_jointly(again, limits, eta, eps, remove_knots, contour, max_sweeps, decimate)
        newton_steps += ip2.newton_steps
        evals += again.evals
        best = state.duration() if ip_wins else copy.duration()
        if not ip_wins:
            sweeps, removed_total, converged = swept
            state = copy
        if again.duration() < best:
            state = again
            sweeps, removed_total, converged = swept
            sweeps += ip2.sweeps
            removed_total += ip2.removed
            converged = converged and ip2.converged
    return state, newton_steps, sweeps, removed_total, converged, evals, floor_sweep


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
    arm: Any = None,
    method: str = "interior-point",
    jmax: Any = None,
    exact_velocity: bool = False,
    decimate: bool = True,
    multistart: bool = False,
) -> ReferencePlan:
    """The same algorithm and signature as :func:`knotshift.plan`, in NumPy.

    ``arm`` (a :class:`knotshift.TwoLinkArm` or a pair ``(l1, l2)``): ``points`` are joint
    angles and the contour tolerance is measured between the working point of the curve and the
    polyline through the working points of the programmed points (:class:`Contour`).

    1. Merge repeated points, triple the ends (NOTES 1).
    2. Uniform knots stretched until feasible (NOTES 2).
    3. ``method="sweep"``: sweeps to a fixpoint (:func:`sweep_to_fixpoint`).
       ``method="interior-point"`` (the default): the sweeps run on a copy; unless they reach
       ``(N - 2) eta`` (the barrier cannot go below), the state itself goes through
       :func:`improve_jointly` (barrier from the uniform stretch, polishing sweeps, removal
       passes); the sweeps' result is kept where it is shorter (the problem is not convex), so
       the motion is never longer than with ``method="sweep"``.

    ``jmax`` (a scalar, or one per axis with ``norm="axis"``): the jerk bound ``6 |x^(3)_k| <=
    J`` on every span ``k = 3..N`` (exact: the jerk of a cubic is constant on a span), in every
    check beside velocity and acceleration. ``exact_velocity``: the velocity is bounded by its
    exact maximum on each span (:func:`exact_velocity_in`) instead of the control polygon of
    (5); the barrier keeps the polygon bound (:func:`optimize_intervals`). ``decimate``: with
    the interior-point method, knot removal and no tolerance, :func:`improve_jointly` halves
    long runs of floor intervals (:func:`decimate_floor_runs`) where that pays.
    ``multistart``: with the interior-point method, the barrier rounds also run from the
    sweeps' result (not only where it is shorter); the shortest wins (:func:`_interior_point`).

    An unknown ``method`` raises :class:`knotshift.ParameterError` (Rust's message), so does an
    ``exact_velocity`` without a truth value; a bad ``jmax`` raises the
    :class:`knotshift.ShapeError` or :class:`knotshift.BoundError` of :func:`knotshift.plan`.
    """
    started = time.perf_counter()
    if not isinstance(method, str) or method not in METHODS:
        raise _method_error(method)
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[0] < 2 or not np.all(np.isfinite(pts)):
        raise ValueError("points must be a finite (M, d) array with M >= 2")
    if not (eta > 0 and 0 < eps < 1 and max_sweeps >= 1):
        raise ValueError("eta > 0, 0 < eps < 1, max_sweeps >= 1")
    try:
        exact = bool(exact_velocity)
    except (TypeError, ValueError):
        from ._core import ParameterError

        raise ParameterError(
            f"exact_velocity = {exact_velocity!r}: must be True or False"
        ) from None
    limits = Limits.make(vmax, amax, norm, pts.shape[1], jmax, exact)
    kept, index, merged = dedupe_points(pts)
    x, origin = tripled_control_points(kept)
    # The result's absolute knots round each interval by up to 2 eps T / eta relative: plan
    # against bounds shrunk by 16 eps T0 / eta so that they hold on the returned knots.
    margin = rounding_margin(initial_intervals(x, limits, eta), eta)
    user_limits = limits
    limits = limits.for_rounding(margin, eta)
    state = State(x, initial_intervals(x, limits, eta), origin)
    lengths = None
    if arm is not None:
        lengths = (float(arm.l1), float(arm.l2)) if hasattr(arm, "l1") else tuple(map(float, arm))
        if pts.shape[1] != 2:
            raise ValueError("planning for a two-joint arm needs points of shape (M, 2)")
    if tolerance is None:
        contour = None
    elif lengths is None:
        contour = Contour(float(tolerance), kept, limits.speed_bound())
    else:
        cart = np.array([forward_kinematics(lengths, p) for p in kept])
        contour = Contour(float(tolerance), cart, arm_speed_bound(lengths, limits), lengths)
    initial = float(state.knots(eta)[-1])
    newton_steps = 0
    # The polygon bound's own start, for a plan with the exact one (before the control points
    # change by removals).
    poly_start = (
        polygon_start(state.x, state.origin, user_limits, eta) if limits.exact_velocity else None
    )
    args = (eta, eps, remove_knots, contour, max_sweeps)
    if method == "sweep":
        sweeps, removed_total, converged = sweep_to_fixpoint(
            state, limits, eta, eps, remove_knots, contour, max_sweeps
        )
        evals = state.evals
        if poly_start is not None:
            # With the exact velocity bound, also the sweeps on the polygon bound as plan runs
            # them without it, then sweeps on the exact bound from their result; the shorter
            # wins (plan.rs).
            pst, poly = poly_start
            swept = _polygon_then_exact_sweeps(pst, poly, limits, *args)
            evals += pst.evals
            if pst.duration() < state.duration():
                state = pst
                sweeps, removed_total, converged = swept
    else:
        state, newton_steps, sweeps, removed_total, converged, evals, _ = _interior_point(
            state, limits, *args, decimate=bool(decimate), multistart=bool(multistart)
        )
        if poly_start is not None:
            # With the exact velocity bound, also the whole method on the polygon bound as
            # plan runs it without exact_velocity (its own start and rounding margin), then the
            # exact polishing sweeps; and the sweep method's polygon candidate (polygon sweeps,
            # then exact ones). The shortest wins (plan.rs interior_point).
            start, poly = poly_start
            sw = State(list(start.x), list(start.h), list(start.origin), list(start.guarded))
            ms = (
                State(list(start.x), list(start.h), list(start.origin), list(start.guarded))
                if multistart
                else None
            )
            # Without multistart (plan.rs interior_point: the polishing sweeps below need not
            # shorten a shorter start).
            pst, pn, ps, pr, pc, pe, floor_sweep = _interior_point(
                start, poly, *args, decimate=bool(decimate)
            )
            before = pst.evals
            polish = sweep_to_fixpoint(
                pst, limits, eta, eps, remove_knots, contour, max_sweeps, bracket="illinois"
            )
            newton_steps += pn
            evals += pe + pst.evals - before
            swept = _polygon_then_exact_sweeps(sw, poly, limits, *args)
            evals += sw.evals
            if ms is not None:
                # With multistart, also the polygon candidate as plan runs it with multistart,
                # polished the same way (plan.rs interior_point).
                ms, mn, mss, mr, mc, me, _ = _interior_point(
                    ms, poly, *args, decimate=bool(decimate), multistart=True
                )
                before = ms.evals
                mpolish = sweep_to_fixpoint(
                    ms, limits, eta, eps, remove_knots, contour, max_sweeps, bracket="illinois"
                )
                newton_steps += mn
                evals += me + ms.evals - before
            if pst.duration() < state.duration():
                state = pst
                sweeps, removed_total, converged = ps + polish[0], pr + polish[1], pc and polish[2]
            if floor_sweep is not None:
                # The polygon candidate as without decimation (plan.rs FloorSweep), polished.
                fst, fs, fr, fc = floor_sweep
                fpolish = sweep_to_fixpoint(
                    fst, limits, eta, eps, remove_knots, contour, max_sweeps, bracket="illinois"
                )
                evals += fst.evals
                if fst.duration() < state.duration():
                    state = fst
                    sweeps, removed_total = fs + fpolish[0], fr + fpolish[1]
                    converged = fc and fpolish[2]
            if sw.duration() < state.duration():
                state = sw
                sweeps, removed_total, converged = swept
            if ms is not None and ms.duration() < state.duration():
                state = ms
                sweeps, removed_total = mss + mpolish[0], mr + mpolish[1]
                converged = mc and mpolish[2]
    kept_rows = set(state.origin)
    removed = [index[r] for r in range(len(index)) if r not in kept_rows]
    knots = state.knots(eta)
    stats = {
        "initial_duration": initial,
        # As the returned knots state it (knot_after).
        "duration": float(knots[-1]),
        "sweeps": sweeps,
        "knots_removed": removed_total,
        "constraint_evaluations": evals,
        "converged": converged,
        "wall_time": time.perf_counter() - started,
        "newton_steps": newton_steps,
    }
    return ReferencePlan(knots, np.array(state.x), stats, removed, merged)


def plan_quadratic(points: Any, vmax: Any, *, norm: str = "axis") -> tuple[np.ndarray, np.ndarray]:
    """(12) for the velocity-only quadratic spline; returns ``(knots, control_points)``.

    ``t_{j+2} = max(t_{j+1}, t_j + c_j)``, ``c_j = 2 |x_j - x_{j-1}| / V``, and the clamped
    end the larger of the last two constraints (see :func:`knotshift.plan_quadratic`).
    """
    pts = np.asarray(points, dtype=np.float64)
    x, _, _ = dedupe_points(pts)
    if x.shape[0] == 2:
        x = np.array([x[0], 0.5 * (x[0] + x[1]), x[1]])
    v = np.atleast_1d(np.asarray(vmax, dtype=np.float64))
    lim = np.broadcast_to(v, (x.shape[1],)) if norm == "axis" else v
    big_n = x.shape[0] - 1

    def c(j: int) -> float:
        return 2.0 * norm_ratio(x[j] - x[j - 1], lim, norm)

    t = [0.0] * (big_n + 4)
    for j in range(1, big_n - 1):
        t[j + 2] = max(t[j + 1], t[j] + c(j))
    end = max(t[big_n - 1] + c(big_n - 1), t[big_n] + c(big_n))
    for k in range(big_n + 1, big_n + 4):
        t[k] = end
    return np.array(t), x


__all__ = [
    "METHODS",
    "Barrier",
    "Contour",
    "Limits",
    "ReferencePlan",
    "all_ratios",
    "de_boor",
    "derivative_control_points",
    "evaluate",
    "exact_velocity_in",
    "first_derivative_point",
    "forward_kinematics",
    "greville",
    "improve_jointly",
    "initial_intervals",
    "jerk_ratio_in",
    "optimize_intervals",
    "plan",
    "plan_quadratic",
    "ratios_between",
    "relax_interval",
    "second_derivative_point",
    "sweep_to_fixpoint",
    "third_derivative_point",
    "touched_ratio",
    "try_remove",
]
