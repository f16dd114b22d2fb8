"""The online look-ahead planner: stream points in, commit C2 segments out, always able to stop.

Path points arrive while the machine already moves (a CAM stream, a teleoperated path, G-code
read line by line). :class:`OnlinePlanner` keeps one C2 cubic B-spline, as the offline
:func:`knotshift.plan` does, whose tail is re-planned as points arrive while everything the
machine may already execute is *committed* and never changes. The plan always ends at rest at
the last point received, so a starved stream slows the machine to rest there; when points arrive
again it resumes from rest. See ``shared/design/online-feasibility.md`` and ARCHITECTURE.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import _core
from ._bspline import BSpline
from ._inputs import as_bound, as_count, as_flag, as_float_array, as_method, as_norm, as_real
from ._trajectory import PlanStats, Trajectory

#: Largest ``dim`` an :class:`OnlinePlanner` takes.
MAX_DIM = 1_000_000


@dataclass(frozen=True, eq=False)
class Segment:
    r"""Committed pieces ``first_piece, ...`` of the motion on ``[t_start, t_end]``.

    A cubic B-spline in its unclamped window form: ``knots`` :math:`t_{a-3}..t_{b+4}` and
    ``control_points`` :math:`x_{a-3}..x_b` for pieces ``a..b``, so that
    ``scipy.interpolate.BSpline(knots, control_points, 3)`` evaluates it on its base interval
    ``[t_start, t_end]``. Times are absolute (seconds since the motion started).
    """

    first_piece: int
    t_start: float
    t_end: float
    knots: np.ndarray
    control_points: np.ndarray

    @property
    def pieces(self) -> int:
        """Number of polynomial pieces (knot spans) in the segment."""
        return self.knots.size - 7

    def to_bspline(self) -> BSpline:
        """The same curve as a clamped :class:`BSpline` on ``[t_start, t_end]``.

        Knot insertion rounds the clamped control points to about one ulp of the coordinates,
        which far from the origin (CNC coordinates in the thousands) is a visible error in the
        derivatives over short pieces; :meth:`__call__` evaluates the window form instead."""
        inner = _core.restrict(self.knots, self.control_points, self.t_start, self.t_end)
        return BSpline._wrap(inner)

    def __call__(self, t: Any, nu: int = 0) -> np.ndarray:
        r"""Evaluate the ``nu``-th derivative (``0 <= nu <= 3``) at times inside
        ``[t_start, t_end]`` (outside, the end states are held), shape ``(d,)`` for a scalar
        ``t``, else ``(n, d)``.

        De Boor's algorithm on the window form itself, the derivatives from the differenced
        control points :math:`c^{(r+1)}_i = (3 - r)(c^{(r)}_{i+1} - c^{(r)}_i) / (t_{i+4} -
        t_{i+1+r})`: differences of nearby points are exact in floating point, so the
        derivatives are as accurate far from the origin as near it."""
        if isinstance(nu, bool) or not isinstance(nu, (int, np.integer)):
            raise _core.ParameterError(f"nu = {nu!r}: must be an integer 0, 1, 2 or 3")
        nu = int(nu)
        if not 0 <= nu <= 3:
            raise _core.ParameterError(f"nu = {nu!r}: must be 0, 1, 2 or 3 for a cubic")
        tv = as_float_array(t, "t")
        scalar = tv.ndim == 0
        flat = np.atleast_1d(tv).ravel()
        nan = np.flatnonzero(np.isnan(flat))
        if nan.size:
            raise _core.DomainError(f"t[{int(nan[0])}] = NaN: evaluation times must not be NaN")
        # Outside the base interval the end states are held (as the clamped form does).
        tt = np.clip(flat, self.t_start, self.t_end)
        knots = np.asarray(self.knots, dtype=np.float64)
        c = np.asarray(self.control_points, dtype=np.float64)
        p = 3
        for _ in range(nu):
            den = knots[p + 1 : p + 1 + c.shape[0] - 1] - knots[1 : c.shape[0]]
            c = p * (c[1:] - c[:-1]) / den[:, None]
            knots = knots[1:-1]
            p -= 1
        n = c.shape[0]
        # Span k with knots[k] <= t < knots[k + 1], p <= k <= n - 1 (the base interval's
        # right end belongs to the last span).
        k = np.clip(np.searchsorted(knots, tt, side="right") - 1, p, n - 1)
        idx = k[:, None] - p + np.arange(p + 1)[None, :]
        dd = c[idx]  # (m, p + 1, d)
        for r in range(1, p + 1):
            for j in range(p, r - 1, -1):
                left = knots[k - p + j]
                right = knots[k + 1 + j - r]
                den = right - left
                alpha = np.where(den > 0, (tt - left) / np.where(den > 0, den, 1.0), 0.0)
                dd[:, j] = (1.0 - alpha)[:, None] * dd[:, j - 1] + alpha[:, None] * dd[:, j]
        out = dd[:, p]
        return out[0] if scalar else out

    def __repr__(self) -> str:
        return (
            f"Segment(t=[{self.t_start:.6g}, {self.t_end:.6g}] s, pieces={self.pieces}, "
            f"first_piece={self.first_piece})"
        )


def _segment(first_piece: int, t_start: float, t_end: float, knots, control_points) -> Segment:
    """A :class:`Segment` from the native module's tuple (int, float, float, arrays), its fields
    stored directly (what the frozen dataclass's ``__init__`` does, at half the cost: this runs
    for about every push of a stream)."""
    seg = object.__new__(Segment)
    fields = seg.__dict__
    fields["first_piece"] = first_piece
    fields["t_start"] = t_start
    fields["t_end"] = t_end
    fields["knots"] = knots
    fields["control_points"] = control_points
    return seg


def _segments(raw: list) -> list[Segment]:
    return [_segment(*r) for r in raw]


class OnlinePlanner:
    r"""Plan a C2 motion while its points stream in.

    Parameters
    ----------
    vmax, amax : float or array_like, shape (d,)
        Bounds, as for :func:`knotshift.plan`.
    dim : int
        Dimension ``d`` of the points.
    horizon : float, optional
        Seconds of motion before the plan's end that stay re-plannable; pieces ending earlier
        are committed when points arrive. Measured in time. The default,
        :math:`4 \max_i V_i / A_i` (at least ``10 eta``), covers the stopping distance of every
        axis from its speed limit with margin (a C2 stop is slower than a bang-bang one). A
        short horizon costs duration, never feasibility.
    lead : float, optional
        :meth:`advance` commits everything starting before ``t + lead``; default ``10 eta``.
    eta, eps, norm, remove_knots, tolerance, max_sweeps
        As for :func:`knotshift.plan`.
    keep_history : bool, default True
        Keep the committed motion for :attr:`committed`, :meth:`provisional` and sampling of
        the past. With ``False`` memory stays bounded by the horizon however long the stream
        (use the returned segments).
    method : {"interior-point", "sweep"}, default "interior-point"
        How the plan is continued when points arrive (see Notes). ``"interior-point"`` gives
        motions within about 1% of the offline :func:`knotshift.plan` (median 1.005 over 120
        measured streams) at about twice the per-push cost of ``"sweep"``, whose motions compare
        with the offline sweep (1.5-5 times longer than the interior-point optimum).
    decimate : bool, default True
        As for :func:`knotshift.plan`, where the planner plans offline: a stream whose points
        all arrive before the first commit is finished by ``plan`` itself, with or without
        floor decimation. With ``method="interior-point"``, knot removal and no
        ``tolerance``, the pushes also *thin* a stream whose points are dense against the floor
        ``eta`` (see Notes); ``False`` turns that off (such streams then continue by sweeps, as
        ``plan(..., decimate=False)`` does).

    Notes
    -----
    Invariants: committed segments never change; after every call, committed plus provisional
    is one C2 rest-to-rest motion through the points received (as control points) within the
    bounds; pushing everything at once and finishing gives exactly :func:`knotshift.plan` with
    the same ``method``.

    ``method="interior-point"``: the plan is always an iterate of the barrier method of problem
    (8), strictly inside every bound. When points arrive, the last point's two extra copies give
    way to them and the new intervals start long (doubled until every changed constraint holds
    strictly: as they grow, the changed constraints tend to their old values; at a turn the
    last old intervals are stretched with them). Then each push takes at most two proximal
    Newton steps, :math:`(H + 5\,\mathrm{diag}(h^{-2}))\,p = -g` from the damped length
    :math:`1 / (1 + \lambda)`, at one barrier weight (gap :math:`3 \cdot 10^{-2}` of the mean
    free interval) on the last 24 free intervals, and one (proximal weight 1) on a block of older
    free intervals that moves back through the free part push by push; at each commit batch the
    96 free intervals next to the committed part take two more. Pieces are committed in
    batches of 8 (``advance`` still commits whatever the machine needs); intervals about to be
    committed are first shrunk one-sidedly against the bounds times :math:`1 - 10^{-6}`; the
    first commit comes from a solve of the whole window from the uniform stretch; a push never
    commits the last 16 intervals. The
    first push commits nothing; ``finish`` solves the free part to the offline gap and pushes
    the bounds to equality by sweeps (with nothing committed, it is the offline plan). Knots
    are removed just before intervals are committed (those at the floor ``eta``) and by
    ``finish``. At the first commit the window is also swept: where that is more than 2%
    shorter (dense points at the floor), the planner continues by sweeps
    (``stats["at_floor"]``), as :func:`knotshift.plan` skips its barrier there. Streams that
    reach the floor later are caught at every eighth commit batch: where half the free
    intervals are within 1% of ``eta`` and knot removal shortens the free part by more than 2%,
    the planner continues by sweeps from there. With knot removal the sweep mode is also
    tried directly: a sweep-mode copy fed every push until the first commit replaces the plan
    there if it ends more than 2% sooner, and later a copy taken after a push is fed the next
    64 pushes in sweep mode as they come (given up when it falls far behind); if it ends more
    than 2% of those pushes' time sooner, the planner continues by sweeps
    (``stats["switched_to_sweeps"]``). On jagged paths the sweep mode's continuations remove
    knots that the barrier's iterate never brings to the floor. After any such switch, each
    commit batch and the 24 intervals after it are first solved jointly by 8 barrier steps,
    then the sweep pushes their bounds to equality again (as :func:`knotshift.plan` polishes
    its sweep's result).

    Thinning (``decimate=True``, the default, with knot removal and no ``tolerance``): where
    the points are dense against the reaction time, every interval sits at the floor ``eta``
    and the speed is the points' spacing over ``eta``; only fewer points make the motion
    faster (offline, floor decimation halves such runs between barrier rounds). Online, at
    each commit batch, where at least half of the (at most 16) free intervals before the last
    27 are within 1% of ``eta``, the planner keeps only every :math:`m`-th point of what is
    still to come:
    a new point takes the place of the plan's last one (a continuation of the point before
    it) while it comes at most :math:`m` points after that one and within :math:`3\,\eta` of
    travel at the speed bound (:math:`\max_i |\Delta x_i| / V_i`), so no sparse point is ever
    dropped. :math:`m` grows to :math:`\lfloor m g \rfloor` (at least :math:`m + 1`), where
    :math:`g = \min(1 / r_v, 1 / \sqrt{r_a})` (the median over those intervals of the
    speed-up the bounds leave, at most 64) is at least 1, and halves where no interval
    there is at the floor and their median is above :math:`2.5\,\eta`; it is reconsidered
    once those intervals all came after its last change. A first commit's window at the
    floor is planned as offline (floor decimation included). The plan still stops at the last
    point received. Such streams do not switch to sweeps. As with offline decimation and
    knot removal without a tolerance, the curve moves with the dropped points (give a
    ``tolerance`` for contour work). ``stats["thinned"]`` counts the points that took the
    place of the last one.

    ``method="sweep"``: the plan is continued through the old end point, the intervals next to
    the old stop and the new ones start over at the running uniform stretch (as the offline
    sweep sees them), or, where the junction forbids that, are stretched until feasible; then
    the free part is swept as in the offline planner.

    Both: where the stopping tail is already committed (starvation), the motion comes to rest at
    the old end point and starts again from rest (stop-and-go).

    An instance is not thread-safe: use it from one thread (calls release the GIL, so other
    threads run meanwhile).

    Examples
    --------
    >>> import numpy as np, knotshift
    >>> planner = knotshift.OnlinePlanner(1.0, 2.0, dim=2)
    >>> s = np.linspace(0, 2 * np.pi, 60)
    >>> segments = []
    >>> for chunk in np.array_split(np.c_[np.cos(s), np.sin(s)], 6):
    ...     segments += planner.push(chunk)
    >>> segments += planner.finish()
    >>> bool(abs(planner.committed.duration - segments[-1].t_end) < 1e-12)
    True
    """

    def __init__(
        self,
        vmax: Any,
        amax: Any,
        *,
        dim: int,
        horizon: float | None = None,
        lead: float | None = None,
        eta: float = 0.005,
        eps: float = 1e-6,
        norm: str = "axis",
        remove_knots: bool = True,
        tolerance: float | None = None,
        max_sweeps: int = 1000,
        keep_history: bool = True,
        method: str = "interior-point",
        decimate: bool = True,
    ) -> None:
        # A bound far above any machine's axes, so that a mistyped dim is refused by name
        # rather than by a failed allocation.
        self._dim = as_count(dim, "dim", 1, MAX_DIM)
        self._norm = as_norm(norm)
        v = as_bound(vmax, "vmax")
        a = as_bound(amax, "amax")
        self._vmax = np.full(self._dim, v[0]) if norm == "axis" and v.size == 1 else v.copy()
        self._amax = np.full(self._dim, a[0]) if norm == "axis" and a.size == 1 else a.copy()
        self._keep_history = as_flag(keep_history, "keep_history")
        self._inner = _core.OnlinePlanner(
            self._dim,
            v,
            a,
            self._norm,
            as_real(eta, "eta"),
            as_real(eps, "eps"),
            as_flag(remove_knots, "remove_knots"),
            None if tolerance is None else as_real(tolerance, "tolerance"),
            as_count(max_sweeps, "max_sweeps", 1),
            None if horizon is None else as_real(horizon, "horizon"),
            None if lead is None else as_real(lead, "lead"),
            self._keep_history,
            as_method(method),
            as_flag(decimate, "decimate"),
        )
        self._method = as_method(method)
        self._received: list[np.ndarray] = []
        self._wall = 0.0

    @property
    def method(self) -> str:
        """How the plan is continued: ``"interior-point"`` or ``"sweep"``."""
        return self._method

    @property
    def horizon(self) -> float:
        """The horizon in seconds."""
        return self._inner.horizon

    @property
    def lead(self) -> float:
        """The lead time of :meth:`advance` in seconds."""
        return self._inner.lead

    @property
    def dim(self) -> int:
        """Dimension of the points."""
        return self._dim

    @property
    def committed_until(self) -> float:
        """Time up to which the motion is committed."""
        return self._inner.committed_until()

    @property
    def end_time(self) -> float:
        """End time of the current plan (at rest at the last point received)."""
        return self._inner.end_time()

    @property
    def stats(self) -> dict[str, int]:
        """Counters of the stream so far.

        ``points`` (distinct points received), ``pushes``, ``continuations`` and
        ``stop_and_go`` (how each extension joined the plan), ``sweeps``, ``knots_removed``,
        ``constraint_evaluations``, ``segments`` (committed), ``newton_steps`` and
        ``tracking_skipped`` (interior-point tracking), and ``at_floor`` (``True`` once an
        interior-point planner continues by sweeps because its intervals sit at the floor
        ``eta``, where only knot removal shortens the motion) and ``switched_to_sweeps``
        (``True`` once an interior-point planner with knot removal continues by sweeps because
        a sweep-mode trial of its pushes ended sooner), and ``thinned`` (points that took the
        place of the plan's last point: the thinning of dense streams, see the class notes)."""
        return dict(self._inner.stats())

    def _timed(self, fn, *args):
        t0 = time.perf_counter()
        try:
            return fn(*args)
        finally:
            self._wall += time.perf_counter() - t0

    def push(self, points: Any) -> list[Segment]:
        r"""Append points to the path and re-plan its free tail.

        Parameters
        ----------
        points : array_like, shape ``(d,)`` or ``(k, d)``
            The next point or points of the path (finite; a point equal to the one before it
            is dropped, as :func:`knotshift.plan` merges duplicates).

        Returns
        -------
        list of Segment
            The segments this call committed (possibly none): the pieces ending more than
            ``horizon`` before the new plan's end, in interior-point mode in batches of eight
            pieces and never the last 16 intervals. They never change afterwards.

        Raises
        ------
        ShapeError, NonFiniteError
            For a wrong shape or a NaN or infinite coordinate (naming the row and column).
        ParameterError
            After :meth:`finish`, or when the stream has lasted too long for intervals of
            ``eta`` in double precision (start a new planner at rest).

        Notes
        -----
        After every push, the committed motion followed by :meth:`provisional`'s rest is one
        C2 rest-to-rest motion through every point received, within ``vmax`` and ``amax``
        (:math:`3 |x^{(1)}_k| \le V`, :math:`6 |x^{(2)}_k| \le A` on its control points, as
        offline). Cost: amortised O(1) per point, memory bounded by the horizon. A batch after
        the first plan is planned exactly as its points pushed one at a time (it costs what they
        would; the push that makes the first plan plans its points at once, as
        :func:`knotshift.plan`). A refusal (a stream too long for ``eta``) is decided for the
        whole batch before anything changes, from the uniform stretch through all its points:
        within about a factor of two of the longest motion ``eta`` allows, a batch may be
        refused whose points pushed one at a time would be accepted (and, rarely, accepted
        where one of its points alone would be refused: the batch's check stands for its
        points')."""
        if (
            type(points) is np.ndarray
            and points.dtype == np.float64
            and points.shape == (self._dim,)
        ):
            # One float64 point, the controller loop's case: no conversion.
            t0 = time.perf_counter()
            try:
                raw = self._inner.push_point(points)
            finally:
                self._wall += time.perf_counter() - t0
            if self._keep_history:
                self._received.append(points.reshape(1, -1).copy())
            return _segments(raw) if raw else []
        arr = as_float_array(points, "points")
        if arr.ndim == 1:
            arr = arr.reshape(1, -1)
        if arr.ndim != 2 or arr.shape[1] != self._dim:
            raise _core.ShapeError(
                f"points: must have shape ({self._dim},) or (k, {self._dim}), got {arr.shape}"
            )
        arr = np.ascontiguousarray(arr)
        t0 = time.perf_counter()
        try:
            raw = self._inner.push(arr)
        finally:
            self._wall += time.perf_counter() - t0
        segs = _segments(raw) if raw else []
        if self._keep_history and arr.shape[0]:
            self._received.append(arr.copy())
        return segs

    def advance(self, t: float) -> list[Segment]:
        """Tell the planner the machine's clock has reached ``t``.

        Parameters
        ----------
        t : float
            Time in seconds since the motion started, on the plan's time line: the plan has
            no dwell, so time the machine spends waiting at rest after a starvation is not
            part of it. A controller that waited (its clock past :attr:`committed_until`,
            the motion at rest) passes its clock minus the time it waited, so that the
            resumed segments, which start at the rest's plan time, are not all due at once
            (passing the wall clock commits every later point as it arrives, each with a
            stop). A ``t`` at or before an earlier one commits nothing new (what it needs is
            committed already); NaN and infinite ``t`` raise :class:`knotshift.ParameterError`.

        Returns
        -------
        list of Segment
            What had to be committed so that everything the machine may need before
            ``t + lead`` is committed: when input starves, that includes the stopping tail, so
            the machine slows to rest at the last point received and a later :meth:`push`
            resumes from rest (stop-and-go). After :meth:`finish` everything is committed
            already and the list is empty."""
        return _segments(self._timed(self._inner.advance, as_real(t, "t")))

    def finish(self) -> list[Segment]:
        """The path is complete: commit and return the rest, ending at rest at the last point.

        With nothing committed before (the whole path within one horizon, or pushed at once)
        the result is the offline :func:`knotshift.plan` of the points received; otherwise
        the free part is optimised to the offline gap from the planner's iterate (or swept),
        the committed part kept. Later :meth:`push` or :meth:`finish` calls raise
        :class:`knotshift.ParameterError`."""
        return _segments(self._timed(self._inner.finish))

    def _trajectory(self, inner: Any) -> Trajectory | None:
        if inner is None:
            return None
        st = self.stats
        duration = float(inner.knots[-1] - inner.knots[0])
        stats = PlanStats(
            duration,
            duration,
            st["sweeps"],
            st["knots_removed"],
            st["constraint_evaluations"],
            True,
            self._wall,
        )
        pts = np.concatenate(self._received) if self._received else np.zeros((0, self._dim))
        return Trajectory._make(
            inner,
            stats=stats,
            points=pts,
            vmax=self._vmax,
            amax=self._amax,
            norm=self._norm,
        )

    @property
    def committed(self) -> Trajectory | None:
        """The motion committed so far, a :class:`Trajectory` on ``[0, committed_until]``
        (``None`` before anything is committed; needs ``keep_history``).

        Its end is clamped by knot insertion, which rounds the last control points to about
        one ulp of the coordinates: far from the origin relative to the motion's size (a path
        of 1e-3 at 1e6) that is a visible error in the derivatives over the last, short pieces
        (measured: 43x the acceleration bound at an offset of 1e6 with 1e-4 s intervals, 1.3x
        at 1e4), while the segments and :meth:`sample` evaluate the window form exactly.
        After :meth:`finish` the motion ends at rest at the last point (no insertion)."""
        return self._trajectory(self._inner.committed())

    def provisional(self) -> Trajectory | None:
        """The full current plan: the committed part plus the planned rest, which stops at the
        last point received (``None`` before two distinct points; needs ``keep_history``)."""
        return self._trajectory(self._inner.provisional())

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity and acceleration of the committed motion at time ``t``.

        For a controller loop: the core's sampler does not allocate and is O(1) for
        increasing ``t``.

        Parameters
        ----------
        t : float
            Time in seconds, within the committed motion ``[0, committed_until]``; with
            ``keep_history=False`` only its recent part is kept (the window's committed pieces
            not yet drained), as a controller loop samples it.

        Returns
        -------
        tuple of ndarray
            ``(x(t), x'(t), x''(t))``, each of shape ``(d,)``.

        Raises
        ------
        DomainError
            For a time outside what is committed (or already drained), naming it and the
            committed range."""
        out = self._inner.sample(as_real(t, "t"))
        return out[0], out[1], out[2]

    def __repr__(self) -> str:
        st = self.stats
        return (
            f"OnlinePlanner(dim={self._dim}, horizon={self.horizon:.4g} s, "
            f"points={st['points']}, committed_until={self.committed_until:.6g} s, "
            f"end_time={self.end_time:.6g} s, segments={st['segments']})"
        )
