"""knotshift: time-optimal C2 motion along a prescribed path.

A clamped cubic B-spline whose control points are the programmed points, with its knots shifted
until the velocity and acceleration (and optionally jerk) bounds hold with equality: by the
paper's bisection sweeps (Hoffmann & Sauer, "A spline optimization problem from robotics", 2006;
``method="sweep"``) or by solving its problem (8) in all knot intervals jointly (the default,
``method="interior-point"``). The core is Rust (``knotshift._core``); ``knotshift.reference``
is the same algorithms in plain NumPy.
"""

from __future__ import annotations

from ._batch import plan_many
from ._bspline import BSpline
from ._core import (
    BoundError,
    DomainError,
    KnotError,
    KnotshiftError,
    NonFiniteError,
    ParameterError,
    ReachError,
    ShapeError,
    __version__,
)
from ._plan import plan, plan_quadratic
from ._trajectory import PlanStats, Trajectory, VerifyReport
from .contour import Arc, Contour, Line
from .gcode import GCodeError, parse_gcode, read_gcode
from .kinematics import TwoLinkArm
from .online import OnlinePlanner, Segment
from .resample import resample

__all__ = [
    "Arc",
    "BSpline",
    "BoundError",
    "Contour",
    "DomainError",
    "GCodeError",
    "KnotError",
    "KnotshiftError",
    "Line",
    "NonFiniteError",
    "OnlinePlanner",
    "ParameterError",
    "PlanStats",
    "ReachError",
    "Segment",
    "ShapeError",
    "Trajectory",
    "VerifyReport",
    "TwoLinkArm",
    "__version__",
    "parse_gcode",
    "plan",
    "plan_many",
    "plan_quadratic",
    "read_gcode",
    "resample",
]
