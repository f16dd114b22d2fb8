"""Scale and threads (issue 7): planning time and peak memory of very long paths, flat memory
of a very long online stream, and two threads planning at once against one.

Run: ``python benches/bench_scale.py [--quick]``. Each measurement runs in a fresh subprocess so
that its peak RSS is its own.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

CHILD = r"""
import json, resource, sys, time
import knotshift
from knotshift import examples as ex
kind, n = sys.argv[1], int(sys.argv[2])
t0 = time.perf_counter()
if kind == "plan":
    pts = ex.cam_like(n)
    base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t0 = time.perf_counter()
    traj = knotshift.plan(pts, 100.0, 1000.0)
    out = {"seconds": time.perf_counter() - t0, "sweeps": traj.stats.sweeps,
           "removed": traj.stats.knots_removed, "ok": traj.verify().ok}
elif kind == "stream":
    planner = knotshift.OnlinePlanner(100.0, 1000.0, dim=2, keep_history=False)
    chunk = 10_000
    pts = ex.cam_like(chunk + 1)
    rss = []
    done = 0
    offset = 0.0
    while done < n:
        # A spiral of growing radius: shift each chunk so the stream keeps going.
        for row in pts[1:]:
            planner.push(row + offset)
        offset += 10.0
        done += chunk
        if done % (n // 5) == 0:
            rss.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    out = {"seconds": time.perf_counter() - t0, "rss_mib_at_fifths": rss,
           "segments": planner.stats["segments"]}
out["peak_rss_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps(out))
"""

THREADS = r"""
import json, sys, threading, time
import knotshift
from knotshift import examples as ex
paths = [ex.random_smooth(20_000, 6, s) for s in range(4)]
def run(ps):
    for p in ps:
        knotshift.plan(p, 1.0, 2.0)
reps = []
for _ in range(3):
    t0 = time.perf_counter(); run(paths); one = time.perf_counter() - t0
    ts = [threading.Thread(target=run, args=(paths[k::2],)) for k in range(2)]
    t0 = time.perf_counter()
    [t.start() for t in ts]; [t.join() for t in ts]
    two = time.perf_counter() - t0
    t0 = time.perf_counter(); knotshift.plan_many(paths, 1.0, 2.0); many = time.perf_counter() - t0
    reps.append((one, two, many))
reps.sort()
one, two, many = reps[len(reps) // 2]
print(json.dumps({"one_thread": one, "two_threads": two, "plan_many": many}))
"""


def child(code: str, *args: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, check=True
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    sizes = [10_000, 100_000] if args.quick else [10_000, 100_000, 1_000_000]
    print("offline plan of the CAM-like path (2-D, vmax 100, amax 1000), one process each")
    print(
        f"{'points':>10s} {'time [s]':>9s} {'sweeps':>6s} {'removed':>8s} {'peak RSS [MiB]':>15s}"
    )
    for n in sizes:
        r = child(CHILD, "plan", str(n))
        print(f"{n:10d} {r['seconds']:9.3f} {r['sweeps']:6d} {r['removed']:8d} "
              f"{r['peak_rss_mib']:15.1f}   verify ok: {r['ok']}")  # fmt: skip
    n = 200_000 if args.quick else 10_000_000
    t0 = time.perf_counter()
    r = child(CHILD, "stream", str(n))
    print(f"\nonline stream of {n:,} points (keep_history=False): {r['seconds']:.1f} s, "
          f"{n / r['seconds']:,.0f} points/s, RSS at each fifth [MiB]: "
          f"{', '.join(f'{x:.1f}' for x in r['rss_mib_at_fifths'])}")  # fmt: skip
    r = child(THREADS)
    print("\nfour 20,000-point 6-D paths (medians of 3):")
    print(f"  one thread {r['one_thread']:.3f} s, two threads {r['two_threads']:.3f} s "
          f"(speed-up {r['one_thread'] / r['two_threads']:.2f}x), plan_many "
          f"{r['plan_many']:.3f} s ({r['one_thread'] / r['plan_many']:.2f}x)")  # fmt: skip
    print(f"(total {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
