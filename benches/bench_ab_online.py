"""A/B per-push latency of the online planner: this checkout's knotshift against a baseline copy,
in one process, push by push.

The host's speed moves by 1.5x within minutes, so two runs of ``bench_online.py`` one after the
other compare spells as much as code. Here both planners are fed the same stream point by point,
the order of the two pushes alternating from point to point, so that a slow spell hits both
alike; the table gives each one's median and p99 and the median of the per-point ratios.

The baseline is a directory holding a ``knotshift`` package (its Python files and its built
``_core`` extension), for example from another commit::

    git worktree add /tmp/base <commit> && (cd /tmp/base && maturin build --release ...)
    # or copy python/knotshift of an older build to /tmp/base-pkg/knotshift

Run: ``PYTHONPATH=python python benches/bench_ab_online.py --baseline /tmp/base-pkg
[--points 2000] [--runs 3] [--method interior-point]`` (pin it to one core with ``taskset -c 0``
on a machine whose cores differ).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import time

import numpy as np

import knotshift
from knotshift import examples as ex


def load_baseline(directory: str):
    """The ``knotshift`` package under ``directory`` imported as ``knotshift_baseline`` (its
    relative imports and its ``_core`` extension resolve inside that copy)."""
    init = os.path.join(directory, "knotshift", "__init__.py")
    if not os.path.exists(init):
        raise SystemExit(f"--baseline {directory!r}: no knotshift/__init__.py there")
    spec = importlib.util.spec_from_file_location(
        "knotshift_baseline", init, submodule_search_locations=[os.path.dirname(init)]
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["knotshift_baseline"] = module
    spec.loader.exec_module(module)
    return module


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--baseline", required=True, help="directory holding a knotshift package")
    ap.add_argument("--points", type=int, default=2000, help="points of random_smooth(n, 6)")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--method", default="interior-point", choices=("interior-point", "sweep"))
    args = ap.parse_args()
    base = load_baseline(args.baseline)
    if os.path.samefile(os.path.dirname(base.__file__), os.path.dirname(knotshift.__file__)):
        raise SystemExit("--baseline is this checkout's own package")
    pts = ex.random_smooth(args.points, 6, 0)
    skip = 50  # the start-up (the first plan and the cold solve)
    print(
        f"push of one 6-D point (random_smooth({args.points}, 6)), default horizon, "
        f"{args.method}, {args.runs} runs, the two planners' pushes alternating point by point"
    )
    print(f"  baseline: {os.path.dirname(base.__file__)}")
    print(f"  this:     {os.path.dirname(knotshift.__file__)}")
    times = {"baseline": [], "this": []}
    durations = {}
    for _ in range(args.runs):
        planners = {
            "baseline": base.OnlinePlanner(1.0, 2.0, dim=6, keep_history=False, method=args.method),
            "this": knotshift.OnlinePlanner(
                1.0, 2.0, dim=6, keep_history=False, method=args.method
            ),
        }
        t = {name: np.empty(len(pts)) for name in planners}
        order = list(planners)
        for k, row in enumerate(pts):
            for name in order if k % 2 == 0 else order[::-1]:
                t0 = time.perf_counter()
                planners[name].push(row)
                t[name][k] = time.perf_counter() - t0
        for name, planner in planners.items():
            times[name].append(t[name][skip:] * 1e6)
            # The end of the last segment: the streamed motion's duration (no history kept).
            durations[name] = planner.finish()[-1].t_end
    print(f"{'':10s} {'median [us]':>12s} {'p99 [us]':>10s} {'run medians [us]':>24s}")
    pooled = {name: np.concatenate(v) for name, v in times.items()}
    for name in ("baseline", "this"):
        runs = ", ".join(f"{np.median(r):.1f}" for r in times[name])
        print(
            f"{name:10s} {np.median(pooled[name]):12.1f} "
            f"{np.percentile(pooled[name], 99):10.1f} {runs:>24s}"
        )
    ratio = pooled["this"] / pooled["baseline"]
    print(
        f"this / baseline: ratio of medians {np.median(pooled['this']) / np.median(pooled['baseline']):.3f}, "  # noqa: E501
        f"median of the per-push ratios {np.median(ratio):.3f}"
    )
    same = durations["this"] == durations["baseline"]
    print(
        f"streamed durations: baseline {durations['baseline']:.6f} s, "
        f"this {durations['this']:.6f} s" + (" (equal)" if same else "")
    )


if __name__ == "__main__":
    main()
