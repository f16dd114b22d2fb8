"""Planning time of the Rust core against the NumPy reference, on the named example paths.

For each path of ``knotshift.examples`` (with its ``DEFAULT_BOUNDS``) this times
``knotshift.plan`` (the Rust core through its Python binding) and ``knotshift.reference.plan``
(the plain-NumPy specification) in the same process on the same points, and prints the median
wall times, their ratio, both planned durations with their relative difference, and the sweeps
and knots removed. Nothing is written unless ``--markdown FILE`` is given.

Run from the repository root::

    PYTHONPATH=python python benches/bench_vs_reference.py [--quick] [--markdown FILE]

or, with the package installed, ``python benches/bench_vs_reference.py``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import textwrap
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

try:
    import knotshift
    from knotshift import examples, reference
except ImportError as exc:  # pragma: no cover - a usage hint, not a code path
    sys.exit(
        f"cannot import knotshift ({exc}); run from the repository root with "
        "PYTHONPATH=python, or install the package"
    )

#: Relative difference of the planned durations below which the two planners agree.
AGREE_RTOL = 1e-9

#: (label, path name in DEFAULT_BOUNDS, generator of the points).
PATHS: list[tuple[str, str, Callable[[], np.ndarray]]] = [
    ("triangle (Fig. 2)", "triangle", lambda: examples.triangle(30)),
    ("circle", "circle", lambda: examples.circle(60)),
    ("figure_eight", "figure_eight", lambda: examples.figure_eight(120)),
    ("zigzag", "zigzag", lambda: examples.zigzag(400)),
    ("random_smooth 6-D", "random_smooth", lambda: examples.random_smooth(100, dim=6)),
    ("random_smooth 6-D", "random_smooth", lambda: examples.random_smooth(200, dim=6)),
    ("cam_like", "cam_like", lambda: examples.cam_like(1000)),
]


@dataclass(frozen=True)
class Settings:
    """How often to repeat each planner."""

    rust_min_runs: int
    rust_min_seconds: float
    rust_max_runs: int
    reference_runs: int
    #: After a first reference run slower than this, do not repeat it.
    reference_single_run_seconds: float
    #: Skip the reference on paths with more points than this (``None``: never skip).
    reference_max_points: int | None


FULL = Settings(20, 0.2, 5000, 3, 1.0, None)
QUICK = Settings(5, 0.05, 1000, 1, 1.0, 400)


@dataclass
class Row:
    label: str
    shape: tuple[int, int]
    rust_runs: int
    rust_median: float
    rust_duration: float
    rust_sweeps: int
    rust_removed: list[int]
    ref_runs: int = 0
    ref_median: float | None = None
    ref_duration: float | None = None
    ref_sweeps: int | None = None
    ref_removed: list[int] | None = None

    @property
    def ratio(self) -> float | None:
        return None if self.ref_median is None else self.ref_median / self.rust_median

    @property
    def rel_diff(self) -> float | None:
        if self.ref_duration is None:
            return None
        return abs(self.ref_duration - self.rust_duration) / self.rust_duration

    @property
    def agree(self) -> bool | None:
        if self.ref_duration is None:
            return None
        rel = self.rel_diff
        return (
            rel is not None
            and rel <= AGREE_RTOL
            and self.ref_sweeps == self.rust_sweeps
            and self.ref_removed == self.rust_removed
        )


def time_runs(
    fn: Callable[[], Any], min_runs: int, min_seconds: float, max_runs: int
) -> tuple[list[float], Any]:
    """Calls ``fn`` until it ran ``min_runs`` times and ``min_seconds`` in all (at most
    ``max_runs`` times); returns the wall time of each call and the last result."""
    times: list[float] = []
    result = None
    while len(times) < max_runs and (len(times) < min_runs or sum(times) < min_seconds):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return times, result


def time_reference(fn: Callable[[], Any], settings: Settings) -> tuple[list[float], Any]:
    """``settings.reference_runs`` calls, or one if the first is slow."""
    times: list[float] = []
    result = None
    for _ in range(settings.reference_runs):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
        if times[0] >= settings.reference_single_run_seconds:
            break
    return times, result


def bench_path(label: str, key: str, points: np.ndarray, settings: Settings) -> Row:
    vmax, amax = examples.DEFAULT_BOUNDS[key]

    def rust() -> Any:
        return knotshift.plan(points, vmax, amax, method="sweep")

    def ref() -> Any:
        return reference.plan(points, vmax, amax, method="sweep")

    rust()  # warm-up: first-call costs (imports, caches) are not planning time
    times, traj = time_runs(
        rust, settings.rust_min_runs, settings.rust_min_seconds, settings.rust_max_runs
    )
    row = Row(
        label=label,
        shape=(int(points.shape[0]), int(points.shape[1])),
        rust_runs=len(times),
        rust_median=statistics.median(times),
        rust_duration=float(traj.duration),
        rust_sweeps=int(traj.stats.sweeps),
        rust_removed=[int(r) for r in traj.removed_points],
    )
    if settings.reference_max_points is None or points.shape[0] <= settings.reference_max_points:
        times, rp = time_reference(ref, settings)
        row.ref_runs = len(times)
        row.ref_median = statistics.median(times)
        row.ref_duration = float(rp.duration)
        row.ref_sweeps = int(rp.stats["sweeps"])
        row.ref_removed = [int(r) for r in rp.removed_points]
    return row


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------


def fmt_time(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    if seconds < 1e-3:
        return f"{seconds * 1e6:.1f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.3f} s"


def fmt_pair(rust: int, ref: int | None) -> str:
    return str(rust) if ref is None or ref == rust else f"{rust} / ref {ref}"


HEADERS = [
    "path",
    "M x d",
    "Rust median",
    "reference median",
    "ref / Rust",
    "T Rust (s)",
    "T reference (s)",
    "rel. diff",
    "agree",
    "sweeps",
    "knots removed",
    "runs (Rust, ref)",
]


def cells(row: Row) -> list[str]:
    ratio = row.ratio
    rel = row.rel_diff
    agree = row.agree
    return [
        row.label,
        f"{row.shape[0]} x {row.shape[1]}",
        fmt_time(row.rust_median),
        fmt_time(row.ref_median),
        "-" if ratio is None else f"{ratio:,.0f}x",
        f"{row.rust_duration:.6f}",
        "-" if row.ref_duration is None else f"{row.ref_duration:.6f}",
        "-" if rel is None else f"{rel:.1e}",
        "-" if agree is None else ("yes" if agree else "NO"),
        fmt_pair(row.rust_sweeps, row.ref_sweeps),
        fmt_pair(len(row.rust_removed), None if row.ref_removed is None else len(row.ref_removed)),
        f"{row.rust_runs}, {row.ref_runs}",
    ]


def text_table(rows: list[Row]) -> str:
    body = [HEADERS] + [cells(r) for r in rows]
    widths = [max(len(line[c]) for line in body) for c in range(len(HEADERS))]
    left = {0, 1}

    def line(values: list[str]) -> str:
        return "  ".join(
            v.ljust(w) if c in left else v.rjust(w) for c, (v, w) in enumerate(zip(values, widths))
        ).rstrip()

    out = [line(HEADERS), "  ".join("-" * w for w in widths)]
    out += [line(c) for c in body[1:]]
    return "\n".join(out)


def markdown_table(rows: list[Row]) -> str:
    align = ["---", "---"] + ["---:"] * (len(HEADERS) - 2)
    lines = ["| " + " | ".join(HEADERS) + " |", "| " + " | ".join(align) + " |"]
    lines += ["| " + " | ".join(cells(r)) + " |" for r in rows]
    return "\n".join(lines)


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def environment() -> list[tuple[str, str]]:
    logical = os.cpu_count() or 0
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        usable = logical
    cores = f"{logical} logical" + ("" if usable == logical else f" ({usable} usable)")
    return [
        ("machine", f"{cpu_model()}, {cores} CPUs, {platform.system()} {platform.machine()}"),
        ("python", f"{platform.python_implementation()} {platform.python_version()}"),
        ("numpy", np.__version__),
        ("knotshift", f"{knotshift.__version__} ({os.path.dirname(knotshift.__file__)})"),
    ]


def method(settings: Settings) -> str:
    if settings.reference_runs == 1:
        ref = "1 run"
    else:
        ref = f"{settings.reference_runs} runs (1 if the first takes over "
        ref += f"{settings.reference_single_run_seconds:g} s)"
    if settings.reference_max_points is not None:
        ref += f", skipped over {settings.reference_max_points} points"
    return (
        f"median wall time (time.perf_counter) of knotshift.plan, the Rust core through its "
        f"binding: at least {settings.rust_min_runs} runs and {settings.rust_min_seconds:g} s "
        f"after one warm-up call; of knotshift.reference.plan: {ref}. Bounds: "
        f"knotshift.examples.DEFAULT_BOUNDS. agree: durations within {AGREE_RTOL:g} relative, "
        f"same sweeps and removed points."
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--quick",
        action="store_true",
        help="fewer repeats; skip the reference on paths over 400 points",
    )
    parser.add_argument("--markdown", metavar="FILE", help="also write the table as Markdown")
    args = parser.parse_args(argv)
    settings = QUICK if args.quick else FULL

    env = environment()
    for key, value in env:
        print(f"{key + ':':11}{value}")
    print(
        textwrap.fill(
            method(settings), 100, initial_indent="method:    ", subsequent_indent=" " * 11
        )
    )
    print()

    started = time.perf_counter()
    rows = []
    for label, key, make in PATHS:
        rows.append(bench_path(label, key, make(), settings))
    elapsed = time.perf_counter() - started

    print(text_table(rows))
    print()
    print(f"total benchmark time {elapsed:.1f} s")
    disagree = [r.label for r in rows if r.agree is False]
    if disagree:
        print(f"WARNING: the planners disagree on: {', '.join(disagree)}")

    if args.markdown:
        lines = ["# knotshift: Rust core vs NumPy reference", ""]
        lines += [f"- {key}: {value}" for key, value in env]
        lines += [f"- method: {method(settings)}", "", markdown_table(rows), ""]
        with open(args.markdown, "w", encoding="utf-8") as f:
            f.write("\n".join(lines))
    return 1 if disagree else 0


if __name__ == "__main__":
    sys.exit(main())
