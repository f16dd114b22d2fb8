"""Online planner quality on the stream classes where the 2% target is hard (README, "Where the
2% does not hold"): duration of the streamed motion (one point per push, default horizon and
options, then ``finish``) over the offline ``plan`` of the same points with the same options.

Suites (seeded, the same streams every run):

- ``walks``: 80 jagged random walks, 100-700 points in 1-5 axes, random per-axis bounds and
  ``eta`` from 1e-4 to 5e-3, knot removal on, no tolerance (offline, removal takes many points
  out; online the sweep-mode trials and the joint polish follow it);
- ``walks-tol``: the first 20 of them with a contour tolerance of 0.3 of the largest step;
- ``dense``: 40 random smooth paths of 2,000-3,000 points in 2-6 axes, random per-axis bounds,
  ``eta`` from 1e-4 to 1e-3, no removal (the commit front's Newton steps);
- ``long``: 40 random smooth paths of 6,000-9,000 points in 2-6 axes, random per-axis bounds
  with low accelerations (horizons of 7-50 s, thousands of intervals in the window), ``eta``
  from 1e-4 to 1e-3, no removal;
- ``box``: 60 streams of 20-400 random points in a box, 2-6 axes (offline, removal without a
  tolerance takes out nearly every point);
- ``box-tol``: the same with a tolerance of 1% of the box;
- ``smooth``: 300 random smooth paths of 20-500 points in 2-7 axes, random per-axis bounds and
  ``eta``, no removal;
- ``floor``: 40 smooth random walks of 200-6,000 points in 1-3 axes whose steps are far below
  ``V eta`` (the intervals sit at the floor ``eta``; default options, so the pushes thin the
  stream and ``plan`` decimates floor runs).

Prints the median, 90th percentile, largest ratio and how many are above 1.02 per suite
(``--verbose``: every stream above 1.02). Run: ``python benches/bench_online_hard.py [--suite
walks] [--verbose]`` (with knotshift installed or ``PYTHONPATH=python``). All suites take about
5 minutes on one core.
"""

from __future__ import annotations

import argparse

import numpy as np

import knotshift
from knotshift import examples as ex


def walk(seed: int):
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(100, 700)), int(rng.integers(1, 6))
    step = 10 ** rng.uniform(-3, 0)
    pts = np.cumsum(rng.uniform(-step, step, (n, d)), axis=0)
    v, a = 10 ** rng.uniform(-1, 1, d), 10 ** rng.uniform(-1, 1.5, d)
    eta = 10 ** rng.uniform(-4, np.log10(5e-3))
    return pts, v, a, {"eta": eta}


def walk_tol(seed: int):
    pts, v, a, kw = walk(seed)
    kw["tolerance"] = 0.3 * float(np.abs(np.diff(pts, axis=0)).max())
    return pts, v, a, kw


def dense(seed: int):
    rng = np.random.default_rng(1000 + seed)
    n, d = int(rng.integers(2000, 3000)), int(rng.integers(2, 7))
    pts = ex.random_smooth(n, d, seed)
    v, a = 10 ** rng.uniform(-1, 1, d), 10 ** rng.uniform(-1, 1.5, d)
    return pts, v, a, {"eta": 10 ** rng.uniform(-4, -3), "remove_knots": False}


def long(seed: int):
    rng = np.random.default_rng(510 + seed)
    n, d = int(rng.integers(6000, 9000)), int(rng.integers(2, 7))
    pts = ex.random_smooth(n, d, 910 + seed)
    v, a = 10 ** rng.uniform(-0.5, 0.5, d), 10 ** rng.uniform(-1, 0.5, d)
    return pts, v, a, {"eta": 10 ** rng.uniform(-4, -3), "remove_knots": False}


def box(seed: int, tol: bool = False):
    rng = np.random.default_rng(seed)
    n, d = int(rng.integers(20, 400)), int(rng.integers(2, 7))
    scale = 10 ** rng.uniform(-1, 1)
    pts = rng.uniform(-1, 1, (n, d)) * scale
    v, a = 10 ** rng.uniform(-0.5, 0.5), 10 ** rng.uniform(-0.5, 1)
    return pts, v, a, ({"tolerance": 0.01 * scale} if tol else {})


def smooth(seed: int):
    rng = np.random.default_rng(7000 + seed)
    n, d = int(rng.integers(20, 500)), int(rng.integers(2, 8))
    pts = ex.random_smooth(n, d, 5000 + seed)
    v, a = 10 ** rng.uniform(-1, 1, d), 10 ** rng.uniform(-1, 1.5, d)
    eta = 10 ** rng.uniform(-4, np.log10(5e-3))
    return pts, v, a, {"eta": eta, "remove_knots": False}


def floor(seed: int):
    rng = np.random.default_rng(9000 + seed)
    d = int(rng.integers(1, 4))
    m = int(rng.integers(600, 6000)) // d
    step, v, a = rng.uniform(1e-4, 2e-3), rng.uniform(0.5, 4.0), rng.uniform(5.0, 40.0)
    # Each axis moves by a low-passed random velocity (the property test's dense walks).
    vel = np.full(d, 0.5)
    pts = np.zeros((m, d))
    kicks = rng.uniform(-1.0, 1.0, (m, d))
    for r in range(1, m):
        vel = 0.95 * vel + 0.05 * kicks[r]
        pts[r] = pts[r - 1] + step * vel
    return pts, v, a, {}


SUITES = {
    "walks": (walk, 80),
    "walks-tol": (walk_tol, 20),
    "dense": (dense, 40),
    "long": (long, 40),
    "box": (box, 60),
    "box-tol": (lambda s: box(s, True), 60),
    "smooth": (smooth, 300),
    "floor": (floor, 40),
}


def ratio(pts, v, a, kw) -> tuple[float, dict]:
    off = knotshift.plan(pts, v, a, **kw)
    on = knotshift.OnlinePlanner(v, a, dim=pts.shape[1], keep_history=False, **kw)
    end = 0.0
    for row in pts:
        for seg in on.push(row):
            end = seg.t_end
    for seg in on.finish():
        end = seg.t_end
    return end / off.duration, on.stats


def run(names: list[str], verbose: bool = False) -> None:
    """Prints one line per suite in ``names`` (``verbose``: every stream above 1.02 too)."""
    print(f"{'suite':10s} {'streams':>7s} {'median':>8s} {'p90':>8s} {'max':>8s} {'> 1.02':>6s}")
    for name in names:
        make, count = SUITES[name]
        rows = []
        for seed in range(count):
            r, stats = ratio(*make(seed))
            rows.append(r)
            if verbose and r > 1.02:
                flags = [k for k in ("switched_to_sweeps", "at_floor") if stats[k]]
                flags += [f"thinned {stats['thinned']}"] if stats["thinned"] else []
                print(f"  {name} seed {seed}: {r:.4f} {' '.join(flags)}")
        r = np.array(rows)
        print(
            f"{name:10s} {len(r):7d} {np.median(r):8.4f} {np.quantile(r, 0.9):8.4f} "
            f"{r.max():8.4f} {int((r > 1.02).sum()):6d}",
            flush=True,
        )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--suite", choices=(*SUITES, "all"), default="all")
    ap.add_argument("--verbose", action="store_true", help="every stream above 1.02")
    args = ap.parse_args()
    print(f"knotshift {knotshift.__version__}: online / offline plan, one point per push")
    run(list(SUITES) if args.suite == "all" else [args.suite], args.verbose)


if __name__ == "__main__":
    main()
