"""Figures of planned motions (matplotlib, an optional extra: ``pip install knotshift[plot]``).

matplotlib is imported only when a figure is drawn; without it, :func:`require_matplotlib`
raises an :class:`ImportError` that says how to install it. Figures are built with
:class:`matplotlib.figure.Figure` directly (no pyplot state, no display needed).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from ._trajectory import Trajectory
    from .kinematics import TwoLinkArm

#: What to do without matplotlib.
INSTALL_HINT = (
    "plotting needs matplotlib: pip install 'knotshift[plot]' (or pip install matplotlib)"
)


def require_matplotlib() -> None:
    """Raise :class:`ImportError` with :data:`INSTALL_HINT` if matplotlib cannot be imported."""
    try:
        import matplotlib  # noqa: F401
        from matplotlib.figure import Figure  # noqa: F401
    except ImportError as exc:
        raise ImportError(INSTALL_HINT) from exc


def _figure(width: float, height: float) -> Figure:
    require_matplotlib()
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def save(fig: Figure, path: str | Path, dpi: int = 120) -> Path:
    """Write ``fig`` to ``path`` (the format from the extension, e.g. ``.png``).

    Returns
    -------
    pathlib.Path
    """
    out = Path(path)
    fig.savefig(out, dpi=dpi)
    return out


def fig2_figure(
    *,
    programmed_xy: np.ndarray,
    executed_xy: np.ndarray,
    programmed_phi: np.ndarray,
    executed_phi: np.ndarray,
    t: np.ndarray,
    speed: np.ndarray,
    corner_times: Sequence[float] = (),
    arm: TwoLinkArm | None = None,
    contour_xy: np.ndarray | None = None,
    corners: np.ndarray | None = None,
    title: str | None = None,
) -> Figure:
    """The three panels of the paper's Fig. 2.

    Upper left: the programmed points and the executed path in Cartesian coordinates (with the
    arm's working area and its start pose); upper right: the same in machine coordinates (joint
    angles, degrees); bottom: the path velocity over time, the contour's corners marked.

    Parameters
    ----------
    programmed_xy, executed_xy : numpy.ndarray, shape (M, 2) and (n, 2)
        Programmed points and the sampled executed working-point path.
    programmed_phi, executed_phi : numpy.ndarray, shape (M, 2) and (n, 2)
        The same in joint angles (radians).
    t, speed : numpy.ndarray, shape (n,)
        Times and path velocity.
    corner_times : sequence of float
        Times at which the path passes the contour's corners.
    arm : TwoLinkArm, optional
        Draws the working area and the arm at the start.
    contour_xy : numpy.ndarray, optional
        A dense polyline of the programmed contour.
    corners : numpy.ndarray, shape (k, 2), optional
        The contour's corners, numbered from 1 in the Cartesian panel (corner 1 is the start;
        ``corner_times`` belong to corners 2, 3, ...).
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _figure(11.0, 8.0)
    grid = fig.add_gridspec(2, 2, height_ratios=[1.15, 1.0])
    ax_xy = fig.add_subplot(grid[0, 0])
    ax_phi = fig.add_subplot(grid[0, 1])
    ax_v = fig.add_subplot(grid[1, :])
    if arm is not None:
        area = arm.working_area(120)
        ax_xy.fill(area[:, 0], area[:, 1], color="0.93", zorder=0, label="working area")
        ax_xy.plot(area[:, 0], area[:, 1], color="0.7", lw=0.8, zorder=0)
        phi0 = programmed_phi[0]
        elbow = arm.l1 * np.array([np.cos(phi0[0]), np.sin(phi0[0])])
        wp = arm.forward(phi0)
        ax_xy.plot(
            [0.0, elbow[0], wp[0]],
            [0.0, elbow[1], wp[1]],
            "-o",
            color="0.45",
            lw=2.0,
            ms=4,
            label="arm at the start",
            zorder=1,
        )
    if contour_xy is not None:
        ax_xy.plot(contour_xy[:, 0], contour_xy[:, 1], color="0.55", lw=0.8, ls="--", zorder=2)
    ax_xy.plot(executed_xy[:, 0], executed_xy[:, 1], color="C0", lw=1.6, label="executed", zorder=3)
    ax_xy.plot(
        programmed_xy[:, 0],
        programmed_xy[:, 1],
        "o",
        color="C3",
        ms=3.5,
        mfc="none",
        label=f"programmed ({len(programmed_xy)} points)",
        zorder=4,
    )
    if corners is not None:
        mid = np.mean(corners, axis=0)
        for k, c in enumerate(np.asarray(corners, dtype=np.float64)):
            away = c - mid
            away = away / max(float(np.hypot(*away)), 1e-300)
            label = "1 (start, end)" if k == 0 else str(k + 1)
            ax_xy.annotate(
                label,
                tuple(c),
                xytext=tuple(12 * away),
                textcoords="offset points",
                ha="center",
                va="center",
                color="C3",
                fontsize="small",
            )
    ax_xy.set_aspect("equal", adjustable="datalim")
    ax_xy.set_xlabel("x [m]")
    ax_xy.set_ylabel("y [m]")
    ax_xy.set_title("Cartesian coordinates")
    ax_xy.legend(loc="best", fontsize="small")
    ax_xy.grid(True, lw=0.3)

    deg_p, deg_e = np.degrees(programmed_phi), np.degrees(executed_phi)
    ax_phi.plot(deg_e[:, 0], deg_e[:, 1], color="C0", lw=1.6, label="executed")
    ax_phi.plot(deg_p[:, 0], deg_p[:, 1], "o", color="C3", ms=3.5, mfc="none", label="programmed")
    ax_phi.set_xlabel("phi1 [deg]")
    ax_phi.set_ylabel("phi2 [deg]")
    ax_phi.set_title("machine coordinates (joint angles)")
    ax_phi.legend(loc="best", fontsize="small")
    ax_phi.grid(True, lw=0.3)

    ax_v.plot(t, speed, color="C0", lw=1.6)
    for k, tc in enumerate(corner_times):
        ax_v.axvline(tc, color="C3", lw=0.9, ls="--")
        ax_v.annotate(
            f"corner {k + 2}\nt = {tc:.2f} s",
            (tc, float(np.max(speed)) * 0.05),
            xytext=(4, 0),
            textcoords="offset points",
            color="C3",
            fontsize="small",
        )
    ax_v.set_xlim(float(t[0]), float(t[-1]))
    ax_v.set_ylim(0.0, float(np.max(speed)) * 1.08)
    ax_v.set_xlabel("t [s]")
    ax_v.set_ylabel("path velocity [m/s]")
    ax_v.set_title("computed path velocity of the motion")
    ax_v.grid(True, lw=0.3)
    if title:
        fig.suptitle(title)
    return fig


