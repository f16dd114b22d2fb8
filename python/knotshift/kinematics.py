r"""The paper's robot: a planar arm with two revolute joints (Hoffmann & Sauer 2006, Fig. 1).

The programmed contour is Cartesian; the planning happens in the machine coordinates, the joint
angles :math:`\varphi = (\varphi_1, \varphi_2)`. The kinematic transformation is

.. math::

    x = l_1 \cos\varphi_1 + l_2 \cos(\varphi_1 + \varphi_2), \qquad
    y = l_1 \sin\varphi_1 + l_2 \sin(\varphi_1 + \varphi_2),

and the seed robot's joint limits :math:`25^\circ \le \varphi_1 \le 106^\circ`,
:math:`48^\circ \le \varphi_2 \le 150^\circ` make it one-to-one on its *working area* (the image
of the limits). The computations are the Rust core's (``knotshift_core::kinematics``).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _core
from ._inputs import as_count, as_flag, as_float_array, as_real

#: The seed robot's joint limits in degrees, ``((phi1_min, phi1_max), (phi2_min, phi2_max))``.
SEED_JOINT_LIMITS_DEG = ((25.0, 106.0), (48.0, 150.0))


def _rows(value: Any, name: str) -> tuple[np.ndarray, bool]:
    """A C-contiguous ``(n, 2)`` array and whether the input was a single row ``(2,)``."""
    arr = as_float_array(value, name)
    shape = arr.shape
    single = arr.ndim == 1
    if single:
        arr = arr.reshape(1, -1)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise _core.ShapeError(f"{name}: must have shape (2,) or (n, 2), got shape {shape}")
    return np.ascontiguousarray(arr), single


class TwoLinkArm:
    r"""A planar arm with two revolute joints and joint limits.

    Parameters
    ----------
    l1, l2 : float
        Link lengths, positive, in the unit of the Cartesian points (metres, or millimetres for
        G21 G-code).
    joint_limits : ((float, float), (float, float)), default ((25, 106), (48, 150))
        ``((phi1_min, phi1_max), (phi2_min, phi2_max))``; the default is the seed robot's.
        The elbow range must lie strictly inside :math:`(0, \pi)` or :math:`(-\pi, 0)` (one
        elbow sign, which makes the transformation one-to-one, and no stretched or folded
        singularity, :math:`\det J = l_1 l_2 \sin\varphi_2 \ne 0`), the shoulder range must be
        shorter than a full turn.
    degrees : bool, default True
        Whether ``joint_limits`` is given in degrees. Every other angle, in and out, is in
        radians (joint trajectories, bounds in rad/s and rad/s^2).

    Raises
    ------
    ParameterError
        For a length or limit that breaks the rules above; the message names it.

    Notes
    -----
    The Jacobian is

    .. math::

        J(\varphi) = \begin{pmatrix}
            -l_1 \sin\varphi_1 - l_2 \sin(\varphi_1+\varphi_2) & -l_2 \sin(\varphi_1+\varphi_2) \\
             l_1 \cos\varphi_1 + l_2 \cos(\varphi_1+\varphi_2) &  l_2 \cos(\varphi_1+\varphi_2)
        \end{pmatrix},

    and the working point moves with :math:`\dot p = J \dot\varphi`,
    :math:`\ddot p = J \ddot\varphi + \dot J \dot\varphi`.

    Examples
    --------
    >>> import numpy as np, knotshift
    >>> arm = knotshift.TwoLinkArm(1.0, 0.8)
    >>> phi = arm.inverse([[-0.7, 0.7], [-0.1, 0.8]])
    >>> bool(np.allclose(arm.forward(phi), [[-0.7, 0.7], [-0.1, 0.8]], atol=1e-12))
    True
    """

    __slots__ = ("_inner",)

    def __init__(
        self,
        l1: float,
        l2: float,
        joint_limits: Any = SEED_JOINT_LIMITS_DEG,
        degrees: bool = True,
    ) -> None:
        lim = as_float_array(joint_limits, "joint_limits")
        if lim.shape != (2, 2):
            raise _core.ShapeError(
                f"joint_limits: must be ((phi1_min, phi1_max), (phi2_min, phi2_max)), shape "
                f"(2, 2), got shape {lim.shape}"
            )
        if as_flag(degrees, "degrees"):
            lim = np.deg2rad(lim)
        limits = [[float(lim[0, 0]), float(lim[0, 1])], [float(lim[1, 0]), float(lim[1, 1])]]
        self._inner = _core.TwoLinkArm(as_real(l1, "l1"), as_real(l2, "l2"), limits)

    @classmethod
    def _wrap(cls, inner: _core.TwoLinkArm) -> TwoLinkArm:
        obj = cls.__new__(cls)
        obj._inner = inner
        return obj

    @property
    def l1(self) -> float:
        """Length of the first link (shoulder to elbow)."""
        return self._inner.lengths[0]

    @property
    def l2(self) -> float:
        """Length of the second link (elbow to working point)."""
        return self._inner.lengths[1]

    @property
    def joint_limits(self) -> np.ndarray:
        """The joint limits in radians, ``[[phi1_min, phi1_max], [phi2_min, phi2_max]]``."""
        return np.array(self._inner.limits)

    def forward(self, phi: Any) -> np.ndarray:
        r"""The working point :math:`(l_1 \cos\varphi_1 + l_2 \cos(\varphi_1+\varphi_2),
        l_1 \sin\varphi_1 + l_2 \sin(\varphi_1+\varphi_2))`.

        Parameters
        ----------
        phi : array_like, shape (2,) or (n, 2)
            Joint angles in radians (any angles; the limits are not checked).

        Returns
        -------
        numpy.ndarray
            Shape like ``phi``.
        """
        rows, single = _rows(phi, "phi")
        out = self._inner.forward(rows)
        return out[0] if single else out

    def inverse(self, xy: Any) -> np.ndarray:
        r"""The joint angles of the working points: the unique solution inside the limits.

        By the law of cosines :math:`\cos\varphi_2 = (x^2 + y^2 - l_1^2 - l_2^2) / (2 l_1 l_2)`
        with the sign of the elbow range, :math:`\varphi_1 = \operatorname{atan2}(y, x) -
        \operatorname{atan2}(l_2 \sin\varphi_2, l_1 + l_2 \cos\varphi_2)`, polished by one
        Newton step, so that ``forward(inverse(xy))`` returns ``xy`` to rounding.

        Parameters
        ----------
        xy : array_like, shape (2,) or (n, 2)
            Working points.

        Returns
        -------
        numpy.ndarray
            Joint angles in radians, shape like ``xy``.

        Raises
        ------
        ReachError
            For the first point that is out of reach (farther than :math:`l_1 + l_2` or nearer
            than :math:`|l_1 - l_2|`) or needs an angle outside the joint limits; the message
            names its index, its coordinates and the limit it breaks.
        """
        rows, single = _rows(xy, "xy")
        out = self._inner.inverse(rows)
        return out[0] if single else out

    def jacobian(self, phi: Any) -> np.ndarray:
        r"""The Jacobian :math:`J = \partial(x, y) / \partial(\varphi_1, \varphi_2)`.

        Parameters
        ----------
        phi : array_like, shape (2,) or (n, 2)

        Returns
        -------
        numpy.ndarray
            Shape (2, 2) or (n, 2, 2); ``J[..., i, j] = d p_i / d phi_j``.
        """
        rows, single = _rows(phi, "phi")
        out = self._inner.jacobian(rows).reshape(-1, 2, 2)
        return out[0] if single else out

    def contains(self, xy: Any) -> np.ndarray | bool:
        """Whether the working points lie in the working area (reachable inside the limits).

        Parameters
        ----------
        xy : array_like, shape (2,) or (n, 2)

        Returns
        -------
        bool or numpy.ndarray of bool, shape (n,)
        """
        rows, single = _rows(xy, "xy")
        out = self._inner.reachable(rows)
        return bool(out[0]) if single else out

    def motion(self, phi: Any, dphi: Any, ddphi: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""Cartesian position, velocity and acceleration of the working point.

        :math:`p = f(\varphi)`, :math:`\dot p = J \dot\varphi`,
        :math:`\ddot p = J \ddot\varphi + \dot J \dot\varphi`.

        Parameters
        ----------
        phi, dphi, ddphi : array_like, shape (n, 2)
            Joint angles, velocities and accelerations.

        Returns
        -------
        position, velocity, acceleration : numpy.ndarray, shape (n, 2)
        """
        p, _ = _rows(phi, "phi")
        v, _ = _rows(dphi, "dphi")
        a, _ = _rows(ddphi, "ddphi")
        return self._inner.motion(p, v, a)

    def speed_bound(self, joint_speed: Any) -> float:
        r"""An upper bound on the working point's speed for joint speeds :math:`|\dot\varphi_i|
        \le \omega_i`: :math:`|\dot p| \le l_1 |\dot\varphi_1| + l_2 |\dot\varphi_1 +
        \dot\varphi_2| \le (l_1 + l_2)\,\omega_1 + l_2\,\omega_2`.

        Parameters
        ----------
        joint_speed : float or array_like, shape (2,)
            Per-joint speed bounds (rad/s).

        Returns
        -------
        float
        """
        w = np.broadcast_to(np.abs(as_float_array(joint_speed, "joint_speed")), (2,))
        return float((self.l1 + self.l2) * w[0] + self.l2 * w[1])

    def acceleration_bound(self, joint_speed: Any, joint_acceleration: Any) -> float:
        r"""An upper bound on the working point's acceleration for :math:`|\dot\varphi_i| \le
        \omega_i`, :math:`|\ddot\varphi_i| \le \alpha_i`:

        .. math::

            |\ddot p| \le l_1 (\alpha_1 + \omega_1^2) + l_2 (\alpha_1 + \alpha_2 +
            (\omega_1 + \omega_2)^2).

        Returns
        -------
        float
        """
        w = np.broadcast_to(np.abs(as_float_array(joint_speed, "joint_speed")), (2,))
        a = np.broadcast_to(np.abs(as_float_array(joint_acceleration, "joint_acceleration")), (2,))
        return float(self.l1 * (a[0] + w[0] ** 2) + self.l2 * (a[0] + a[1] + (w[0] + w[1]) ** 2))

    def working_area(self, n: int = 100) -> np.ndarray:
        """The boundary of the working area: the image of the boundary of the joint-limit
        rectangle (the transformation is one-to-one and regular inside it).

        Parameters
        ----------
        n : int, default 100
            Points per side of the rectangle.

        Returns
        -------
        numpy.ndarray, shape (4 n + 1, 2)
            A closed polyline (first point = last point).
        """
        n = as_count(n, "n", 2)
        (a1, b1), (a2, b2) = self._inner.limits
        u = np.linspace(0.0, 1.0, n, endpoint=False)
        sides = [
            np.c_[a1 + u * (b1 - a1), np.full(n, a2)],
            np.c_[np.full(n, b1), a2 + u * (b2 - a2)],
            np.c_[b1 - u * (b1 - a1), np.full(n, b2)],
            np.c_[np.full(n, a1), b2 - u * (b2 - a2)],
        ]
        phi = np.vstack([*sides, [[a1, a2]]])
        return self.forward(phi)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TwoLinkArm):
            return NotImplemented
        return (
            self._inner.lengths == other._inner.lengths
            and self._inner.limits == other._inner.limits
        )

    __hash__ = None  # type: ignore[assignment]

    def __reduce__(self) -> tuple[Any, ...]:
        return (TwoLinkArm, (self.l1, self.l2, self._inner.limits, False))

    def __repr__(self) -> str:
        (a1, b1), (a2, b2) = (tuple(math.degrees(v) for v in r) for r in self._inner.limits)
        return (
            f"TwoLinkArm(l1={self.l1:g}, l2={self.l2:g}, joint_limits=(({a1:g}, {b1:g}), "
            f"({a2:g}, {b2:g})) deg)"
        )


__all__ = ["SEED_JOINT_LIMITS_DEG", "TwoLinkArm"]
