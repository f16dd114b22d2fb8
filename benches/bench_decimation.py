"""Floor decimation (``plan(..., decimate=True)``, the default) on dense paths: duration and
planning time with and without it, against the TOPP-RA bound on the same points.

Where the programmed points are so dense that the knot intervals sit at the floor ``eta``, the
motion cannot be shorter than ``(M + 1) eta`` without removing knots. This prints, per path,
both plans' durations, the TOPP-RA (COPP) duration on the cubic spline through the same
points (grid refined as in ``benches/compare.py``, if ``copp-py`` or ``toppra`` is installed),
the control points kept, the intervals at ``eta``, the contour error against the programmed
polyline (planar paths up to 30,000 points), and the median planning times of the two,
interleaved in this process.

Run from the repository root::

    PYTHONPATH=python python benches/bench_decimation.py [--repeats R] [--paths a,b] [--write]

``--write`` (all paths only) puts the table into BENCHMARKS.md between the markers
``DECIMATION_BEGIN``/``DECIMATION_END``, before the exact velocity section.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

import knotshift
from knotshift import examples as ex

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402
from bench_online import replace_marked  # noqa: E402
from compare import choose_grid  # noqa: E402

ETA = 0.005
B = ex.DEFAULT_BOUNDS

#: label -> (points, vmax, amax); the default bounds of the named paths.
CASES = {
    "cam_like 3k": (lambda: ex.cam_like(3000), *B["cam_like"]),
    "cam_like 10k": (lambda: ex.cam_like(10_000), *B["cam_like"]),
    "cam_like 30k": (lambda: ex.cam_like(30_000), *B["cam_like"]),
    "cam_like 100k": (lambda: ex.cam_like(100_000), *B["cam_like"]),
    "circle 5k": (lambda: ex.circle(5000), *B["circle"]),
    "circle 20k": (lambda: ex.circle(20_000), *B["circle"]),
    "figure_eight 8k": (lambda: ex.figure_eight(8000), *B["figure_eight"]),
    "zigzag 8k": (lambda: ex.zigzag(8000), *B["zigzag"]),
    "random_smooth 5k 6-D": (lambda: ex.random_smooth(5000, 6, 2), *B["random_smooth"]),
    "random_smooth 20k 3-D": (lambda: ex.random_smooth(20_000, 3, 1), *B["random_smooth"]),
    "circle 1k": (lambda: ex.circle(1000), *B["circle"]),
    "random_smooth 1k 6-D": (lambda: ex.random_smooth(1000, 6, 0), *B["random_smooth"]),
}


def fmt_time(s: float) -> str:
    return f"{s * 1e3:.1f} ms" if s < 1 else f"{s:.2f} s"


def topp_bound(points: np.ndarray, v: float, a: float) -> float | None:
    d = points.shape[1]
    vmax, amax = np.full(d, v), np.full(d, a)
    if "copp_py" not in peers.AVAILABLE and "toppra" not in peers.AVAILABLE:
        return None
    r, _ = choose_grid(points, vmax, amax)
    grid = peers.refined_grid(points.shape[0], r)
    if "copp_py" in peers.AVAILABLE:
        return peers.copp_plan(points, vmax, amax, grid).duration
    return peers.toppra_plan(points, vmax, amax, grid).duration


#: Above this many points the contour error is not measured (knotshift.contour.deviation
#: takes about 15 s on a 30,000-point polyline, and grows with it).
CONTOUR_MAX_POINTS = 30_000


def contour_error(traj) -> str:
    if len(traj.points) > CONTOUR_MAX_POINTS or traj.dim != 2:
        return "-"  # too long, or not a planar path
    return f"{traj.contour_error():.2g}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed plans of each (median)")
    parser.add_argument("--paths", help="comma-separated labels (default: all)")
    parser.add_argument("--write", action="store_true", help="write BENCHMARKS.md's section")
    args = parser.parse_args(argv)
    if args.write and args.paths:
        parser.error("--write needs every path (no --paths)")
    labels = list(CASES)
    if args.paths:
        wanted = {p.strip() for p in args.paths.split(",")}
        labels = [k for k in labels if k in wanted]
    header = (
        "| path | points | floor (M + 1) eta | T without | T with | with / without "
        "| T TOPP-RA | with / TOPP-RA | control points kept | at eta | contour error "
        "| plan without | plan with | time with / without |"
    )
    lines = [header, "|" + " --- |" * header.count(" | ") + " --- |"]
    for line in lines:
        print(line)
    for label in labels:
        make, v, a = CASES[label]
        pts = make()
        times: dict[bool, list[float]] = {True: [], False: []}
        plans = {}
        for _ in range(args.repeats):
            for flag in (False, True):
                t0 = time.perf_counter()
                plans[flag] = knotshift.plan(pts, v, a, decimate=flag)
                times[flag].append(time.perf_counter() - t0)
        w, wo = plans[True], plans[False]
        assert w.verify(eta=ETA).ok, label
        h = np.diff(w.knots)[3:-3]
        topp = topp_bound(pts, v, a)
        t_w, t_wo = statistics.median(times[True]), statistics.median(times[False])
        line = (
            f"| {label} | {len(pts):,} | {(len(pts) + 1) * ETA:.3f} s | {wo.duration:.3f} s "
            f"| {w.duration:.3f} s | {w.duration / wo.duration:.4f} "
            f"| {'-' if topp is None else f'{topp:.3f} s'} "
            f"| {'-' if topp is None else f'{w.duration / topp:.4f}'} "
            f"| {len(w.control_points):,} | {int(np.sum(h <= ETA * (1 + 1e-9))):,} "
            f"| {contour_error(w)} | {fmt_time(t_wo)} | {fmt_time(t_w)} "
            f"| {t_w / t_wo:.2f} |"
        )
        lines.append(line)
        print(line, flush=True)
    if args.write:
        write_section(lines, args.repeats)
    return 0


MARKERS = (
    "<!-- DECIMATION_BEGIN: written by benches/bench_decimation.py --write -->",
    "<!-- DECIMATION_END -->",
)


def write_section(lines: list[str], repeats: int) -> None:
    section = (
        f"{MARKERS[0]}\n## Floor decimation on dense paths\n\n"
        "`plan`'s default `decimate=True` against `decimate=False` on dense example paths (default "
        "bounds of `knotshift.examples`), with TOPP-RA's duration on the cubic spline through the "
        "same points (COPP, grid refined as in the headline) and the floor `(M + 1) eta` of the "
        "programmed points. Planning times: medians of "
        f"{repeats} interleaved plans each, in one process (`python benches/bench_decimation.py "
        "--write`). Contour error: Hausdorff distance to the programmed polyline (planar paths "
        "up to 30,000 points).\n\n" + "\n".join(lines) + f"\n{MARKERS[1]}\n"
    )
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "BENCHMARKS.md")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    with open(path, "w", encoding="utf-8") as f:
        f.write(replace_marked(text, section, MARKERS, before="<!-- EXACT_VELOCITY_BEGIN"))
    print("wrote BENCHMARKS.md (floor decimation)")


if __name__ == "__main__":
    raise SystemExit(main())
