"""Command line interface: ``knotshift demo`` and ``knotshift plan``.

``knotshift demo`` plans the built-in example paths (the paper's Fig. 2 triangle, a circle and a
random smooth 6-axis joint path) and prints a summary table, then runs the paper's Fig. 2 end to
end for the two-joint arm (and draws it with ``--out``). ``knotshift plan`` reads programmed
points from a CSV file or a contour from G-code, plans a time-optimal rest-to-rest motion
through them (in the joint space of a two-joint arm with ``--arm``) and writes the trajectory
sampled on a fixed controller cycle as CSV (and a plot with ``--plot``). Both plan with
``--method interior-point`` (the default: problem (8) in all knot intervals jointly) or
``--method sweep`` (the paper's algorithm). Runs that take over a second show a progress bar on
stderr (on a terminal; ``KNOTSHIFT_PROGRESS=always|never``).

Exit status: 0 on success, 1 for bad input (a file that cannot be read or parsed, or values the
planner rejects), 2 for a usage error (unknown option, missing argument). Every error is one line
on stderr, ``knotshift: error: <message>``.

Examples
--------
.. code-block:: console

    $ knotshift demo --out results/
    $ knotshift plan --gcode part.nc --arm 1000 800 --vmax 2 --amax 8 --tolerance 0.05 \\
          -o part.csv --plot part.png
    $ knotshift plan path.csv --vmax 0.5 --amax 2 --dt 0.004 -o trajectory.csv
    $ python -m knotshift plan joints.csv --vmax 1 1 2 2 3 3 --amax 5 -o - > trajectory.csv
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import textwrap
import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any, NoReturn

import numpy as np

from . import __version__, examples
from ._core import KnotshiftError
from ._plan import plan
from ._trajectory import Trajectory
from .contour import Contour, Deviation, deviation
from .gcode import parse_gcode, read_gcode
from .kinematics import SEED_JOINT_LIMITS_DEG, TwoLinkArm

PROG = "knotshift"
#: The planning methods of ``--method`` (those of :func:`knotshift.plan`), the default first.
METHODS = ("interior-point", "sweep")


class InputError(Exception):
    """A file that cannot be read, or whose contents are not a table of points."""


class _UsageError(Exception):
    """Raised by the argument parser instead of exiting (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """An :class:`argparse.ArgumentParser` that raises instead of exiting on a usage error.

    The usage line still goes to stderr; :func:`main` prints the message and returns 2.
    """

    def error(self, message: str) -> NoReturn:
        """Print the usage line and raise :class:`_UsageError` with ``message``."""
        self.print_usage(sys.stderr)
        raise _UsageError(message)


# --------------------------------------------------------------------------------------------
# CSV input and output


@dataclass(frozen=True)
class PointTable:
    """Programmed points read from a CSV file.

    Attributes
    ----------
    points : numpy.ndarray
        Shape (M, d), finite float64.
    names : tuple of str or None
        The column names of the header line, or ``None`` if the file had none.
    lines : tuple of int
        The 1-based line number of each row of ``points`` in the file.
    """

    points: np.ndarray
    names: tuple[str, ...] | None
    lines: tuple[int, ...]


def _parse_float(text: str) -> float | None:
    """``float(text)``, or ``None`` if ``text`` is not a number."""
    try:
        return float(text)
    except ValueError:
        return None


def _separator_hint(field: str) -> str:
    """A hint for a field that looks like several values joined by the wrong separator."""
    if any(c in field for c in " \t;"):
        return " (values must be separated by commas, with '.' as the decimal point)"
    return ""


def _looks_like_numbers(field: str) -> bool:
    """Whether ``field`` is several numbers joined by blanks or semicolons (not a name)."""
    parts = field.replace(";", " ").split()
    return len(parts) > 1 and all(_parse_float(p.replace(",", ".")) is not None for p in parts)


def parse_points(lines: Sequence[str], source: str) -> PointTable:
    """Parse programmed points from the lines of a CSV file.

    One point per line, the coordinates separated by commas. Blank lines and lines whose first
    non-blank character is ``#`` are ignored. If the first remaining line consists of
    non-numeric fields only, it is a header naming the axes.

    Parameters
    ----------
    lines : sequence of str
        The file's lines (with or without line terminators).
    source : str
        The file's name, used in error messages.

    Returns
    -------
    PointTable
        The points, the header names (or ``None``) and the line number of each point.

    Raises
    ------
    InputError
        For an empty or malformed file: a field that is not a number, a NaN or infinite value,
        a line with the wrong number of columns, an empty or repeated column name. The message
        names the file, the line and the column.
    """
    names: tuple[str, ...] | None = None
    ncols: int | None = None
    first_line = 0
    rows: list[list[float]] = []
    numbers: list[int] = []
    for lineno, raw in enumerate(lines, start=1):
        text = raw.strip()
        if not text or text.startswith("#"):
            continue
        fields = [f.strip() for f in text.split(",")]
        where = f"{source}:{lineno}"
        if ncols is None:
            ncols, first_line = len(fields), lineno
            if all(_parse_float(f) is None for f in fields):
                for col, field in enumerate(fields, start=1):
                    if _looks_like_numbers(field):
                        raise InputError(
                            f"{where}: column {col}: {field!r} is not a number"
                            f"{_separator_hint(field)}"
                        )
                names = _header_names(fields, where)
                continue
        elif len(fields) != ncols:
            raise InputError(
                f"{where}: has {len(fields)} column{'s' if len(fields) != 1 else ''}, expected "
                f"{ncols} (as on line {first_line}): {_clip(text)}"
            )
        row = []
        for col, field in enumerate(fields, start=1):
            value = _parse_float(field)
            if value is None:
                shown = repr(field) if field else "an empty field"
                raise InputError(
                    f"{where}: column {col}: {shown} is not a number{_separator_hint(field)}"
                )
            if not math.isfinite(value):
                raise InputError(
                    f"{where}: column {col}: value {field!r} is not finite "
                    "(NaN and inf are not allowed)"
                )
            row.append(value)
        rows.append(row)
        numbers.append(lineno)
    if not rows:
        what = "only a header line" if names is not None else "no data lines"
        raise InputError(f"{source}: has {what}; expected one point per line, comma separated")
    points = np.array(rows, dtype=np.float64)
    return PointTable(points=points, names=names, lines=tuple(numbers))


def _header_names(fields: list[str], where: str) -> tuple[str, ...]:
    """Validate the header's column names (quotes around a name are dropped)."""
    names = []
    for col, field in enumerate(fields, start=1):
        name = field[1:-1].strip() if len(field) >= 2 and field[0] == field[-1] == '"' else field
        if not name:
            raise InputError(f"{where}: header column {col} is empty; every axis needs a name")
        names.append(name)
    out = _output_header(names)
    dup = sorted({n for n in out if out.count(n) > 1})
    if dup:
        raise InputError(
            f"{where}: header gives repeated output column name(s) {', '.join(dup)} "
            f"(the output has the columns {','.join(out)}); rename the axes"
        )
    return tuple(names)


def _clip(text: str, width: int = 60) -> str:
    return text if len(text) <= width else text[: width - 3] + "..."


def read_points(path: str) -> PointTable:
    """Read programmed points from a CSV file (``"-"``: standard input).

    Parameters
    ----------
    path : str
        The file's path, or ``"-"`` for standard input.

    Returns
    -------
    PointTable

    Raises
    ------
    InputError
        If the file cannot be opened or decoded, or its contents are malformed (see
        :func:`parse_points`).
    """
    if path == "-":
        return parse_points(sys.stdin.read().splitlines(), "<stdin>")
    try:
        with open(path, encoding="utf-8-sig") as fh:
            text = fh.read()
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise InputError(f"{path}: is a directory, expected a CSV file") from None
    except UnicodeDecodeError as exc:
        line = text_line_of_offset(path, exc.start)
        raise InputError(f"{path}:{line}: not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return parse_points(text.splitlines(), path)


def text_line_of_offset(path: str, offset: int) -> int:
    """The 1-based line number of byte ``offset`` of the file at ``path``."""
    try:
        with open(path, "rb") as fh:
            return fh.read(offset).count(b"\n") + 1
    except OSError:
        return 0


def _output_header(names: Sequence[str]) -> list[str]:
    return ["t", *names, *(f"v_{n}" for n in names), *(f"a_{n}" for n in names)]


def write_samples(
    out: IO[str],
    t: np.ndarray,
    pos: np.ndarray,
    vel: np.ndarray,
    acc: np.ndarray,
    names: Sequence[str] | None = None,
    extra: dict[str, np.ndarray] | None = None,
) -> None:
    """Write a sampled trajectory as CSV.

    The header is ``t,x0,..,x{d-1},v0,..,a0,..``, or ``t,name,..,v_name,..,a_name,..`` with
    axis ``names``, followed by the ``extra`` columns. Values are written with Python's shortest
    round-trip representation, so reading the file back gives exactly the sampled floats.

    Parameters
    ----------
    out : text file
        Where to write.
    t : numpy.ndarray, shape (n,)
        Sample times in seconds.
    pos, vel, acc : numpy.ndarray, shape (n, d)
        Position, velocity and acceleration at ``t``.
    names : sequence of str, optional
        Axis names; default ``x0, x1, ...`` for position and ``v0, ...``, ``a0, ...``.
    extra : dict of str to numpy.ndarray, optional
        More columns (name to values, one per sample), e.g. the working point of an arm.
    """
    d = pos.shape[1]
    if names is None:
        header = ["t", *(f"x{i}" for i in range(d)), *(f"v{i}" for i in range(d))]
        header += [f"a{i}" for i in range(d)]
    else:
        header = _output_header(names)
    extra = extra or {}
    header += list(extra)
    out.write(",".join(header) + "\n")
    table = np.column_stack([t, pos, vel, acc, *extra.values()])
    chunk = 4096
    for start in range(0, table.shape[0], chunk):
        rows = table[start : start + chunk].tolist()
        out.write("".join(",".join(map(repr, row)) + "\n" for row in rows))


def _write_output(
    path: str,
    traj: Trajectory,
    dt: float,
    names: Sequence[str] | None,
    arm: TwoLinkArm | None = None,
) -> int:
    """Sample ``traj`` at ``dt`` and write it to ``path`` (``"-"``: stdout); the row count.

    With ``arm``, the working point ``x, y`` and the path velocity are appended."""
    t, pos, vel, acc = traj.sample(dt)
    extra = None
    if arm is not None:
        xy, v_xy, _ = arm.motion(pos, vel, acc)
        extra = {"x": xy[:, 0], "y": xy[:, 1], "path_velocity": np.hypot(v_xy[:, 0], v_xy[:, 1])}
    if path == "-":
        write_samples(sys.stdout, t, pos, vel, acc, names, extra)
        sys.stdout.flush()
        return t.size
    try:
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            write_samples(fh, t, pos, vel, acc, names, extra)
    except OSError as exc:
        raise InputError(f"{path}: cannot write: {exc.strerror or exc}") from None
    return t.size


# --------------------------------------------------------------------------------------------
# Commands


def _worst(ratio: np.ndarray | float) -> float:
    return float(np.max(ratio))


def _demo_cases() -> list[tuple[str, np.ndarray]]:
    return [
        ("triangle", examples.triangle(30)),
        ("circle", examples.circle()),
        ("random_smooth", examples.random_smooth()),
    ]


def format_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """Plain text table: the first column left aligned, the others right aligned.

    Parameters
    ----------
    header : sequence of str
        Column titles.
    rows : sequence of sequence of str
        The cells, already formatted.

    Returns
    -------
    str
        The table, a rule under the header, no trailing newline.
    """
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]

    def line(cells: Sequence[str]) -> str:
        parts = [
            c.ljust(w) if i == 0 else c.rjust(w) for i, (c, w) in enumerate(zip(cells, widths))
        ]
        return "  ".join(parts).rstrip()

    rule = "  ".join("-" * w for w in widths)
    return "\n".join([line(header), rule, *(line(r) for r in rows)])


# --------------------------------------------------------------------------------------------
# The paper's Fig. 2: a triangle planned for the two-joint arm

#: Link lengths (m) of the arm assumed for Fig. 2 (the paper does not give them).
FIG2_ARM = (1.0, 0.8)
#: The triangle's corners (m): the example triangle (``knotshift.examples.triangle``) moved by
#: (-1.25, 0.25) m into the working area of that arm with the seed robot's joint limits.
FIG2_CORNERS = ((-0.70, 0.70), (-0.10, 0.80), (-0.50, 1.30))
#: Programmed points, as in the paper.
FIG2_POINTS = 30
#: Joint bounds: velocity (rad/s) and acceleration (rad/s^2), per joint.
FIG2_BOUNDS = (3.0, 10.0)
#: Contour tolerance of knot removal (m).
FIG2_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Fig2:
    """The Fig. 2 example, planned (see :func:`fig2_example`).

    Attributes
    ----------
    arm : TwoLinkArm
    contour : Contour
        The triangle (metres).
    points : numpy.ndarray, shape (30, 2)
        The programmed Cartesian points.
    joints : numpy.ndarray, shape (30, 2)
        Their joint angles (radians), the planner's input.
    trajectory : Trajectory
        The joint-space motion.
    deviation : Deviation
        Its contour error against the triangle.
    corner_times : tuple of float
        When the working point passes the second and the third corner (nearest approach).
    """

    arm: TwoLinkArm
    contour: Contour
    points: np.ndarray
    joints: np.ndarray
    trajectory: Trajectory
    deviation: Deviation
    corner_times: tuple[float, ...]


def corner_times(traj: Trajectory, corners: np.ndarray, arm: TwoLinkArm | None) -> list[float]:
    """The time at which the working point of ``traj`` comes nearest to each corner.

    Dense samples (20,000 over the motion) refined by a parabola through the nearest three.
    """
    t = np.linspace(0.0, traj.duration, 20_001)
    pos, _, _ = traj.cartesian(t, arm)
    out = []
    for c in np.asarray(corners, dtype=np.float64):
        d = np.hypot(pos[:, 0] - c[0], pos[:, 1] - c[1])
        i = int(np.clip(np.argmin(d), 1, t.size - 2))
        den = d[i - 1] - 2 * d[i] + d[i + 1]
        shift = 0.5 * (d[i - 1] - d[i + 1]) / den if den > 0 else 0.0
        out.append(float(t[i] + float(np.clip(shift, -1, 1)) * (t[1] - t[0])))
    return out


def fig2_example(method: str = METHODS[0]) -> Fig2:
    """Plan the paper's Fig. 2: the triangle :data:`FIG2_CORNERS` programmed with 30 points
    (equidistant, corners included), transformed to the joint space of the arm
    :data:`FIG2_ARM` with the seed robot's joint limits, planned under :data:`FIG2_BOUNDS` per
    joint with the contour tolerance :data:`FIG2_TOLERANCE` measured in Cartesian units.

    Parameters
    ----------
    method : {"interior-point", "sweep"}, default "interior-point"
        The planning method (see :func:`knotshift.plan`).

    Returns
    -------
    Fig2
    """
    arm = TwoLinkArm(*FIG2_ARM)
    contour = Contour.polygon(FIG2_CORNERS)
    points = contour.sample(FIG2_POINTS)
    joints = arm.inverse(points)
    vmax, amax = FIG2_BOUNDS
    traj = plan(joints, vmax, amax, tolerance=FIG2_TOLERANCE, arm=arm, method=method)
    dev = deviation(traj, contour, arm)
    times = corner_times(traj, np.array(FIG2_CORNERS[1:]), arm)
    return Fig2(arm, contour, points, joints, traj, dev, tuple(times))


def fig2_table(ex: Fig2) -> str:
    """The summary table of the Fig. 2 example."""
    traj, s = ex.trajectory, ex.trajectory.stats
    worst_a = traj.max_acceleration() / traj.amax
    header = [
        "case", "T uniform [s]", "T planned [s]", "ratio", "sweeps", "removed",
        "max|a1|/A1", "max|a2|/A2", "max|v|/V", "contour dev [mm]",
    ]  # fmt: skip
    row = [
        "fig2_arm",
        f"{s.initial_duration:.4f}",
        f"{s.duration:.4f}",
        f"{s.duration / s.initial_duration:.3f}",
        str(s.sweeps) + ("" if s.converged else "*"),
        str(s.knots_removed),
        f"{worst_a[0]:.6f}",
        f"{worst_a[1]:.6f}",
        f"{_worst(traj.max_velocity() / traj.vmax):.6f}",
        f"{ex.deviation.hausdorff * 1e3:.3f}",
    ]
    return format_table(header, [row])


def write_fig2_png(ex: Fig2, path: Path) -> Path:
    """Draw the three panels of Fig. 2 into ``path`` (needs matplotlib)."""
    from . import plotting

    traj = ex.trajectory
    t = traj.times(traj.duration / 2000.0)
    phi = traj(t)
    xy, vel, _ = ex.arm.motion(phi, traj(t, 1), traj(t, 2))
    fig = plotting.fig2_figure(
        programmed_xy=ex.points,
        executed_xy=xy,
        programmed_phi=ex.joints,
        executed_phi=phi,
        t=t,
        speed=np.hypot(vel[:, 0], vel[:, 1]),
        corner_times=ex.corner_times,
        arm=ex.arm,
        contour_xy=ex.contour.point(np.linspace(0.0, ex.contour.length, 400)),
        corners=np.array(FIG2_CORNERS),
        title=(
            f"Fig. 2: triangle with {FIG2_POINTS} programmed points, two-joint arm "
            f"l1 = {FIG2_ARM[0]:g} m, l2 = {FIG2_ARM[1]:g} m; duration {traj.duration:.3f} s, "
            f"contour error {ex.deviation.hausdorff * 1e3:.3f} mm"
        ),
    )
    return plotting.save(fig, path)


def _say(text: str) -> None:
    """Print a paragraph wrapped to 100 columns."""
    print(textwrap.fill(text, width=100))


def _print_fig2(ex: Fig2) -> None:
    vmax, amax = FIG2_BOUNDS
    (a1, b1), (a2, b2) = SEED_JOINT_LIMITS_DEG
    corners = ", ".join(f"({x:g}, {y:g})" for x, y in FIG2_CORNERS)
    _say(
        f"Fig. 2 (section 3): the triangle {corners} m programmed with {FIG2_POINTS} points, "
        f"transformed to the joint space of the two-joint arm l1 = {FIG2_ARM[0]:g} m, "
        f"l2 = {FIG2_ARM[1]:g} m (joint limits {a1:g}..{b1:g} deg, {a2:g}..{b2:g} deg) and "
        f"planned there: V = {vmax:g} rad/s, A = {amax:g} rad/s^2 per joint, eta = 5 ms, "
        f"contour tolerance {FIG2_TOLERANCE * 1e3:g} mm."
    )
    print()
    print(fig2_table(ex))
    print()
    dev = ex.deviation
    _, speed = ex.trajectory.path_velocity(ex.arm)
    times = " and ".join(f"{tc:.3f} s" for tc in ex.corner_times)
    _say(
        f"path velocity: peak {float(np.max(speed)):.3f} m/s; the corners are passed at "
        f"t = {times} (of {ex.trajectory.duration:.3f} s)."
    )
    _say(
        f"contour dev = Hausdorff distance between the executed and the programmed triangle: "
        f"{dev.hausdorff * 1e3:.3f} mm (a corner cut; the farthest executed point is "
        f"{dev.path_to_contour * 1e3:.3f} mm from the triangle), certified to "
        f"{dev.atol * 1e6:.1e} um."
    )


# --------------------------------------------------------------------------------------------
# Progress on stderr

#: Seconds before the progress bar appears (inputs that take longer get one).
PROGRESS_DELAY = 1.0


class Progress:
    """A progress bar of stages on stderr, drawn only once the work has taken
    :data:`PROGRESS_DELAY` seconds, and only on a terminal (environment variable
    ``KNOTSHIFT_PROGRESS``: ``always``, ``never`` or ``auto``, the default).

    Parameters
    ----------
    stages : sequence of str
        The stages' names, in order; :meth:`advance` moves to the next.
    stream : text file, optional
        Default ``sys.stderr``.
    """

    WIDTH = 24

    def __init__(self, stages: Sequence[str], stream: IO[str] | None = None) -> None:
        self.stream = sys.stderr if stream is None else stream
        mode = os.environ.get("KNOTSHIFT_PROGRESS", "auto").strip().lower()
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.enabled = mode == "always" or (mode == "auto" and tty)
        self.stages = list(stages)
        self.index = 0
        self.started = time.monotonic()
        self.drawn = False
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        if self.enabled:
            self._thread = threading.Thread(target=self._run, daemon=True)
            self._thread.start()

    def advance(self) -> None:
        """The current stage is done; start the next."""
        with self._lock:
            self.index = min(self.index + 1, len(self.stages))
        if self.drawn:
            self._draw()

    def _run(self) -> None:
        while not self._stop.wait(0.1):
            if time.monotonic() - self.started >= PROGRESS_DELAY:
                self._draw()

    def _draw(self, final: bool = False) -> None:
        with self._lock:
            n = len(self.stages)
            done = n if final else self.index
            filled = round(self.WIDTH * done / max(n, 1))
            name = "done" if done >= n else self.stages[done]
            elapsed = time.monotonic() - self.started
            line = (
                f"\r{PROG}: [{'#' * filled}{'.' * (self.WIDTH - filled)}] "
                f"{min(done + 1, n)}/{n} {name} {elapsed:.1f} s"
            )
            self.stream.write(line.ljust(72))
            self.stream.flush()
            self.drawn = True

    def close(self) -> None:
        """Stop drawing; finish the bar's line if one was drawn."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join()
        if self.drawn:
            self._draw(final=True)
            self.stream.write("\n")
            self.stream.flush()

    def __enter__(self) -> Progress:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def cmd_demo(args: argparse.Namespace) -> int:
    """``knotshift demo``: plan the example paths and print a summary table.

    Parameters
    ----------
    args : argparse.Namespace
        With ``out`` (directory or ``None``) and ``method``.

    Returns
    -------
    int
        Exit status 0.
    """
    header = [
        "path", "points", "dim", "V", "A", "T uniform [s]", "T planned [s]", "ratio",
        "sweeps", "removed", "max|v|/V", "max|a|/A", "time [ms]",
    ]  # fmt: skip
    rows = []
    triangle: Trajectory | None = None
    for name, pts in _demo_cases():
        vmax, amax = examples.DEFAULT_BOUNDS[name]
        traj = plan(pts, vmax, amax, method=args.method)
        s = traj.stats
        rows.append(
            [
                name,
                str(pts.shape[0]),
                str(pts.shape[1]),
                f"{vmax:g}",
                f"{amax:g}",
                f"{s.initial_duration:.4f}",
                f"{s.duration:.4f}",
                f"{s.duration / s.initial_duration:.3f}",
                str(s.sweeps) + ("" if s.converged else "*"),
                str(s.knots_removed),
                f"{_worst(traj.max_velocity() / traj.vmax):.6f}",
                f"{_worst(traj.max_acceleration() / traj.amax):.6f}",
                f"{s.wall_time * 1e3:.3f}",
            ]
        )
        if name == "triangle":
            triangle = traj
    print(f"{PROG} {__version__} demo: rest-to-rest cubic B-spline plans (Hoffmann & Sauer 2006)")
    print(
        "per-axis bounds V [m/s, rad/s] and A [m/s^2, rad/s^2]; eta = 5 ms, eps = 1e-6; "
        f"method {args.method}"
    )
    print()
    print(format_table(header, rows))
    print()
    print(
        "ratio = T planned / T uniform (uniformly stretched knots); max|v|/V, max|a|/A: exact "
        "maxima over the motion, worst axis."
    )
    if any(r[8].endswith("*") for r in rows):
        print("* max_sweeps reached before convergence")
    if args.out is not None and triangle is not None:
        out_dir = Path(args.out)
        try:
            out_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(f"{out_dir}: cannot create directory: {exc.strerror or exc}") from None
        path = out_dir / "demo_triangle.csv"
        n = _write_output(str(path), triangle, 0.005, None)
        print(f"wrote {path} ({n} samples of the triangle at dt = 0.005 s)")
    print()
    ex = fig2_example(args.method)
    _print_fig2(ex)
    if args.out is not None:
        csv_path = out_dir / "demo_fig2.csv"
        n = _write_output(str(csv_path), ex.trajectory, 0.005, ("phi1", "phi2"), ex.arm)
        print(f"wrote {csv_path} ({n} samples of the arm's motion at dt = 0.005 s)")
        png_path = out_dir / "demo_fig2.png"
        try:
            write_fig2_png(ex, png_path)
        except ImportError as exc:
            print(f"not drawn: {png_path} ({exc})")
        else:
            print(f"wrote {png_path} (the three panels of Fig. 2)")
    return 0


def _read_input(args: argparse.Namespace) -> tuple[np.ndarray, tuple[str, ...] | None, Any]:
    """The programmed points, their names and where each came from (a CSV table, or the
    G-code program and the arc lengths of the samples)."""
    if args.gcode is not None:
        if args.gcode == "-":
            prog = parse_gcode(sys.stdin.read(), "<stdin>")
        else:
            prog = read_gcode(args.gcode)
        s = prog.contour.sample_s(
            tolerance=args.chord, adaptive=args.adaptive, max_spacing=args.spacing
        )
        points = prog.contour.sample(
            tolerance=args.chord, adaptive=args.adaptive, max_spacing=args.spacing
        )
        return points, ("x", "y"), (prog, s)
    table = read_points(args.input)
    return table.points, table.names, table


def _where(args: argparse.Namespace, origin: Any, index: int) -> str:
    """``file:line`` of programmed point ``index``."""
    if args.gcode is not None:
        prog, s = origin
        contour = prog.contour
        k = int(np.clip(np.searchsorted(contour.breaks, s[index], side="right") - 1, 0, None))
        el = contour.elements[min(k, len(contour.elements) - 1)]
        return f"{prog.source}:{el.source}"
    return f"{args.input if args.input != '-' else '<stdin>'}:{origin.lines[index]}"


def cmd_plan(args: argparse.Namespace) -> int:
    """``knotshift plan``: plan through the points of a CSV or G-code file, write the samples as
    CSV (and a plot).

    Parameters
    ----------
    args : argparse.Namespace
        The parsed options of the ``plan`` subcommand.

    Returns
    -------
    int
        Exit status 0.

    Raises
    ------
    InputError, KnotshiftError
        For an unreadable or malformed file, or values the planner rejects.
    """
    if (args.input is None) == (args.gcode is None):
        raise _UsageError("plan: give the points either as IN (CSV) or with --gcode FILE")
    if args.joint_limits is not None and args.arm is None:
        raise _UsageError("plan: --joint-limits needs --arm L1 L2")
    if args.plot is not None:
        from . import plotting

        try:
            plotting.require_matplotlib()
        except ImportError as exc:
            raise InputError(f"--plot {args.plot}: {exc}") from None
    arm = None
    if args.arm is not None:
        limits = SEED_JOINT_LIMITS_DEG
        if args.joint_limits is not None:
            lim = args.joint_limits
            limits = ((lim[0], lim[1]), (lim[2], lim[3]))
        arm = TwoLinkArm(args.arm[0], args.arm[1], limits, degrees=True)
    stages = ["reading"] + (["inverse kinematics"] if arm else []) + ["planning", "writing"]
    with_contour = args.gcode is not None or arm is not None
    stages += (["contour error"] if with_contour else []) + (["plotting"] if args.plot else [])
    with Progress(stages) as progress:
        points, names, origin = _read_input(args)
        progress.advance()
        plan_points = points
        if arm is not None:
            if points.shape[1] != 2:
                raise InputError(
                    f"--arm: the points must be Cartesian (x, y), 2 columns; got {points.shape[1]}"
                )
            inside = arm.contains(points)
            if not np.all(inside):
                bad = int(np.argmin(inside))
                try:
                    arm.inverse(points[bad])
                except KnotshiftError as exc:
                    reason = str(exc).split(": ", 1)[-1]
                    raise InputError(
                        f"{_where(args, origin, bad)}: point ({float(points[bad, 0])!r}, "
                        f"{float(points[bad, 1])!r}) is outside the working area of the arm: "
                        f"{reason}"
                    ) from None
            plan_points = arm.inverse(points)
            names = ("phi1", "phi2")
            progress.advance()
        vmax = args.vmax[0] if len(args.vmax) == 1 else args.vmax
        amax = args.amax[0] if len(args.amax) == 1 else args.amax
        jmax = None
        if args.jmax is not None:
            jmax = args.jmax[0] if len(args.jmax) == 1 else args.jmax
        traj = plan(
            plan_points,
            vmax,
            amax,
            eta=args.eta,
            eps=args.eps,
            remove_knots=args.remove_knots,
            tolerance=args.tolerance,
            norm=args.norm,
            max_sweeps=args.max_sweeps,
            arm=arm,
            method=args.method,
            jmax=jmax,
            exact_velocity=args.exact_velocity,
            decimate=args.decimate,
            multistart=args.multistart,
        )
        progress.advance()
        n = _write_output(args.output, traj, args.dt, names, arm)
        progress.advance()
        error = None
        if with_contour:
            contour = origin[0].contour if args.gcode is not None else Contour.polyline(points)
            error = deviation(traj, contour, arm).hausdorff
            progress.advance()
        if args.plot is not None:
            from . import plotting

            try:
                plotting.save(plotting.trajectory_figure(traj, arm), args.plot)
            except OSError as exc:
                raise InputError(f"{args.plot}: cannot write: {exc.strerror or exc}") from None
            progress.advance()
    s = traj.stats
    m, d = points.shape
    notes = ""
    if traj.merged_points:
        notes += f", {len(traj.merged_points)} repeated points merged"
    if not s.converged:
        notes += f", NOT converged (max_sweeps = {args.max_sweeps} reached)"
    if error is not None:
        notes += f", contour error {error:.6g}"
    if args.plot is not None:
        notes += f", plot -> {args.plot}"
    dest = "stdout" if args.output == "-" else args.output
    what = f"{m} points, {d} axes" if arm is None else f"{m} points, joint space of {arm!r}"
    steps = f"{s.newton_steps} Newton steps, " if args.method == "interior-point" else ""
    print(
        f"{PROG}: {what}: duration {s.duration:.6g} s (uniform start "
        f"{s.initial_duration:.6g} s, ratio {s.duration / s.initial_duration:.3f}), "
        f"method {args.method}: {steps}{s.sweeps} sweeps, {s.knots_removed} knots removed"
        f"{notes}; "
        f"{n} samples at dt = {args.dt:g} s -> {dest}",
        file=sys.stderr,
    )
    return 0


# --------------------------------------------------------------------------------------------
# Parser and entry point


def _bound_value(text: str) -> float:
    """Parse one ``--vmax``/``--amax`` value (argparse type), with a hint for a misplaced IN."""
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r} is not a number (if it is the input file, put it before --vmax/--amax "
            "or after --)"
        ) from None


def _add_method(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--method",
        choices=METHODS,
        default=METHODS[0],
        help="interior-point (default): problem (8) solved jointly in all knot intervals by a "
        "barrier method, never longer than the sweep; sweep: the paper's algorithm, one "
        "interval at a time by bisection, with knot removal",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``knotshift`` command.

    Returns
    -------
    argparse.ArgumentParser
        With the subcommands ``demo`` and ``plan``; a usage error raises an internal exception
        that :func:`main` turns into exit status 2.
    """
    parser = _Parser(
        prog=PROG,
        description="Time-optimal rest-to-rest C2 motion along a prescribed path: a cubic "
        "B-spline through the programmed points with its knots shifted until the velocity "
        "and acceleration bounds bind (Hoffmann & Sauer 2006).",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)

    demo = sub.add_parser(
        "demo",
        help="plan the built-in examples and the paper's Fig. 2, print summary tables",
        description="Plan the paper's Fig. 2 triangle (30 points, V = 0.5 m/s, A = 2 m/s^2 "
        "per axis), a circle and a random smooth 6-axis joint path, and print a summary; then "
        "the Fig. 2 example end to end: a triangle in the working area of the two-joint arm "
        "(l1 = 1 m, l2 = 0.8 m, the seed robot's joint limits), transformed to joint angles, "
        "planned under joint bounds, with its contour error.",
    )
    demo.add_argument(
        "--out",
        metavar="DIR",
        help="also write DIR/demo_triangle.csv (the triangle's trajectory sampled at 5 ms), "
        "DIR/demo_fig2.csv (the arm's motion: joints, working point, path velocity) and "
        "DIR/demo_fig2.png (the three panels of Fig. 2; needs matplotlib)",
    )
    _add_method(demo)
    demo.set_defaults(func=cmd_demo)

    p = sub.add_parser(
        "plan",
        help="plan a motion through the points of a CSV file",
        description="Read programmed points from IN (one point per line, comma separated; an "
        "optional header line of axis names; blank lines and lines starting with # ignored), "
        "plan a rest-to-rest motion and write it sampled at cycle DT as CSV with the columns "
        "t, positions, velocities, accelerations. A one-line summary goes to stderr.",
        epilog="example: knotshift plan path.csv --vmax 0.5 --amax 2 -o trajectory.csv",
    )
    p.add_argument(
        "input",
        metavar="IN",
        nargs="?",
        default=None,
        help="CSV file of programmed points ('-': stdin); or use --gcode",
    )
    p.add_argument(
        "--gcode",
        metavar="FILE",
        default=None,
        help="read the contour from a G-code file instead (XY plane: G0-G3, G17, G20/G21, "
        "G90/G91; millimetres) and sample it (--chord, --spacing, --adaptive)",
    )
    p.add_argument(
        "--arm",
        metavar=("L1", "L2"),
        type=float,
        nargs=2,
        default=None,
        help="plan in the joint space of a two-joint arm with these link lengths (units of "
        "the points: millimetres for G-code): the points are Cartesian, --vmax/--amax are joint "
        "bounds in rad/s and rad/s^2, --tolerance stays Cartesian; the output has the joint "
        "angles phi1, phi2 and the working point x, y and its path velocity",
    )
    p.add_argument(
        "--joint-limits",
        metavar=("LO1", "HI1", "LO2", "HI2"),
        type=float,
        nargs=4,
        default=None,
        help="joint limits of --arm in degrees (default: the seed robot's 25 106 48 150)",
    )
    p.add_argument(
        "--chord",
        metavar="TOL",
        type=float,
        default=0.01,
        help="G-code sampling: chord tolerance on arcs by bound (4), units of the contour "
        "(default 0.01)",
    )
    p.add_argument(
        "--spacing",
        metavar="H",
        type=float,
        default=1.0,
        help="G-code sampling: largest spacing of the programmed points (default 1.0)",
    )
    p.add_argument(
        "--adaptive",
        action="store_true",
        help="G-code sampling: curvature-adaptive (denser on tight arcs) instead of equidistant",
    )
    p.add_argument(
        "--plot",
        metavar="FILE.png",
        default=None,
        help="also draw velocity and acceleration per axis against their bounds and the path "
        "velocity (needs matplotlib: pip install 'knotshift[plot]')",
    )
    p.add_argument(
        "-o",
        "--output",
        metavar="OUT",
        required=True,
        help="CSV file for the sampled trajectory ('-': stdout)",
    )
    p.add_argument(
        "--vmax",
        metavar="V",
        type=_bound_value,
        nargs="+",
        required=True,
        help="velocity bound: one value for every axis or one per axis (a single value with "
        "--norm euclidean), units of IN per second",
    )
    p.add_argument(
        "--amax",
        metavar="A",
        type=_bound_value,
        nargs="+",
        required=True,
        help="acceleration bound, like --vmax, units of IN per second^2",
    )
    p.add_argument(
        "--jmax",
        metavar="J",
        type=_bound_value,
        nargs="+",
        default=None,
        help="jerk bound, like --vmax, units of IN per second^3 (default: none); exact, the "
        "jerk is constant on each knot span",
    )
    p.add_argument(
        "--exact-velocity",
        action="store_true",
        help="bound the velocity by its exact maximum on each knot span instead of the "
        "paper's control polygon (shorter motions on sparse points, several times the "
        "planning time)",
    )
    p.add_argument(
        "--dt", type=float, default=0.005, help="output cycle time in seconds (default 0.005)"
    )
    p.add_argument(
        "--eta",
        type=float,
        default=0.005,
        help="floor on every knot interval in seconds, the controller's reaction time "
        "(default 0.005)",
    )
    p.add_argument(
        "--eps",
        type=float,
        default=1e-6,
        help="relative tolerance of a binding constraint (default 1e-6)",
    )
    p.add_argument(
        "--norm",
        choices=("axis", "euclidean"),
        default="axis",
        help="bounds per axis (joint limits, default) or on the Euclidean norm (a Cartesian "
        "tool limit)",
    )
    p.add_argument(
        "--tolerance",
        metavar="TOL",
        type=float,
        default=None,
        help="largest distance (units of IN) a knot removal may put the curve from the "
        "programmed polyline (default: not checked)",
    )
    p.add_argument(
        "--no-remove-knots",
        dest="remove_knots",
        action="store_false",
        help="do not remove knots where an interval reaches eta",
    )
    p.add_argument(
        "--no-decimate",
        dest="decimate",
        action="store_false",
        help="keep to single knot removals: do not halve long runs of intervals at eta on "
        "dense points (the default does, without --tolerance; the curve moves with the "
        "dropped points)",
    )
    p.add_argument(
        "--multistart",
        action="store_true",
        help="also run the interior-point method from the sweep method's result and keep the "
        "shorter motion (never longer; about 1.6x the planning time; pays on noisy points "
        "with knot removal)",
    )
    p.add_argument(
        "--max-sweeps",
        metavar="N",
        type=int,
        default=1000,
        help="cap on the sweeps of the knot shift (default 1000)",
    )
    _add_method(p)
    p.set_defaults(func=cmd_plan)
    return parser


def _error(message: str) -> None:
    print(f"{PROG}: error: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """Run the ``knotshift`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 success, 1 bad input (file or values), 2 usage error.
    """
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as exc:
        _error(str(exc))
        return 2
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else 0
    try:
        return int(args.func(args))
    except _UsageError as exc:
        _error(str(exc))
        return 2
    except (InputError, KnotshiftError) as exc:
        _error(str(exc))
        return 1
    except BrokenPipeError:
        # The reader of stdout went away (e.g. ``| head``): stop quietly.
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return 1
    except KeyboardInterrupt:
        _error("interrupted")
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
