"""Conversion of user input to the float64 arrays the native core takes.

Only types and ranks are checked here; every numeric rule (finite values, positive bounds, knot
order, ...) is checked once, in the Rust core, whose messages name the value, index and rule.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from ._core import BoundError, ParameterError, ShapeError


def as_float_array(value: Any, name: str) -> np.ndarray:
    """``np.asarray(value, float64)``; :class:`ShapeError` for ragged or non-numeric input
    (strings included)."""
    try:
        raw = np.asarray(value)
        if np.iscomplexobj(raw):
            raise ShapeError(f"{name}: complex values are not allowed; pass real numbers")
        if raw.dtype.kind in "USV":
            # NumPy would parse "1" as 1.0; a string is a mistake, not a number.
            shown = f" = {value!r}" if raw.ndim == 0 else f" (dtype {raw.dtype})"
            raise ShapeError(f"{name}{shown}: strings and bytes are not numbers")
        arr = np.asarray(raw, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ShapeError):
            raise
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
    """A scalar or 1-D bound as a 1-D float64 array (length checks are the core's). ``None``
    and booleans are refused (NumPy would read them as NaN and 1.0)."""
    if value is None:
        raise BoundError(f"{name} = None: must be a positive finite number or a 1-D array of them")
    arr = as_float_array(value, name)
    if isinstance(value, (bool, np.bool_)) or np.asarray(value).dtype == np.bool_:
        raise BoundError(f"{name} = {value!r}: must be a positive finite number, not a boolean")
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


#: Largest integer option passed to the core (its ``usize`` on every 64-bit platform).
MAX_COUNT = 2**63 - 1


def as_count(value: Any, name: str, minimum: int, maximum: int = MAX_COUNT) -> int:
    """An integer option in ``[minimum, maximum]``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"{name} = {value!r}: must be an integer")
    if value < minimum:
        raise ParameterError(f"{name} = {value}: must be at least {minimum}")
    if value > maximum:
        raise ParameterError(f"{name} = {value}: must be at most {maximum}")
    return int(value)


def as_flag(value: Any, name: str) -> bool:
    """A boolean option (anything with an unambiguous truth value)."""
    try:
        return bool(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} = {value!r}: must be True or False") from None


METHODS = ("interior-point", "sweep")


def as_method(value: Any) -> str:
    """The method's name; the core rejects unknown names."""
    if not isinstance(value, str):
        raise ParameterError(f"method = {value!r}: must be 'interior-point' or 'sweep'")
    return value


def as_norm(value: Any) -> str:
    """The norm's name; the core rejects unknown names."""
    if not isinstance(value, str):
        raise ParameterError(f"norm = {value!r}: must be 'axis' or 'euclidean'")
    return value
