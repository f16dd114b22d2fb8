"""What the exact velocity bound (``exact_velocity=True``) gains over the paper's control-polygon
bound, with the interior-point method, on paths where the velocity binds: duration, how far the
exact result's control polygon exceeds V (what the polygon bound gives away), and planning time
(medians of interleaved runs, so that a slow spell of the host hits both).

Run: ``python benches/bench_exact_velocity.py [--quick] [--write]`` (with knotshift installed or
``PYTHONPATH=python``). ``--write`` puts what it printed into BENCHMARKS.md's section "The exact
velocity bound" (between the markers ``EXACT_VELOCITY_BEGIN``/``EXACT_VELOCITY_END``, which
``compare.py --write`` keeps).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
import time
from functools import partial

import numpy as np

import knotshift
from knotshift import examples as ex

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_online import marked_section, replace_marked  # noqa: E402  (the script beside this one)


def walk(seed: int, n: int, d: int) -> np.ndarray:
    """A random walk of unit steps per axis: sparse points, the velocity binds between them."""
    return np.cumsum(np.random.default_rng(seed).uniform(-1.0, 1.0, (n, d)), axis=0)


#: (label, points, vmax, amax): sparse points where the velocity binds, then denser ones.
CASES = [
    ("walk 20 x 2 (seed 0)", walk(0, 20, 2), 1.0, 20.0),
    ("walk 25 x 3 (seed 1)", walk(1, 25, 3), 1.0, 20.0),
    ("walk 25 x 2 (seed 2)", walk(2, 25, 2), 1.0, 20.0),
    ("walk 100 x 3 (seed 3)", walk(3, 100, 3), 1.0, 20.0),
    ("walk 400 x 2 (seed 4)", walk(4, 400, 2), 1.0, 20.0),
    ("circle 12", ex.circle(12), 0.5, 20.0),
    ("circle 20", ex.circle(20), 1.0, 20.0),
    ("figure_eight 40", ex.figure_eight(40), 1.0, 20.0),
    ("random_smooth 40 x 3", ex.random_smooth(40, 3, 1), 1.0, 20.0),
    ("zigzag 30", ex.zigzag(30), 1.0, 20.0),
    ("triangle (Fig. 2)", ex.triangle(30), 0.5, 2.0),
    ("circle 60", ex.circle(60), 1.0, 2.0),
    ("random_smooth 200 x 6", ex.random_smooth(200, 6, 0), 1.0, 2.0),
]


def timed(fn, runs: int) -> float:
    """Median wall time of ``runs`` calls."""
    ts = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def fmt_time(sec: float) -> str:
    return f"{sec * 1e3:.2f} ms" if sec >= 1e-3 else f"{sec * 1e6:.0f} us"


def run(quick: bool) -> None:
    rounds = 3 if quick else 7
    print(
        "interior-point method, knot removal on (the default), per-axis bounds; T: duration; "
        "polygon/V: the largest 3 |x1| / V of the exact result's velocity control points "
        "(above 1: the polygon bound would reject it); times: medians of "
        f"{rounds} interleaved rounds"
    )
    head = (
        f"{'path':24s} {'T polygon':>11s} {'T exact':>11s} {'exact/poly':>10s} "
        f"{'polygon/V':>9s} {'v ratio':>8s} {'plan polygon':>12s} {'plan exact':>11s} "
        f"{'time x':>7s}"
    )
    print(head)
    ratios = []
    for label, pts, v, a in CASES:
        poly = knotshift.plan(pts, v, a)
        exact = knotshift.plan(pts, v, a, exact_velocity=True)
        check = exact.verify()
        assert check.ok, (label, check)
        x1 = exact.derivative_control_points()[0]
        over = float(np.max(np.abs(3.0 * x1) / np.broadcast_to(v, x1.shape[1:])))
        tp, te = [], []
        per = max(1, int(0.05 / max(poly.stats.wall_time, 1e-6)))
        for _ in range(rounds):
            tp.append(timed(partial(knotshift.plan, pts, v, a), per))
            te.append(timed(partial(knotshift.plan, pts, v, a, exact_velocity=True), per))
        t_poly, t_exact = float(np.median(tp)), float(np.median(te))
        r = exact.duration / poly.duration
        ratios.append(r)
        print(
            f"{label:24s} {poly.duration:9.4f} s {exact.duration:9.4f} s {r:10.4f} "
            f"{over:9.4f} {check.velocity_ratio:8.6f} {fmt_time(t_poly):>12s} "
            f"{fmt_time(t_exact):>11s} {t_exact / t_poly:6.1f}x",
            flush=True,
        )
    r = np.array(ratios)
    print(
        f"exact / polygon: median {np.median(r):.4f}, smallest {r.min():.4f}, largest "
        f"{r.max():.4f} (never above 1: plan keeps the result of its run on the polygon bound "
        "where that is shorter)"
    )


EXACT_MARKERS = (
    "<!-- EXACT_VELOCITY_BEGIN: written by benches/bench_exact_velocity.py --write -->",
    "<!-- EXACT_VELOCITY_END -->",
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="fewer timing rounds")
    ap.add_argument("--write", action="store_true", help="write BENCHMARKS.md's section")
    args = ap.parse_args()
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        run(args.quick)
    print(out.getvalue(), end="")
    if args.write:
        if args.quick:
            print("--write needs the full run; nothing written")
            return
        path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "BENCHMARKS.md")
        with open(path, encoding="utf-8") as f:
            text = f.read()
        section = marked_section(
            EXACT_MARKERS, "The exact velocity bound", "bench_exact_velocity.py", out.getvalue()
        )
        with open(path, "w", encoding="utf-8") as f:
            # Before the online planner's section, as compare.py --write orders them.
            f.write(replace_marked(text, section, EXACT_MARKERS, before="<!-- ONLINE_BEGIN"))


if __name__ == "__main__":
    main()
