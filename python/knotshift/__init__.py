"""knotshift: time-optimal C2 motion along a prescribed path.

A clamped cubic B-spline whose control points are the programmed points, with its knots shifted
by bisection until the velocity and acceleration bounds hold with equality (Hoffmann & Sauer,
"A spline optimization problem from robotics", 2006). The core is Rust (``knotshift._core``);
``knotshift.reference`` is the same algorithm in plain NumPy.
"""

from __future__ import annotations

from ._bspline import BSpline
from ._core import (
    BoundError,
    DomainError,
    KnotError,
    KnotshiftError,
    NonFiniteError,
    ParameterError,
    ShapeError,
    __version__,
)
from ._plan import plan, plan_quadratic
from ._trajectory import PlanStats, Trajectory
from .online import OnlinePlanner, Segment

__all__ = [
    "BSpline",
    "BoundError",
    "DomainError",
    "KnotError",
    "KnotshiftError",
    "NonFiniteError",
    "OnlinePlanner",
    "ParameterError",
    "PlanStats",
    "Segment",
    "ShapeError",
    "Trajectory",
    "__version__",
    "plan",
    "plan_quadratic",
]
