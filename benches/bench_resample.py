"""Duration against the number of control points (issue 6, point 5).

Two tables, printed as Markdown:

1. The same smooth curve sampled with more and more points (``examples.circle``,
   ``random_smooth`` and ``cam_like`` are curves evaluated at ``m`` parameter values): what more
   control points pay, with both methods.
2. A programmed polyline resampled by :func:`knotshift.resample`: the dense 10,000-point CAM path
   thinned (the eta floor binds less), and the triangle's corners filled in (the curve follows the
   polygon more closely), with the contour error against the original polyline.

Planning times are medians of ``--repeat`` runs in this process (a noisy shared machine).

    PYTHONPATH=python python benches/bench_resample.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import knotshift
from knotshift import examples as ex


def timed(fn, repeat):
    times, out = [], None
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return out, statistics.median(times)


def polyline_distance(points, samples):
    """Largest distance of the samples from the polyline through the points."""
    a, b = points[:-1], points[1:]
    ab = b - a
    l2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
    worst = 0.0
    for chunk in np.array_split(samples, max(1, len(samples) // 500)):
        ap = chunk[:, None, :] - a[None]
        u = np.clip(np.einsum("kij,ij->ki", ap, ab) / l2, 0.0, 1.0)
        dist = np.linalg.norm(ap - u[..., None] * ab[None], axis=-1).min(axis=1)
        worst = max(worst, float(dist.max()))
    return worst


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    r = args.repeat

    print("## The same curve, sampled with more points\n")
    print("| curve | points | T interior-point | T sweep | IP / densest IP | plan IP |")
    print("| :--- | ---: | ---: | ---: | ---: | ---: |")
    curves = [
        ("circle", lambda m: ex.circle(m), (1.0, 2.0), (15, 30, 60, 120, 240, 480)),
        (
            "random_smooth 6-D",
            lambda m: ex.random_smooth(m, 6, 0),
            (1.0, 2.0),
            (25, 50, 100, 200, 400, 800),
        ),
        ("cam_like", lambda m: ex.cam_like(m), (100.0, 1000.0), (250, 500, 1000, 2000, 5000)),
    ]
    for name, make, (v, a), counts in curves:
        rows = []
        for m in counts:
            pts = make(m)
            ip, t_ip = timed(lambda pts=pts, v=v, a=a: knotshift.plan(pts, v, a), r)
            sw = knotshift.plan(pts, v, a, method="sweep")
            rows.append((m, ip.duration, sw.duration, t_ip))
        best = min(row[1] for row in rows)
        for m, d_ip, d_sw, t_ip in rows:
            print(
                f"| {name} | {m:,} | {d_ip:.4f} s | {d_sw:.4f} s | {d_ip / best:.3f} | "
                f"{t_ip * 1e3:.2f} ms |"
            )

    print("\n## A polyline resampled (knotshift.resample)\n")
    print("| polyline | points | T interior-point | contour error | plan IP |")
    print("| :--- | ---: | ---: | ---: | ---: |")
    cases = [
        ("cam_like(10,000)", ex.cam_like(10_000), (100.0, 1000.0), (None, 5000, 2000, 1000, 500)),
        ("triangle corners", ex.triangle(4), (0.5, 2.0), (None, 10, 30, 100, 300)),
    ]
    for name, poly, (v, a), counts in cases:
        for n in counts:
            pts = poly if n is None else knotshift.resample(poly, n)
            ip, t_ip = timed(
                lambda pts=pts, v=v, a=a: knotshift.plan(pts, v, a, remove_knots=False), r
            )
            err = polyline_distance(poly, ip(np.linspace(0.0, ip.duration, 20_001)))
            label = f"{len(poly):,} (as given)" if n is None else f"{len(pts):,}"
            print(f"| {name} | {label} | {ip.duration:.4f} s | {err:.3g} | {t_ip * 1e3:.2f} ms |")


if __name__ == "__main__":
    main()
