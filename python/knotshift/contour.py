r"""Programmed contours of line segments and circular arcs, their sampling into programmed
points, and the contour error of an executed motion.

The paper's contour :math:`y` is "composed of lines and arc segments" (section 2); the
programmed points are samples :math:`x_j = y(s_j)`, "equidistributed or chosen in an adaptive way,
for example according to curvature". Their number follows from a requested tolerance through
bound (4): the cubic B-spline with the samples as control points is within :math:`C \|\ddot y\|
h^2` of the contour, with :math:`C = 1/6` for uniform samples (the spline of the samples of a
parabola is the parabola shifted by :math:`h^2 \ddot y / 6`), so an arc of radius :math:`r`
(:math:`\|\ddot y\| = 1/r` in arc length) gets a spacing :math:`h \le \sqrt{6 r\,
\mathrm{tol}}`, which also keeps every chord within :math:`h^2 / (8 r) \le \mathrm{tol}` of the
arc.

The contour error of a motion (:func:`deviation`) is the Hausdorff distance between the path the
working point executes and the programmed contour, computed by branch and bound with certified
upper bounds, to an absolute accuracy ``atol`` (1e-9 of the contour's size by default: nanometres
on a metre-sized contour).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Union

import numpy as np

from ._core import ParameterError, ShapeError
from ._inputs import as_count, as_flag, as_float_array, as_real

if TYPE_CHECKING:  # pragma: no cover
    from ._trajectory import Trajectory
    from .kinematics import TwoLinkArm

TAU = 2.0 * math.pi
#: Relative radius mismatch of an arc's end point accepted (and corrected) by default.
ARC_TOLERANCE = 1e-9


def _point(value: Any, name: str) -> tuple[float, float]:
    arr = as_float_array(value, name)
    if arr.shape != (2,):
        raise ShapeError(f"{name}: must be a point (x, y), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ShapeError(f"{name} = ({arr[0]!r}, {arr[1]!r}): must be finite")
    return float(arr[0]), float(arr[1])


@dataclass(frozen=True)
class Line:
    """A straight segment from ``start`` to ``end``.

    Attributes
    ----------
    start, end : (float, float)
    source : int or None
        Where it came from (a G-code line number), for messages.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    source: int | None = None

    @property
    def length(self) -> float:
        """Arc length."""
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def curvature(self) -> float:
        """Zero."""
        return 0.0

    def point(self, u: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``u`` in ``[0, length]`` from the start, shape (n, 2)."""
        a, b = np.array(self.start), np.array(self.end)
        lam = np.asarray(u, dtype=np.float64) / self.length
        return a + lam[:, None] * (b - a)


@dataclass(frozen=True)
class Arc:
    r"""A circular arc about ``center`` from ``start`` to ``end``.

    Attributes
    ----------
    start, end, center : (float, float)
        ``start`` and ``end`` are equidistant from ``center`` (the constructors make them so).
    sweep : float
        Signed angle in radians, positive counter-clockwise (G3), negative clockwise (G2),
        :math:`0 < |\mathrm{sweep}| \le 2\pi` (a full circle when ``start == end``).
    source : int or None
        Where it came from (a G-code line number), for messages.
    """

    start: tuple[float, float]
    end: tuple[float, float]
    center: tuple[float, float]
    sweep: float
    source: int | None = None

    @property
    def radius(self) -> float:
        """Distance of ``start`` from ``center``."""
        return math.hypot(self.start[0] - self.center[0], self.start[1] - self.center[1])

    @property
    def start_angle(self) -> float:
        """Polar angle of ``start`` about ``center``."""
        return math.atan2(self.start[1] - self.center[1], self.start[0] - self.center[0])

    @property
    def length(self) -> float:
        r""":math:`r\,|\mathrm{sweep}|`."""
        return self.radius * abs(self.sweep)

    @property
    def curvature(self) -> float:
        """``1 / radius``."""
        return 1.0 / self.radius

    def point(self, u: np.ndarray) -> np.ndarray:
        """Points at arc lengths ``u`` in ``[0, length]`` from the start, shape (n, 2)."""
        lam = np.asarray(u, dtype=np.float64) / self.length
        ang = self.start_angle + self.sweep * lam
        out = np.c_[
            self.center[0] + self.radius * np.cos(ang), self.center[1] + self.radius * np.sin(ang)
        ]
        out[lam >= 1.0] = self.end
        return out

    @staticmethod
    def through(
        start: Any,
        end: Any,
        center: Any,
        clockwise: bool,
        *,
        tolerance: float | None = None,
        source: int | None = None,
    ) -> Arc:
        """The arc from ``start`` to ``end`` about ``center`` (G2/G3 with I, J).

        ``end == start`` gives a full circle. If ``end`` is not at the radius of ``start``,
        the mismatch must be within ``tolerance`` (default ``1e-9`` of the radius); the
        center is then moved onto the perpendicular bisector of the chord, so that both
        points lie on the circle.

        Raises
        ------
        ParameterError
            For a zero radius or a radius mismatch beyond the tolerance.
        """
        s, e, c = _point(start, "start"), _point(end, "end"), _point(center, "center")
        r0 = math.hypot(s[0] - c[0], s[1] - c[1])
        where = f" (line {source})" if source is not None else ""
        if not r0 > 0:
            raise ParameterError(
                f"center = {c!r}: coincides with the start point {s!r}{where}; an arc needs a "
                "positive radius"
            )
        sign = -1.0 if clockwise else 1.0
        if s == e:
            return Arc(s, e, c, sign * TAU, source)
        r1 = math.hypot(e[0] - c[0], e[1] - c[1])
        tol = ARC_TOLERANCE * r0 if tolerance is None else tolerance
        if abs(r1 - r0) > tol:
            raise ParameterError(
                f"end = {e!r}: is {r1!r} from the center {c!r} but the start {s!r} is {r0!r}"
                f"{where}; the radii differ by {abs(r1 - r0)!r}, more than the arc tolerance "
                f"{tol!r}"
            )
        # Move the center onto the chord's perpendicular bisector.
        mx, my = 0.5 * (s[0] + e[0]), 0.5 * (s[1] + e[1])
        dx, dy = e[0] - s[0], e[1] - s[1]
        d = math.hypot(dx, dy)
        nx, ny = -dy / d, dx / d
        k = (c[0] - mx) * nx + (c[1] - my) * ny
        c = (mx + k * nx, my + k * ny)
        a0 = math.atan2(s[1] - c[1], s[0] - c[0])
        a1 = math.atan2(e[1] - c[1], e[0] - c[0])
        sweep = (sign * (a1 - a0)) % TAU
        if sweep == 0.0:
            sweep = TAU
        return Arc(s, e, c, sign * sweep, source)

    @staticmethod
    def with_radius(
        start: Any,
        end: Any,
        radius: float,
        clockwise: bool,
        *,
        tolerance: float | None = None,
        source: int | None = None,
    ) -> Arc:
        """The arc from ``start`` to ``end`` of radius ``|radius|`` (G2/G3 with R).

        ``radius > 0`` is the arc of at most half a turn, ``radius < 0`` the longer one. A chord
        longer than the diameter by at most ``tolerance`` (default ``1e-9`` of the radius) is
        accepted as a half circle.

        Raises
        ------
        ParameterError
            For a zero radius, ``start == end`` (a full circle needs a center) or a chord longer
            than the diameter.
        """
        s, e = _point(start, "start"), _point(end, "end")
        r = as_real(radius, "radius")
        where = f" (line {source})" if source is not None else ""
        if not (math.isfinite(r) and r != 0.0):
            raise ParameterError(f"R = {r!r}{where}: an arc radius must be finite and nonzero")
        if s == e:
            raise ParameterError(
                f"R = {r!r}{where}: the end point equals the start point {s!r}; a full circle "
                "cannot be given by its radius (use I, J)"
            )
        dx, dy = e[0] - s[0], e[1] - s[1]
        d = math.hypot(dx, dy)
        tol = ARC_TOLERANCE * abs(r) if tolerance is None else tolerance
        if d > 2.0 * abs(r) + tol:
            raise ParameterError(
                f"R = {r!r}{where}: the chord from {s!r} to {e!r} is {d!r} long, longer than "
                f"the diameter {2 * abs(r)!r}"
            )
        h = math.sqrt(max(r * r - 0.25 * d * d, 0.0))
        # Left normal of the chord; the short arc's center is to the left for G3.
        nx, ny = -dy / d, dx / d
        side = (1.0 if not clockwise else -1.0) * (1.0 if r > 0 else -1.0)
        c = (0.5 * (s[0] + e[0]) + side * h * nx, 0.5 * (s[1] + e[1]) + side * h * ny)
        return Arc.through(s, e, c, clockwise, tolerance=math.inf, source=source)


Element = Union[Line, Arc]


class Contour:
    r"""A contour of line segments and circular arcs, joined end to start.

    Build one from a start point with :meth:`line_to` and :meth:`arc_to` (each returns a new
    contour), or with :meth:`polyline`, :meth:`polygon` and :meth:`circle`. Positions are
    parametrised by arc length :math:`s \in [0, L]`.

    Parameters
    ----------
    start : array_like, shape (2,)
        The first point.
    elements : sequence of Line or Arc, optional
        The elements, each starting where the previous ends.

    Examples
    --------
    >>> import knotshift
    >>> c = knotshift.Contour((0, 0)).line_to((1, 0)).arc_to((1, 1), center=(1, 0.5))
    >>> round(c.length, 6)
    2.570796
    >>> c.sample(tolerance=1e-3).shape
    (49, 2)
    """

    __slots__ = ("_start", "_elements", "_arrays", "_grid")

    def __init__(self, start: Any, elements: Sequence[Element] = ()) -> None:
        self._start = _point(start, "start")
        pos = self._start
        for k, el in enumerate(elements):
            if not isinstance(el, (Line, Arc)):
                raise ParameterError(f"elements[{k}] = {el!r}: must be a Line or an Arc")
            if el.start != pos:
                raise ParameterError(
                    f"elements[{k}].start = {el.start!r}: must equal the end {pos!r} of the "
                    "element before (the contour must be connected)"
                )
            if not el.length > 0:
                raise ParameterError(f"elements[{k}] = {el!r}: has zero length")
            pos = el.end
        self._elements: tuple[Element, ...] = tuple(elements)
        self._arrays: dict[str, np.ndarray] | None = None
        self._grid: tuple[float, np.ndarray, _Grid] | None = None

    # ----------------------------------------------------------------------------------------
    # Construction

    def line_to(self, end: Any, *, source: int | None = None) -> Contour:
        """This contour followed by a straight segment to ``end`` (a zero-length one is
        skipped)."""
        e = _point(end, "end")
        if e == self.end:
            return self
        return Contour(self._start, (*self._elements, Line(self.end, e, source)))

    def arc_to(
        self,
        end: Any,
        *,
        center: Any = None,
        radius: float | None = None,
        clockwise: bool = False,
        tolerance: float | None = None,
        source: int | None = None,
    ) -> Contour:
        """This contour followed by a circular arc to ``end``.

        Parameters
        ----------
        end : array_like, shape (2,)
        center : array_like, shape (2,), optional
            The center (``end`` equal to the current end: a full circle).
        radius : float, optional
            Instead of ``center``: positive for the arc of at most half a turn, negative for
            the longer one.
        clockwise : bool, default False
            Direction (G2 is clockwise, G3 counter-clockwise).
        tolerance : float, optional
            Accepted radius mismatch of ``end`` (see :meth:`Arc.through`).
        source : int, optional
            A source line number kept for messages.
        """
        cw = as_flag(clockwise, "clockwise")
        if (center is None) == (radius is None):
            raise ParameterError("arc_to: give exactly one of center and radius")
        if center is not None:
            arc = Arc.through(self.end, end, center, cw, tolerance=tolerance, source=source)
        else:
            arc = Arc.with_radius(self.end, end, radius, cw, tolerance=tolerance, source=source)
        return Contour(self._start, (*self._elements, arc))

    @classmethod
    def polyline(cls, points: Any, closed: bool = False) -> Contour:
        """Straight segments through ``points`` (shape (M, 2)); repeated points are skipped.

        ``closed=True`` adds the segment back to the first point.
        """
        pts = as_float_array(points, "points")
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 1:
            raise ShapeError(f"points: must have shape (M, 2), got shape {pts.shape}")
        if not np.all(np.isfinite(pts)):
            bad = tuple(int(i) for i in np.argwhere(~np.isfinite(pts))[0])
            raise ShapeError(f"points[{bad[0]}, {bad[1]}] = {pts[bad]!r}: must be finite")
        # One pass (as repeated line_to, which would copy and check the elements each time:
        # quadratic, 8 s of a 3,000-point polyline).
        start = _point(pts[0], "start")
        ends = [*(_point(p, "end") for p in pts[1:])]
        if as_flag(closed, "closed"):
            ends.append(start)
        elements: list[Element] = []
        pos = start
        for e in ends:
            if e != pos:
                elements.append(Line(pos, e))
                pos = e
        return cls(start, elements)

    @classmethod
    def polygon(cls, corners: Any) -> Contour:
        """The closed polygon through ``corners``, starting and ending at the first."""
        return cls.polyline(corners, closed=True)

    @classmethod
    def circle(cls, center: Any, radius: float, start_angle: float = 0.0, clockwise: bool = False):
        """A full circle, starting at polar angle ``start_angle`` (radians) about ``center``."""
        c = _point(center, "center")
        r = as_real(radius, "radius")
        a = as_real(start_angle, "start_angle")
        s = (c[0] + r * math.cos(a), c[1] + r * math.sin(a))
        return cls(s).arc_to(s, center=c, clockwise=clockwise)

    # ----------------------------------------------------------------------------------------
    # Geometry

    @property
    def elements(self) -> tuple[Element, ...]:
        """The lines and arcs, in order."""
        return self._elements

    @property
    def start(self) -> tuple[float, float]:
        """The first point."""
        return self._start

    @property
    def end(self) -> tuple[float, float]:
        """The last point."""
        return self._elements[-1].end if self._elements else self._start

    @property
    def is_closed(self) -> bool:
        """Whether the contour ends where it starts."""
        return bool(self._elements) and self.end == self._start

    @property
    def lengths(self) -> np.ndarray:
        """Arc length of each element."""
        return self._arr()["length"].copy()

    @property
    def length(self) -> float:
        """Total arc length :math:`L`."""
        return float(self._arr()["s0"][-1]) if self._elements else 0.0

    @property
    def breaks(self) -> np.ndarray:
        """Arc lengths of the element junctions, ``0`` and :math:`L` included, shape (E + 1,)."""
        return self._arr()["s0"].copy()

    @property
    def size(self) -> float:
        """Diagonal of the bounding box of the element end points and arc extremes (a length
        scale for tolerances)."""
        pts = self.sample(max(16, 8 * len(self._elements) + 1)) if self._elements else None
        if pts is None:
            return 0.0
        return float(np.hypot(*(pts.max(axis=0) - pts.min(axis=0))))

    def _arr(self) -> dict[str, np.ndarray]:
        if self._arrays is None:
            els = self._elements
            e = len(els)
            arr = {
                "is_arc": np.array([isinstance(x, Arc) for x in els], dtype=bool),
                "a": np.array([x.start for x in els], dtype=np.float64).reshape(e, 2),
                "b": np.array([x.end for x in els], dtype=np.float64).reshape(e, 2),
                "c": np.array(
                    [x.center if isinstance(x, Arc) else (0.0, 0.0) for x in els], np.float64
                ).reshape(e, 2),
                "r": np.array([x.radius if isinstance(x, Arc) else 0.0 for x in els]),
                "theta0": np.array([x.start_angle if isinstance(x, Arc) else 0.0 for x in els]),
                "sweep": np.array([x.sweep if isinstance(x, Arc) else 0.0 for x in els]),
                "length": np.array([x.length for x in els], dtype=np.float64),
                "kappa": np.array([x.curvature for x in els], dtype=np.float64),
            }
            arr["s0"] = np.concatenate([[0.0], np.cumsum(arr["length"])])
            self._arrays = arr
        return self._arrays

    def _need_elements(self) -> None:
        if not self._elements:
            raise ParameterError("contour: has no elements (a single point); add lines or arcs")

    def point(self, s: Any) -> np.ndarray:
        """Positions at arc lengths ``s`` (clipped to ``[0, L]``).

        Parameters
        ----------
        s : float or array_like

        Returns
        -------
        numpy.ndarray
            Shape ``np.shape(s) + (2,)``.
        """
        self._need_elements()
        sv = as_float_array(s, "s")
        flat = np.clip(sv.reshape(-1), 0.0, self.length)
        arr = self._arr()
        k = np.clip(np.searchsorted(arr["s0"], flat, side="right") - 1, 0, len(self._elements) - 1)
        u = np.minimum(flat - arr["s0"][k], arr["length"][k])
        out = np.empty((flat.size, 2))
        # Lines all at once, with Line.point's arithmetic (a per-element mask was quadratic:
        # 26 s of a 10,000-segment polyline's contour error); arcs one element at a time.
        on_arc = arr["is_arc"][k]
        line = ~on_arc
        if line.any():
            kl = k[line]
            a, b = arr["a"][kl], arr["b"][kl]
            out[line] = a + (u[line] / arr["length"][kl])[:, None] * (b - a)
        if on_arc.any():
            ka = k[on_arc]
            idx = np.flatnonzero(on_arc)
            for e in np.unique(ka):
                m = idx[ka == e]
                out[m] = self._elements[e].point(u[m])
        return out.reshape(sv.shape + (2,))

    def curvature(self, s: Any) -> np.ndarray:
        """Curvature at arc lengths ``s`` (0 on lines, ``1/r`` on arcs; the element starting at
        ``s`` at a junction)."""
        self._need_elements()
        sv = as_float_array(s, "s")
        arr = self._arr()
        k = np.clip(np.searchsorted(arr["s0"], sv, side="right") - 1, 0, len(self._elements) - 1)
        return arr["kappa"][k]

    def closest(
        self, xy: Any, *, cell: float | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Nearest contour points of the points ``xy``, exactly (closed-form per element).

        With many elements, the candidates of each point are the elements with a sample in
        the 3 x 3 cells of a grid around it (exact whenever the nearest distance is below the
        cell size less half the sample spacing; the other points are checked against every
        element).

        Parameters
        ----------
        xy : array_like, shape (n, 2)
        cell : float, optional
            Grid cell size for contours of many elements; default 1/256 of the size.

        Returns
        -------
        distance, s, element : numpy.ndarray, shape (n,)
            The distance, the arc length of the nearest contour point and its element index.
        """
        self._need_elements()
        q = np.ascontiguousarray(as_float_array(xy, "xy").reshape(-1, 2))
        arr = self._arr()
        e = len(self._elements)
        if e <= MATRIX_ELEMENTS or q.shape[0] <= MATRIX_ELEMENTS:
            return _closest_all(q, arr)
        if cell is None:
            cell = self.size / 256.0
        cell = max(float(cell), 1e-12 * max(self.size, 1e-300))
        step = 0.25 * cell
        if self._grid is None or self._grid[0] != cell:
            counts = np.maximum(np.ceil(arr["length"] / step).astype(np.int64), 1)
            k_samples = np.repeat(np.arange(e), counts + 1)
            u = np.concatenate([np.arange(c + 1) / c for c in counts])
            samples = self.point(arr["s0"][k_samples] + u * arr["length"][k_samples])
            # One sample per element and cell is enough for the candidates (elements that
            # overlap, as a path back and forth over one line, would otherwise multiply them).
            # The grid keeps the full samples' origin, so that a kept sample lies in the cell of
            # the ones it stands for.
            origin = samples.min(axis=0)
            ij = np.floor((samples - origin) / cell).astype(np.int64)
            cell_key = ij[:, 0] * (int(ij[:, 1].max()) + 1) + ij[:, 1]
            _, keep = np.unique(cell_key * e + k_samples, return_index=True)
            keep.sort()
            samples, k_samples = samples[keep], k_samples[keep]
            self._grid = (cell, k_samples, _Grid(samples, cell, origin))
        _, k_samples, grid = self._grid
        qi, sj = grid.candidates(q)
        # Unique (query, element) pairs, in (query, element) order, by one integer key.
        key = np.unique(qi.astype(np.int64) * e + k_samples[sj])
        pairs = np.c_[key // e, key % e]
        dist = np.full(q.shape[0], np.inf)
        s_out = np.zeros(q.shape[0])
        el_out = np.zeros(q.shape[0], dtype=np.intp)
        if pairs.size:
            d, sp = _closest_pairs(q[pairs[:, 0]], pairs[:, 1], arr)
            order = np.lexsort((d, pairs[:, 0]))
            first = order[np.r_[True, pairs[order[1:], 0] != pairs[order[:-1], 0]]]
            rows = pairs[first, 0]
            dist[rows], s_out[rows], el_out[rows] = d[first], sp[first], pairs[first, 1]
        # Exact where no element can be nearer than the best candidate; else all elements.
        bad = np.flatnonzero(~(dist <= cell - 0.5 * step))
        if bad.size:
            d, sb, eb = _closest_all(q[bad], arr)
            dist[bad], s_out[bad], el_out[bad] = d, sb, eb
        return dist, s_out, el_out

    def distance(self, xy: Any) -> np.ndarray:
        """Distance of each point of ``xy`` (shape (n, 2)) from the contour."""
        return self.closest(xy)[0]

    # ----------------------------------------------------------------------------------------
    # Sampling

    def sample_s(
        self,
        n: int | None = None,
        *,
        tolerance: float | None = None,
        adaptive: bool = False,
        max_spacing: float | None = None,
    ) -> np.ndarray:
        r"""Arc lengths of the programmed points (see :meth:`sample`), increasing, ``0`` and
        :math:`L` included."""
        self._need_elements()
        arr = self._arr()
        lengths, kappa = arr["length"], arr["kappa"]
        e = len(self._elements)
        adaptive = as_flag(adaptive, "adaptive")
        cap = math.inf
        if max_spacing is not None:
            cap = as_real(max_spacing, "max_spacing")
            if not (math.isfinite(cap) and cap > 0):
                raise ParameterError(f"max_spacing = {cap!r}: must be a positive finite length")
        if (n is None) == (tolerance is None):
            raise ParameterError("sample: give exactly one of n (points) and tolerance")
        if n is not None:
            n = as_count(n, "n", e + 1)
            total = n - 1
            if adaptive:
                # Bound (4) equalised: spacing ~ 1/sqrt(kappa); lines get 1/sqrt(1/L).
                weight = lengths * np.sqrt(kappa + 1.0 / self.length)
            else:
                weight = lengths.copy()
            counts = _apportion(weight, total)
        else:
            tol = as_real(tolerance, "tolerance")
            if not (math.isfinite(tol) and tol > 0):
                raise ParameterError(f"tolerance = {tol!r}: must be a positive finite length")
            h_arc = np.full(e, math.inf)
            is_arc = arr["is_arc"]
            r = arr["r"][is_arc]
            h_arc[is_arc] = np.minimum(np.sqrt(6.0 * tol * r), 0.25 * math.pi * r)
            if adaptive:
                line_h = cap if math.isfinite(cap) else float(np.max(h_arc, initial=-np.inf))
                h = np.where(is_arc, np.minimum(h_arc, cap), line_h)
            else:
                h = np.full(e, min(float(np.min(h_arc)), cap))
            with np.errstate(invalid="ignore", divide="ignore"):
                counts = np.where(
                    np.isfinite(h) & (h > 0), np.ceil(lengths / h * (1 - 1e-12)), 1.0
                ).astype(np.int64)
            counts = np.maximum(counts, 1)
        parts = [np.array([0.0])]
        for k in range(e):
            u = np.arange(1, counts[k] + 1) / counts[k]
            seg = arr["s0"][k] + u * lengths[k]
            seg[-1] = arr["s0"][k + 1]
            parts.append(seg)
        return np.concatenate(parts)

    def sample(
        self,
        n: int | None = None,
        *,
        tolerance: float | None = None,
        adaptive: bool = False,
        max_spacing: float | None = None,
    ) -> np.ndarray:
        r"""Programmed points along the contour: every junction (corner) and points between.

        Each element gets a whole number of equal steps in arc length.

        Parameters
        ----------
        n : int, optional
            Number of points (at least one more than the elements). Equidistant: the steps
            are apportioned by length, so the spacing is the same on every element up to
            rounding. Adaptive: by length times :math:`\sqrt{\kappa + 1/L}`, so the spacing
            follows :math:`1/\sqrt{\kappa}` (denser where the curvature is high), the
            distribution that equalises bound (4) :math:`\kappa h^2 / 6` over the arcs.
        tolerance : float, optional
            Instead of ``n``: the number of points from bound (4), the spacing on an arc of
            radius :math:`r` at most :math:`\sqrt{6 r\,\mathrm{tol}}` (so the initial spline
            and every chord stay within ``tolerance`` of the arc; at most a quarter turn per
            step). Equidistant: every element gets the smallest spacing any arc needs (only
            the corners without arcs). Adaptive: each arc its own, lines ``max_spacing`` or
            else the largest any arc gets.
        adaptive : bool, default False
            Curvature-adaptive instead of equidistant.
        max_spacing : float, optional
            Upper bound on every step (lines included).

        Returns
        -------
        numpy.ndarray, shape (M, 2)
            The points, first = contour start, last = contour end.
        """
        s = self.sample_s(n, tolerance=tolerance, adaptive=adaptive, max_spacing=max_spacing)
        pts = self.point(s)
        # Junctions exactly.
        arr = self._arr()
        idx = np.searchsorted(s, arr["s0"])
        pts[idx[:-1]] = arr["a"]
        pts[-1] = self.end
        return pts

    def __len__(self) -> int:
        return len(self._elements)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Contour):
            return NotImplemented
        return self._start == other._start and self._elements == other._elements

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> tuple[Any, ...]:
        return (Contour, (self._start, self._elements))

    def __repr__(self) -> str:
        lines = sum(isinstance(x, Line) for x in self._elements)
        return (
            f"Contour(start={self._start!r}, lines={lines}, "
            f"arcs={len(self._elements) - lines}, length={self.length:.6g})"
        )


def _apportion(weight: np.ndarray, total: int) -> np.ndarray:
    """Split ``total`` steps over elements proportional to ``weight``, each at least one
    (largest remainder)."""
    e = weight.size
    extra = total - e
    w = weight / weight.sum()
    raw = w * extra
    counts = np.floor(raw).astype(np.int64)
    rest = extra - int(counts.sum())
    if rest > 0:
        order = np.argsort(-(raw - counts), kind="stable")
        counts[order[:rest]] += 1
    return counts + 1


#: Up to this many elements (or query points) the distances are computed against every element.
MATRIX_ELEMENTS = 32


def _closest_all(q: np.ndarray, arr: dict[str, np.ndarray]) -> tuple[np.ndarray, ...]:
    """Nearest point on the whole contour for every query point (all elements, chunked)."""
    n, e = q.shape[0], arr["length"].size
    dist, s_out = np.empty(n), np.empty(n)
    el_out = np.empty(n, dtype=np.intp)
    chunk = max(1, 1_000_000 // max(e, 1))
    ks = np.arange(e)
    for lo in range(0, n, chunk):
        sub = q[lo : lo + chunk]
        m = sub.shape[0]
        d, sp = _closest_pairs(np.repeat(sub, e, axis=0), np.tile(ks, m), arr)
        d, sp = d.reshape(m, e), sp.reshape(m, e)
        k = np.argmin(d, axis=1)
        rows = np.arange(m)
        dist[lo : lo + m], s_out[lo : lo + m], el_out[lo : lo + m] = d[rows, k], sp[rows, k], k
    return dist, s_out, el_out


def _closest_pairs(
    q: np.ndarray, k: np.ndarray, arr: dict[str, np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Distance from ``q[i]`` to element ``k[i]`` and the arc length of its nearest point."""
    a, b = arr["a"][k], arr["b"][k]
    s0, length = arr["s0"][k], arr["length"][k]
    # Lines: projection clamped to the segment.
    d = b - a
    w = q - a
    dd = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
    with np.errstate(invalid="ignore", divide="ignore"):
        tau = np.clip((w[:, 0] * d[:, 0] + w[:, 1] * d[:, 1]) / dd, 0.0, 1.0)
    tau = np.where(dd > 0, tau, 0.0)
    dist = np.hypot(w[:, 0] - tau * d[:, 0], w[:, 1] - tau * d[:, 1])
    s = s0 + tau * length
    arc = arr["is_arc"][k]
    if np.any(arc):
        i = np.flatnonzero(arc)
        ka = k[i]
        c, rad, sweep = arr["c"][ka], arr["r"][ka], arr["sweep"][ka]
        v = q[i] - c
        rho = np.hypot(v[:, 0], v[:, 1])
        rel = (np.sign(sweep) * (np.arctan2(v[:, 1], v[:, 0]) - arr["theta0"][ka])) % TAU
        inside = rel <= np.abs(sweep)
        da = np.hypot(*(q[i] - a[i]).T)
        db = np.hypot(*(q[i] - b[i]).T)
        dist[i] = np.where(inside, np.abs(rho - rad), np.minimum(da, db))
        s[i] = np.where(inside, s0[i] + rad * rel, np.where(da <= db, s0[i], s0[i] + length[i]))
    return dist, s


class _Grid:
    """Points bucketed in square cells of side ``cell``, for near-neighbour candidates."""

    def __init__(self, pts: np.ndarray, cell: float, origin: np.ndarray | None = None) -> None:
        self.pts, self.cell = pts, cell
        self.origin = pts.min(axis=0) if origin is None else origin
        ij = np.floor((pts - self.origin) / cell).astype(np.int64) + 1
        self.ny = int(ij[:, 1].max()) + 2
        key = ij[:, 0] * self.ny + ij[:, 1]
        self.order = np.argsort(key, kind="stable")
        self.keys, self.start, self.count = np.unique(
            key[self.order], return_index=True, return_counts=True
        )

    def candidates(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pairs ``(i, j)``: query ``i`` and every point ``j`` in the 3 x 3 cells around it
        (every point within ``cell`` of the query is among them)."""
        ij = np.floor((q - self.origin) / self.cell).astype(np.int64) + 1
        out_q, out_p = [], []
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                ci, cj = ij[:, 0] + dx, ij[:, 1] + dy
                key = ci * self.ny + cj
                pos = np.minimum(np.searchsorted(self.keys, key), self.keys.size - 1)
                hit = (cj >= 0) & (cj < self.ny) & (ci >= 0) & (self.keys[pos] == key)
                qi = np.flatnonzero(hit)
                st, ct = self.start[pos[hit]], self.count[pos[hit]]
                total = int(ct.sum())
                if total == 0:
                    continue
                offs = np.arange(total) - np.repeat(np.cumsum(ct) - ct, ct)
                out_q.append(np.repeat(qi, ct))
                out_p.append(self.order[np.repeat(st, ct) + offs])
        if not out_q:
            return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
        return np.concatenate(out_q), np.concatenate(out_p)

    def nearest(self, q: np.ndarray) -> np.ndarray:
        """Index of the nearest point for each query (exact: the grid where it is within a
        cell, all points otherwise)."""
        qi, pj = self.candidates(q)
        best = np.full(q.shape[0], np.inf)
        idx = np.zeros(q.shape[0], dtype=np.intp)
        if qi.size:
            diff = q[qi] - self.pts[pj]
            d2 = diff[:, 0] ** 2 + diff[:, 1] ** 2
            order = np.lexsort((d2, qi))
            first = order[np.r_[True, qi[order[1:]] != qi[order[:-1]]]]
            best[qi[first]], idx[qi[first]] = d2[first], pj[first]
        bad = np.flatnonzero(~(best <= self.cell * self.cell))
        if bad.size:
            idx[bad] = _brute_nearest(q[bad], self.pts)
        return idx


def _brute_nearest(q: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Index of the nearest of ``pts`` for each query point (chunked)."""
    out = np.empty(q.shape[0], dtype=np.intp)
    chunk = max(1, 2_000_000 // max(pts.shape[0], 1))
    for lo in range(0, q.shape[0], chunk):
        d = q[lo : lo + chunk, None, :] - pts[None, :, :]
        out[lo : lo + chunk] = np.argmin(np.einsum("ijk,ijk->ij", d, d), axis=1)
    return out


# --------------------------------------------------------------------------------------------
# Contour error of a motion


@dataclass(frozen=True)
class Deviation:
    """The contour error of a motion: distances between the executed path and the contour.

    Attributes
    ----------
    hausdorff : float
        The Hausdorff distance, ``max(path_to_contour, contour_to_path)``.
    path_to_contour : float
        Largest distance of an executed working point from the contour.
    contour_to_path : float
        Largest distance of a contour point from the executed path (at a corner the path
        cuts, this is the larger one).
    bound : float
        Certified upper bound on ``hausdorff`` (within ``atol`` of it unless the refinement
        budget ran out).
    t_worst : float
        Time of the executed point farthest from the contour.
    s_worst : float
        Arc length of the contour point farthest from the path.
    atol : float
        The absolute accuracy asked for.
    """

    hausdorff: float
    path_to_contour: float
    contour_to_path: float
    bound: float
    t_worst: float
    s_worst: float
    atol: float


#: Samples per knot span to start the branch and bound with.
START_SAMPLES = 8
#: Rounds of interval halving (each halves every interval that may hold the maximum).
MAX_ROUNDS = 64
#: Largest number of intervals refined in one round.
MAX_INTERVALS = 200_000
#: Golden-section steps for the time of the path point nearest to a contour point.
NEAREST_STEPS = 60


class _Path:
    """The executed working-point path ``p(t)`` with certified bounds on its speed ``lip`` and
    acceleration ``acc``."""

    def __init__(self, traj: Trajectory, arm: TwoLinkArm | None) -> None:
        self.traj, self.arm = traj, arm
        if arm is None:
            if traj.dim != 2:
                raise ShapeError(
                    f"trajectory: has {traj.dim} axes; a contour error needs a planar path "
                    "(2 axes) or the arm that maps the joints to the plane"
                )
            lip = float(traj.max_velocity("euclidean"))
            acc = float(traj.max_acceleration("euclidean"))
        else:
            if traj.dim != 2:
                raise ShapeError(f"trajectory: has {traj.dim} axes; a two-joint arm needs 2")
            w = traj.max_velocity("axis")
            a = traj.max_acceleration("axis")
            lip, acc = arm.speed_bound(w), arm.acceleration_bound(w, a)
        self.lip = lip * (1 + 1e-9) + 1e-300
        self.acc = acc * (1 + 1e-9)
        self.duration = traj.duration

    def __call__(self, t: np.ndarray) -> np.ndarray:
        pos = self.traj(t)
        return pos if self.arm is None else self.arm.forward(pos)


def deviation(
    traj: Trajectory,
    contour: Contour | Any | None = None,
    arm: TwoLinkArm | None = None,
    *,
    atol: float | None = None,
) -> Deviation:
    r"""The contour error of a planned motion: the Hausdorff distance between the executed
    working-point path :math:`P = \{p(t)\}` and the programmed contour :math:`C`,

    .. math::

        d_H = \max\Bigl(\sup_t \operatorname{dist}(p(t), C),\;
                        \sup_{c \in C} \operatorname{dist}(c, P)\Bigr).

    Both suprema are found by branch and bound on intervals with certified upper bounds, to
    within ``atol``: on :math:`[t_a, t_b]` with nearest contour points :math:`\gamma(s_a),
    \gamma(s_b)` on one element, :math:`e(t) = p(t) - \gamma(s(t))` with :math:`s` linear is
    an upper bound on the distance with :math:`|\ddot e| \le A + \kappa \dot s^2`, so
    :math:`\operatorname{dist} \le \max(d_a, d_b) + (A + \kappa \dot s^2) h^2 / 8`; otherwise
    the Lipschitz bound :math:`(d_a + d_b + V h) / 2`. :math:`V, A` bound the working point's
    speed and acceleration (exact maxima of the joint motion through :math:`\dot p = J
    \dot\varphi`, :math:`\ddot p = J\ddot\varphi + \dot J\dot\varphi`). The second supremum is
    bounded the same way along the contour, with the nearest path times interpolated.

    Parameters
    ----------
    traj : Trajectory
        The motion: Cartesian (2 axes), or joint angles with ``arm``.
    contour : Contour or array_like of shape (M, 2), optional
        The programmed contour; an array is the polyline through its rows. Default: the
        polyline through the programmed points of ``traj`` (mapped by ``arm``).
    arm : TwoLinkArm, optional
        The forward transformation of a joint-space motion; default ``traj.arm``.
    atol : float, optional
        Absolute accuracy, default ``1e-9`` times the contour's size.

    Returns
    -------
    Deviation
    """
    if arm is None:
        arm = getattr(traj, "arm", None)
    path = _Path(traj, arm)
    if contour is None:
        pts = traj.points if arm is None else arm.forward(traj.points)
        contour = Contour.polyline(pts)
    elif not isinstance(contour, Contour):
        contour = Contour.polyline(contour)
    contour._need_elements()
    if atol is None:
        atol = 1e-9 * max(contour.size, 1e-300)
    else:
        atol = as_real(atol, "atol")
        if not (math.isfinite(atol) and atol > 0):
            raise ParameterError(f"atol = {atol!r}: must be a positive finite length")
    p2c, bound1, t_worst, t_grid, p_grid = _path_to_contour(path, contour, atol)
    c2p, bound2, s_worst = _contour_to_path(path, contour, atol, t_grid, p_grid, p2c)
    return Deviation(
        hausdorff=max(p2c, c2p),
        path_to_contour=p2c,
        contour_to_path=c2p,
        bound=max(bound1, bound2),
        t_worst=t_worst,
        s_worst=s_worst,
        atol=atol,
    )


def _start_times(path: _Path) -> np.ndarray:
    knots = np.unique(path.traj.knots)
    knots = knots[(knots >= 0) & (knots <= path.duration)]
    if knots.size < 2:
        knots = np.array([0.0, path.duration])
    u = np.arange(START_SAMPLES) / START_SAMPLES
    t = (knots[:-1, None] + u[None, :] * np.diff(knots)[:, None]).reshape(-1)
    return np.append(t, path.duration)


def _refine(values: np.ndarray, upper: np.ndarray, atol: float) -> tuple[np.ndarray, float]:
    """Which intervals may still hold a value above the best by more than ``atol`` (at most
    ``MAX_INTERVALS``, those with the largest bounds), and the largest bound of the rest."""
    best = float(np.max(values))
    keep = np.flatnonzero(upper > best + atol)
    dropped = 0.0
    if keep.size > MAX_INTERVALS:
        order = np.argsort(-upper[keep], kind="stable")
        dropped = float(upper[keep[order[MAX_INTERVALS]]])
        keep = keep[order[:MAX_INTERVALS]]
    return keep, dropped


def _path_to_contour(
    path: _Path, contour: Contour, atol: float
) -> tuple[float, float, float, np.ndarray, np.ndarray]:
    kappa = contour._arr()["kappa"]
    t = _start_times(path)
    p = path(t)
    # Grid cells of the contour search: larger than most distances (estimated on a subset).
    sub = p[:: max(1, p.shape[0] // 256)]
    cell = max(1.5 * float(np.max(_closest_all(sub, contour._arr())[0])), contour.size / 1024)
    f, s, el = contour.closest(p, cell=cell)
    t_grid, p_grid = t.copy(), p.copy()
    best_i = int(np.argmax(f))
    best, t_best = float(f[best_i]), float(t[best_i])
    # Intervals between consecutive samples.
    a, b = t[:-1], t[1:]
    fa, fb, sa, sb, ea, eb = f[:-1], f[1:], s[:-1], s[1:], el[:-1], el[1:]
    pending = 0.0
    bound = best
    for _ in range(MAX_ROUNDS):
        h = b - a
        ub = 0.5 * (fa + fb + path.lip * h)
        same_el = ea == eb
        same_pt = sa == sb
        with np.errstate(invalid="ignore", divide="ignore"):
            sdot = np.where(same_pt | (h <= 0), 0.0, (sb - sa) / h)
        k = path.acc + np.where(same_pt, 0.0, kappa[ea]) * sdot * sdot
        quad = np.maximum(fa, fb) + k * h * h / 8.0
        ub = np.where(same_el | same_pt, np.minimum(ub, quad), ub)
        keep, dropped = _refine(np.array([best]), ub, atol)
        pending = max(pending, dropped)
        bound = max(best, pending, float(np.max(ub, initial=best)))
        if keep.size == 0:
            break
        a, b = a[keep], b[keep]
        fa, fb, sa, sb, ea, eb = fa[keep], fb[keep], sa[keep], sb[keep], ea[keep], eb[keep]
        m = 0.5 * (a + b)
        fm, sm, em = contour.closest(path(m), cell=cell)
        i = int(np.argmax(fm))
        if fm[i] > best:
            best, t_best = float(fm[i]), float(m[i])
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
        fa, fb = np.concatenate([fa, fm]), np.concatenate([fm, fb])
        sa, sb = np.concatenate([sa, sm]), np.concatenate([sm, sb])
        ea, eb = np.concatenate([ea, em]), np.concatenate([em, eb])
    else:
        h = b - a
        bound = max(bound, float(np.max(0.5 * (fa + fb + path.lip * h), initial=best)))
    return best, max(bound, best), t_best, t_grid, p_grid


def _nearest_time(
    path: _Path, q: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section search for the time in ``[lo, hi]`` of the path point nearest to each
    ``q``; returns the times and distances (the best of the search and the bracket ends)."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)

    def dist(t: np.ndarray) -> np.ndarray:
        d = path(t) - q
        return np.hypot(d[:, 0], d[:, 1])

    a, b = lo.copy(), hi.copy()
    c, e = b - g * (b - a), a + g * (b - a)
    fc, fe = dist(c), dist(e)
    for _ in range(NEAREST_STEPS):
        left = fc < fe  # the minimum is in [a, e]
        b = np.where(left, e, b)
        a = np.where(left, a, c)
        c, e = b - g * (b - a), a + g * (b - a)
        fc, fe = dist(c), dist(e)
    cand_t = np.stack([c, e, lo, hi])
    cand_f = np.stack([fc, fe, dist(lo), dist(hi)])
    j = np.argmin(cand_f, axis=0)
    cols = np.arange(q.shape[0])
    return cand_t[j, cols], cand_f[j, cols]


def _contour_to_path(
    path: _Path,
    contour: Contour,
    atol: float,
    t_grid: np.ndarray,
    p_grid: np.ndarray,
    p2c: float,
) -> tuple[float, float, float]:
    arr = contour._arr()
    kappa, lengths, s0 = arr["kappa"], arr["length"], arr["s0"]
    n_el = lengths.size
    # Start samples: as dense along the contour as the path grid, junctions included.
    per = np.maximum(START_SAMPLES, np.ceil(lengths / contour.length * t_grid.size)).astype(int)
    s_list, e_list = [], []
    for k in range(n_el):
        u = np.arange(per[k] + 1) / per[k]
        s_list.append(s0[k] + u * lengths[k])
        e_list.append(np.full(per[k] + 1, k))
    s_all, e_all = np.concatenate(s_list), np.concatenate(e_list)
    q = contour.point(s_all)
    spacing = np.hypot(*np.diff(p_grid, axis=0).T)
    cell = max(2.5 * p2c, 4.0 * float(np.median(spacing)), 1e-12 * max(contour.size, 1e-300))
    nearest = _Grid(p_grid, cell).nearest(q)
    lo = t_grid[np.maximum(nearest - 1, 0)]
    hi = t_grid[np.minimum(nearest + 1, t_grid.size - 1)]
    tq, g = _nearest_time(path, q, lo, hi)
    best_i = int(np.argmax(g))
    best, s_best = float(g[best_i]), float(s_all[best_i])
    # Intervals within each element.
    same = e_all[:-1] == e_all[1:]
    a, b = s_all[:-1][same], s_all[1:][same]
    ga, gb = g[:-1][same], g[1:][same]
    ta, tb = tq[:-1][same], tq[1:][same]
    el = e_all[:-1][same]
    step = float(np.max(np.diff(t_grid)))
    pending = 0.0
    bound = best
    for _ in range(MAX_ROUNDS):
        h = b - a
        ub = np.minimum(
            0.5 * (ga + gb + h),
            np.maximum(ga, gb) + (kappa[el] * h * h + path.acc * (tb - ta) ** 2) / 8.0,
        )
        keep, dropped = _refine(np.array([best]), ub, atol)
        pending = max(pending, dropped)
        bound = max(best, pending, float(np.max(ub, initial=best)))
        if keep.size == 0:
            break
        a, b, ga, gb, ta, tb, el = (x[keep] for x in (a, b, ga, gb, ta, tb, el))
        m = 0.5 * (a + b)
        qm = contour.point(m)
        lo_t = np.maximum(np.minimum(ta, tb) - step, 0.0)
        hi_t = np.minimum(np.maximum(ta, tb) + step, path.duration)
        tm, gm = _nearest_time(path, qm, lo_t, hi_t)
        i = int(np.argmax(gm))
        if gm[i] > best:
            best, s_best = float(gm[i]), float(m[i])
        a, b = np.concatenate([a, m]), np.concatenate([m, b])
        ga, gb = np.concatenate([ga, gm]), np.concatenate([gm, gb])
        ta, tb = np.concatenate([ta, tm]), np.concatenate([tm, tb])
        el = np.concatenate([el, el])
    else:
        bound = max(bound, float(np.max(0.5 * (ga + gb + (b - a)), initial=best)))
    return best, max(bound, best), s_best


__all__ = ["Arc", "Contour", "Deviation", "Line", "deviation"]
