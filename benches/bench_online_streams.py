"""Online planner quality over many seeded streams: duration of the streamed motion (one point
per push, default horizon, then ``finish``) over the offline ``plan`` of the same points.

Each set (seed ``s``) holds 20 streams: the five named paths at their default bounds, ten random
smooth paths of 40-400 points in 2-6 dimensions, four spirals of 30-300 points and the dense
6-D path ``random_smooth(2000, 6)`` (the named and dense paths are the same in every set).
Prints one line per set and the distribution over all of them.

Run: ``python benches/bench_online_streams.py [--sets 3] [--method interior-point] [--verbose]``
(with knotshift installed or ``PYTHONPATH=python``).
"""

from __future__ import annotations

import argparse

import numpy as np

import knotshift
from knotshift import examples as ex

NAMED = ("triangle", "circle", "figure_eight", "random_smooth", "zigzag")


def streams(seed: int) -> list[tuple[str, np.ndarray, float, float]]:
    """The 20 streams of set ``seed``: ``(name, points, vmax, amax)``."""
    cases = []
    for name in NAMED:
        v, a = ex.DEFAULT_BOUNDS[name]
        cases.append((name, getattr(ex, name)(), v, a))
    rng = np.random.default_rng(seed)
    for i in range(10):
        n = int(rng.integers(40, 400))
        d = int(rng.integers(2, 7))
        cases.append((f"rs{n}x{d}", ex.random_smooth(n, d, 100 + i + 1000 * seed), 1.0, 2.0))
    for i in range(4):
        m = int(rng.integers(30, 300))
        s = np.linspace(0.0, 2.0 * np.pi * (1 + i), m)
        r = 1.0 + 0.3 * np.sin(3.0 * s)
        cases.append((f"spiral{m}", np.c_[r * np.cos(s), r * np.sin(s)], 1.0, 2.0))
    cases.append(("dense2000", ex.random_smooth(2000, 6, 0), 1.0, 2.0))
    return cases


def ratio(points: np.ndarray, v: float, a: float, method: str) -> float:
    """Online duration over the offline plan's (the offline plan uses its default method)."""
    offline = knotshift.plan(points, v, a)
    planner = knotshift.OnlinePlanner(v, a, dim=points.shape[1], method=method)
    for row in points:
        planner.push(row)
    planner.finish()
    return planner.committed.duration / offline.duration


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sets", type=int, default=3, help="sets of 20 streams (seeds 0..sets-1)")
    ap.add_argument("--method", default="interior-point", choices=("interior-point", "sweep"))
    ap.add_argument("--verbose", action="store_true", help="one line per stream")
    args = ap.parse_args()
    print(f"knotshift {knotshift.__version__}: online ({args.method}) / offline plan, one point "
          "per push, default horizon")  # fmt: skip
    print(f"{'set':>4s} {'streams':>7s} {'median':>8s} {'max':>8s} {'> 1.02':>6s}  worst")
    every = []
    for seed in range(args.sets):
        rows = [(name, ratio(p, v, a, args.method)) for name, p, v, a in streams(seed)]
        r = np.array([x for _, x in rows])
        worst = max(rows, key=lambda t: t[1])[0]
        over = int((r > 1.02).sum())
        print(f"{seed:4d} {len(r):7d} {np.median(r):8.4f} {r.max():8.4f} {over:6d}  {worst}")
        if args.verbose:
            for name, x in rows:
                print(f"       {name:14s} {x:.4f}")
        every.extend(r)
    r = np.array(every)
    print(f" all {len(r):7d} {np.median(r):8.4f} {r.max():8.4f} {(r > 1.02).sum():6d}")


if __name__ == "__main__":
    main()
