"""What ``plan(..., multistart=True)`` gains and costs: the interior-point method also runs from
the sweep method's result and keeps the shortest motion (plan.rs ``interior_point_on``).

On seeded random paths of five kinds (jagged walks, smooth paths in 2-6 axes, random points in a
box, circles and triangles, smooth paths with 2% noise: measured points; random per-axis bounds,
30% with a jerk bound), the default and ``multistart=True`` on the same points, interleaved:
per kind, how many got shorter (by more than 1e-6 and by more than 1%), the largest gain, how
many got longer (none should), the median planning-time ratio, and in how many of the gains
the default's motion kept every knot the sweep method removed. Then the same with
``remove_knots=False``, and the named paths of benches/compare.py.

    python benches/bench_multistart.py [--paths 500] [--seed 123]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import knotshift
from knotshift import examples as ex

KINDS = ("walk", "smooth", "box", "circle/triangle", "noisy smooth")


def case(
    rng: np.random.Generator, s: int
) -> tuple[int, np.ndarray, np.ndarray, np.ndarray, object]:
    kind = s % len(KINDS)
    if kind == 0:
        m, d = int(rng.integers(5, 60)), int(rng.integers(1, 4))
        pts = np.cumsum(rng.normal(size=(m, d)), axis=0)
    elif kind == 1:
        m, d = int(rng.integers(10, 200)), int(rng.integers(2, 7))
        pts = ex.random_smooth(m, d, s)
    elif kind == 2:
        m, d = int(rng.integers(4, 12)), 2
        pts = rng.uniform(-1, 1, (m, d))
    elif kind == 3:
        m, d = int(rng.integers(20, 120)), 2
        pts = ex.circle(m) if s % 2 else ex.triangle(m)
    else:
        m, d = int(rng.integers(50, 400)), int(rng.integers(2, 4))
        pts = ex.random_smooth(m, d, s) + 0.02 * rng.normal(size=(m, d))
    v, a = 10 ** rng.uniform(-0.5, 0.5, d), 10 ** rng.uniform(0, 1, d)
    jmax = 10 ** rng.uniform(0.5, 1.5, d) if rng.uniform() < 0.3 else None
    return kind, pts, v, a, jmax


def timed(fn):
    start = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - start


def suite(n: int, seed: int, remove_knots: bool) -> None:
    rng = np.random.default_rng(seed)
    rows: dict[int, list[tuple[float, float, bool]]] = {k: [] for k in range(len(KINDS))}
    for s in range(n):
        kind, pts, v, a, jmax = case(rng, s)
        kw = {"jmax": jmax, "remove_knots": remove_knots}
        base, t0 = timed(lambda: knotshift.plan(pts, v, a, **kw))  # noqa: B023
        multi, t1 = timed(lambda: knotshift.plan(pts, v, a, multistart=True, **kw))  # noqa: B023
        kept = False
        if multi.duration < 0.99 * base.duration:
            sweep = knotshift.plan(pts, v, a, method="sweep", **kw)
            kept = base.stats.knots_removed == 0 and sweep.stats.knots_removed > 0
        rows[kind].append((multi.duration / base.duration, t1 / t0, kept))
    print(f"\n{n} paths (seed {seed}), remove_knots={remove_knots}: multistart / default")
    print(
        f"{'kind':16s} {'paths':>5s} {'shorter':>8s} {'> 1%':>5s} {'best':>7s} {'longer':>6s} "
        f"{'time':>6s}  (> 1% where the default kept every knot the sweep removed)"
    )
    every = []
    for k, name in enumerate(KINDS):
        r = rows[k]
        every += r
        q = np.array([x[0] for x in r])
        gains = int((q < 0.99).sum())
        kept = sum(x[2] for x in r)
        print(
            f"{name:16s} {len(r):5d} {int((q < 1 - 1e-6).sum()):8d} {gains:5d} "
            f"{1 - q.min():7.1%} {int((q > 1 + 1e-12).sum()):6d} "
            f"{statistics.median(x[1] for x in r):5.2f}x {kept:>5d} of {gains}"
        )
    q = np.array([x[0] for x in every])
    print(
        f"{'all':16s} {len(q):5d} {int((q < 1 - 1e-6).sum()):8d} {int((q < 0.99).sum()):5d} "
        f"{1 - q.min():7.1%} {int((q > 1 + 1e-12).sum()):6d} "
        f"{statistics.median(x[1] for x in every):5.2f}x"
    )


def named() -> None:
    print("\nnamed paths (benches/compare.py's bounds): duration, default -> multistart")
    for name, pts, (v, a) in [
        ("triangle (Fig. 2)", ex.triangle(30), ex.DEFAULT_BOUNDS["triangle"]),
        ("circle", ex.circle(60), ex.DEFAULT_BOUNDS["circle"]),
        ("figure_eight", ex.figure_eight(120), ex.DEFAULT_BOUNDS["figure_eight"]),
        ("zigzag", ex.zigzag(400), ex.DEFAULT_BOUNDS["zigzag"]),
        ("random_smooth s0", ex.random_smooth(200, 6, 0), ex.DEFAULT_BOUNDS["random_smooth"]),
        ("circle 1k", ex.circle(1000), ex.DEFAULT_BOUNDS["circle"]),
    ]:
        base = knotshift.plan(pts, v, a)
        multi = knotshift.plan(pts, v, a, multistart=True)
        print(
            f"  {name:18s} {base.duration:10.4f} -> {multi.duration:10.4f} s "
            f"({multi.duration / base.duration:.4f})"
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paths", type=int, default=500)
    ap.add_argument("--seed", type=int, default=123)
    args = ap.parse_args()
    suite(args.paths, args.seed, True)
    suite(args.paths, args.seed, False)
    named()


if __name__ == "__main__":
    main()
