r"""Resampling a programmed path: more (or fewer) control points on the same polyline.

The planner's control points are the programmed points, so their number sets the spline's
freedom: with more points on the same polyline the motion can follow the bounds more closely
(and the curve stays closer to the polyline: for a smooth path the distance shrinks with the
square of the spacing), with fewer the floor ``eta`` on every knot interval binds later
(a motion through :math:`M` points lasts at least about :math:`(M + 1) \eta`).
``benches/bench_resample.py`` measures duration against the number of points.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ._core import NonFiniteError, ParameterError, ShapeError
from ._inputs import as_points


def resample(points: Any, count: int, *, corner_angle: float | None = 30.0) -> np.ndarray:
    r"""Points spaced evenly by arc length along the polyline through ``points``.

    Parameters
    ----------
    points : array_like, shape (M, d)
        The programmed path, ``M >= 2``, any dimension.
    count : int
        How many points to return (``>= 2``; more or fewer than ``M``). Corners kept by
        ``corner_angle`` count towards it; if they alone exceed it, all of them are returned.
    corner_angle : float or None, default 30
        Keep every input vertex where the polyline turns by more than this many degrees, so
        that resampling does not cut corners; the stretches between kept vertices are sampled
        evenly, each with a share of the points proportional to its length. ``None`` keeps
        only the two end points.

    Returns
    -------
    numpy.ndarray, shape (n, d)
        Starting and ending at the first and last input points, every point on the input
        polyline, consecutive points distinct.

    Raises
    ------
    ParameterError
        For a ``count`` below 2 or a ``corner_angle`` outside ``[0, 180]``.
    ShapeError, NonFiniteError
        For bad ``points`` (as :func:`knotshift.plan`).
    """
    pts = as_points(points)
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 2:
        raise ParameterError(f"count = {count!r}: must be an integer >= 2")
    if corner_angle is not None and not (0.0 <= float(corner_angle) <= 180.0):
        raise ParameterError(
            f"corner_angle = {corner_angle!r}: must lie in [0, 180] degrees or be None"
        )
    if pts.shape[0] < 2:
        raise ShapeError(f"points: has {pts.shape[0]} row(s); at least 2 points are needed")
    bad = np.argwhere(~np.isfinite(pts))
    if bad.size:
        r, c = (int(v) for v in bad[0])
        raise NonFiniteError(
            f"points[{r}, {c}] = {pts[r, c]!r}: must be finite (NaN and inf are not allowed)"
        )
    # Drop exact repeats: zero-length segments have no direction.
    keep = np.r_[True, np.any(np.diff(pts, axis=0) != 0, axis=1)]
    pts = pts[keep]
    if len(pts) < 2:
        raise ParameterError("points: all points are identical; there is nothing to resample")
    seg = np.diff(pts, axis=0)
    length = np.linalg.norm(seg, axis=1)
    s = np.r_[0.0, np.cumsum(length)]
    anchors = [0, len(pts) - 1]
    if corner_angle is not None and len(pts) > 2:
        u = seg / length[:, None]
        cosang = np.clip(np.einsum("ij,ij->i", u[:-1], u[1:]), -1.0, 1.0)
        turn = np.degrees(np.arccos(cosang))
        anchors += [int(i) + 1 for i in np.nonzero(turn > float(corner_angle))[0]]
    anchors = sorted(set(anchors))
    stretches = np.diff(s[anchors])
    # Interior points per stretch, proportional to length (largest remainders).
    spare = max(int(count) - len(anchors), 0)
    share = spare * stretches / stretches.sum()
    extra = np.floor(share).astype(int)
    left = spare - int(extra.sum())
    if left > 0:
        extra[np.argsort(-(share - extra))[:left]] += 1
    out = [pts[anchors[0]][None, :]]
    for k, (a, b) in enumerate(zip(anchors[:-1], anchors[1:], strict=True)):
        # The stretch's points at even arc length, the last one the anchor itself, exactly
        # (one array operation per stretch: a Python loop per point took 9 s for 10^6).
        targets = np.linspace(s[a], s[b], int(extra[k]) + 2)[1:-1]
        j = np.clip(np.searchsorted(s, targets, side="right") - 1, 0, len(pts) - 2)
        t = np.clip((targets - s[j]) / length[j], 0.0, 1.0)
        out.append(pts[j] + t[:, None] * seg[j])
        out.append(pts[b][None, :])
    res = np.concatenate(out)
    distinct = np.r_[True, np.any(np.diff(res, axis=0) != 0, axis=1)]
    return res[distinct]