def trajectory_figure(
    traj: Trajectory, arm: TwoLinkArm | None = None, dt: float | None = None
) -> Figure:
    """Velocity and acceleration per axis against their bounds, and the path velocity.

    Parameters
    ----------
    traj : Trajectory
    arm : TwoLinkArm, optional
        For a joint-space motion, the arm whose working point's speed is the path velocity;
        default ``traj.arm``. Without one, the path velocity is the Euclidean norm of the
        velocity (shown for planar motions only).
    dt : float, optional
        Sample spacing, default ``duration / 2000``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    arm = traj.arm if arm is None else arm
    t = traj.times(dt if dt is not None else traj.duration / 2000.0)
    vel, acc = traj(t, 1), traj(t, 2)
    show_path = arm is not None or traj.dim == 2
    rows = 3 if show_path else 2
    fig = _figure(10.0, 2.6 * rows + 0.6)
    axes = [fig.add_subplot(rows, 1, k + 1) for k in range(rows)]
    names = ["phi1", "phi2"] if arm is not None else [f"x{i}" for i in range(traj.dim)]
    for ax, data, bound, what in (
        (axes[0], vel, traj.vmax, "velocity"),
        (axes[1], acc, traj.amax, "acceleration"),
    ):
        if traj.norm == "euclidean":
            ax.plot(t, np.linalg.norm(data, axis=1), color="C0", label=f"|{what}|")
            if bound is not None:
                ax.axhline(float(bound[0]), color="C0", ls="--", lw=0.9, label="bound")
        else:
            for i in range(traj.dim):
                ax.plot(t, data[:, i], color=f"C{i}", lw=1.2, label=names[i])
                if bound is not None:
                    for sign in (1.0, -1.0):
                        ax.axhline(sign * float(bound[i]), color=f"C{i}", ls="--", lw=0.8)
        ax.set_ylabel(what)
        ax.grid(True, lw=0.3)
        ax.legend(loc="upper right", fontsize="small", ncol=min(traj.dim, 6))
        ax.set_title(f"{what} per axis (dashed: bounds)")
    if show_path:
        _, speed = traj.path_velocity(arm, t)
        axes[2].plot(t, speed, color="C0")
        axes[2].set_ylabel("path velocity")
        axes[2].set_title(
            "path velocity of the working point" if arm is not None else "path velocity |v|"
        )
        axes[2].grid(True, lw=0.3)
    axes[-1].set_xlabel("t [s]")
    return fig


__all__ = ["INSTALL_HINT", "fig2_figure", "require_matplotlib", "save", "trajectory_figure"]
