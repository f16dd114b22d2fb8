"""Batch planning on all cores."""

from __future__ import annotations

from typing import Any

from . import _core
from ._core import ShapeError
from ._inputs import as_bound, as_count, as_flag, as_method, as_norm, as_points, as_real
from ._plan import _broadcast
from ._trajectory import PlanStats, Trajectory


def plan_many(
    paths: Any,
    vmax: Any,
    amax: Any,
    *,
    eta: float = 0.005,
    eps: float = 1e-6,
    remove_knots: bool = True,
    tolerance: float | None = None,
    norm: str = "axis",
    max_sweeps: int = 1000,
    method: str = "interior-point",
    jmax: Any = None,
    exact_velocity: bool = False,
    decimate: bool = True,
    multistart: bool = False,
) -> list[Trajectory | _core.KnotshiftError]:
    """Plan many paths in parallel on all cores, with the same bounds and options.

    The Rust core plans the paths with rayon while the GIL is released. One bad path does not
    fail the batch: its entry is the :class:`KnotshiftError` that :func:`knotshift.plan` would
    have raised for it.

    Parameters
    ----------
    paths : iterable of array_like, each of shape (M_k, d_k)
        The programmed points of each path (dimensions may differ if the bounds are scalars).
    vmax, amax, eta, eps, remove_knots, tolerance, norm, max_sweeps, method
        As for :func:`knotshift.plan`.
    jmax, exact_velocity, decimate, multistart
        As for :func:`knotshift.plan`.

    Returns
    -------
    list
        In input order, a :class:`Trajectory` or a :class:`KnotshiftError` per path.

    Notes
    -----
    ``Trajectory`` pickles, so for more paths than one machine holds the same call spreads over
    processes or a cluster (``multiprocessing``, Dask, Ray): map :func:`knotshift.plan` over
    chunks and gather the trajectories.
    """
    norm = as_norm(norm)
    j = None if jmax is None else as_bound(jmax, "jmax")
    v = as_bound(vmax, "vmax")
    a = as_bound(amax, "amax")
    arrays = []
    errors: dict[int, _core.KnotshiftError] = {}
    # A string iterates (over characters), but is not a collection of paths.
    try:
        path_iter = None if isinstance(paths, (str, bytes)) else iter(paths)
    except TypeError:
        path_iter = None
    if path_iter is None:
        raise ShapeError(f"paths = {paths!r}: must be an iterable of (M, d) arrays of points")
    for k, p in enumerate(path_iter):
        try:
            arrays.append(as_points(p, f"paths[{k}]: points"))
        except _core.KnotshiftError as e:
            errors[k] = e
            arrays.append(None)
    good = [x for x in arrays if x is not None]
    raw = _core.plan_many(
        good,
        v,
        a,
        as_real(eta, "eta"),
        as_real(eps, "eps"),
        as_flag(remove_knots, "remove_knots"),
        None if tolerance is None else as_real(tolerance, "tolerance"),
        norm,
        as_count(max_sweeps, "max_sweeps", 1),
        as_method(method),
        j,
        as_flag(exact_velocity, "exact_velocity"),
        as_flag(decimate, "decimate"),
        as_flag(multistart, "multistart"),
    )
    out: list[Trajectory | _core.KnotshiftError] = []
    it = iter(raw)
    for k, pts in enumerate(arrays):
        if pts is None:
            out.append(errors[k])
            continue
        r = next(it)
        if isinstance(r, BaseException):
            out.append(type(r)(f"paths[{k}]: {r}"))
            continue
        inner, stats, removed, merged = r
        out.append(
            Trajectory._make(
                inner,
                stats=PlanStats(**stats),
                points=pts.copy(),
                vmax=_broadcast(v, pts.shape[1], norm),
                amax=_broadcast(a, pts.shape[1], norm),
                norm=norm,
                removed_points=removed,
                merged_points=merged,
                jmax=None if j is None else _broadcast(j, pts.shape[1], norm),
            )
        )
    return out
