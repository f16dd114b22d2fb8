"""Command line interface: ``knotshift demo`` and ``knotshift plan``.

``knotshift demo`` plans the built-in example paths (the paper's Fig. 2 triangle, a circle and a
random smooth 6-axis joint path) and prints a summary table. ``knotshift plan`` reads programmed
points from a CSV file, plans a time-optimal rest-to-rest motion through them and writes the
trajectory sampled on a fixed controller cycle as CSV.

Exit status: 0 on success, 1 for bad input (a file that cannot be read or parsed, or values the
planner rejects), 2 for a usage error (unknown option, missing argument). Every error is one line
on stderr, ``knotshift: error: <message>``.

Examples
--------
.. code-block:: console

    $ knotshift demo --out results/
    $ knotshift plan path.csv --vmax 0.5 --amax 2 --dt 0.004 -o trajectory.csv
    $ python -m knotshift plan joints.csv --vmax 1 1 2 2 3 3 --amax 5 -o - > trajectory.csv
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import IO, NoReturn

import numpy as np

from . import __version__, examples
from ._core import KnotshiftError
from ._plan import plan
from ._trajectory import Trajectory

PROG = "knotshift"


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
) -> None:
    """Write a sampled trajectory as CSV.

    The header is ``t,x0,..,x{d-1},v0,..,a0,..``, or ``t,name,..,v_name,..,a_name,..`` with
    axis ``names``. Values are written with Python's shortest round-trip representation, so
    reading the file back gives exactly the sampled floats.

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
    """
    d = pos.shape[1]
    if names is None:
        header = ["t", *(f"x{i}" for i in range(d)), *(f"v{i}" for i in range(d))]
        header += [f"a{i}" for i in range(d)]
    else:
        header = _output_header(names)
    out.write(",".join(header) + "\n")
    table = np.column_stack([t, pos, vel, acc])
    chunk = 4096
    for start in range(0, table.shape[0], chunk):
        rows = table[start : start + chunk].tolist()
        out.write("".join(",".join(map(repr, row)) + "\n" for row in rows))


def _write_output(path: str, traj: Trajectory, dt: float, names: Sequence[str] | None) -> int:
    """Sample ``traj`` at ``dt`` and write it to ``path`` (``"-"``: stdout); the row count."""
    t, pos, vel, acc = traj.sample(dt)
    if path == "-":
        write_samples(sys.stdout, t, pos, vel, acc, names)
        sys.stdout.flush()
        return t.size
    try:
        with open(path, "w", encoding="utf-8", newline="\n") as fh:
            write_samples(fh, t, pos, vel, acc, names)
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


def cmd_demo(args: argparse.Namespace) -> int:
    """``knotshift demo``: plan the example paths and print a summary table.

    Parameters
    ----------
    args : argparse.Namespace
        With ``out`` (directory or ``None``).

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
        traj = plan(pts, vmax, amax)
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
    print("per-axis bounds V [m/s, rad/s] and A [m/s^2, rad/s^2]; eta = 5 ms, eps = 1e-6")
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
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    """``knotshift plan``: plan through the points of a CSV file, write the samples as CSV.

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
    table = read_points(args.input)
    vmax = args.vmax[0] if len(args.vmax) == 1 else args.vmax
    amax = args.amax[0] if len(args.amax) == 1 else args.amax
    traj = plan(
        table.points,
        vmax,
        amax,
        eta=args.eta,
        eps=args.eps,
        remove_knots=args.remove_knots,
        tolerance=args.tolerance,
        norm=args.norm,
        max_sweeps=args.max_sweeps,
    )
    n = _write_output(args.output, traj, args.dt, table.names)
    s = traj.stats
    m, d = table.points.shape
    notes = ""
    if traj.merged_points:
        notes += f", {len(traj.merged_points)} repeated points merged"
    if not s.converged:
        notes += f", NOT converged (max_sweeps = {args.max_sweeps} reached)"
    dest = "stdout" if args.output == "-" else args.output
    print(
        f"{PROG}: {m} points, {d} axes: duration {s.duration:.6g} s (uniform start "
        f"{s.initial_duration:.6g} s, ratio {s.duration / s.initial_duration:.3f}), "
        f"{s.sweeps} sweeps, {s.knots_removed} knots removed{notes}; "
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
        help="plan the built-in examples and print a summary table",
        description="Plan the paper's Fig. 2 triangle (30 points, V = 0.5 m/s, A = 2 m/s^2 "
        "per axis), a circle and a random smooth 6-axis joint path, and print a summary.",
    )
    demo.add_argument(
        "--out",
        metavar="DIR",
        help="also write DIR/demo_triangle.csv, the triangle's trajectory sampled at 5 ms",
    )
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
    p.add_argument("input", metavar="IN", help="CSV file of programmed points ('-': stdin)")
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
        "--max-sweeps",
        metavar="N",
        type=int,
        default=1000,
        help="cap on the sweeps of the knot shift (default 1000)",
    )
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
