"""Conversion of user input to the float64 arrays the native core takes.

Only types and ranks are checked here; every numeric rule (finite values, positive bounds, knot
order, ...) is checked once, in the Rust core, whose messages name the value, index and rule.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from ._core import ParameterError, ShapeError


def as_float_array(value: Any, name: str) -> np.ndarray:
    """``np.asarray(value, float64)``; :class:`ShapeError` for ragged or non-numeric input."""
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{name}: cannot be read as an array of floats ({exc})") from None
    return arr


def as_points(points: Any, name: str = "points") -> np.ndarray:
    """A C-contiguous ``(M, d)`` float64 array."""
    arr = as_float_array(points, name)
    if arr.ndim != 2:
        hint = " (for a 1-D path pass points.reshape(-1, 1))" if arr.ndim == 1 else ""
        raise ShapeError(
            f"{name}: must be a 2-D array of shape (M, d), got shape {arr.shape}{hint}"
        )
    return np.ascontiguousarray(arr)


def as_bound(value: Any, name: str) -> np.ndarray:
    """A scalar or 1-D bound as a 1-D float64 array (length checks are the core's)."""
    arr = as_float_array(value, name)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1:
        raise ShapeError(f"{name}: must be a scalar or a 1-D array, got shape {arr.shape}")
    return np.ascontiguousarray(arr)


def as_real(value: Any, name: str) -> float:
    """A real scalar option."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"{name} = {value!r}: must be a real number")
    return float(value)


def as_count(value: Any, name: str, minimum: int) -> int:
    """An integer option of at least ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name} = {value!r}: must be an integer")
    if value < minimum:
        raise ParameterError(f"{name} = {value}: must be at least {minimum}")
    return int(value)


def as_norm(value: Any) -> str:
    """The norm's name; the core rejects unknown names."""
    if not isinstance(value, str):
        raise ParameterError(f"norm = {value!r}: must be 'axis' or 'euclidean'")
    return value
