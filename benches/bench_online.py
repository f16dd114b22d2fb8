"""Online look-ahead planner: per-push latency, duration against the offline plan over
horizons, and memory of a long stream. Prints tables (medians; a noisy machine).

Run: ``python benches/bench_online.py [--quick] [--write]`` (with knotshift installed or
``PYTHONPATH=python``). ``--write`` puts what it printed into BENCHMARKS.md's section "The online
planner" (between the markers ``ONLINE_BEGIN``/``ONLINE_END``, which ``compare.py --write``
keeps).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import platform
import sys
import time

import numpy as np

import knotshift
from knotshift import examples as ex

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bench_online_hard  # noqa: E402  (the script beside this one)


def rss_mib() -> float:
    """Resident set size of this process in MiB (Linux)."""
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    return float("nan")


METHODS = ("interior-point", "sweep")


def push_latency(n: int, runs: int = 3) -> None:
    """Per-push wall time from Python, ``runs`` streams per method (interleaved, so that a slow
    spell of the host hits both): the median and p99 over all pushes, and each run's median."""
    pts = ex.random_smooth(n, 6, 0)
    print(
        f"push of one 6-D point (random_smooth({n}, 6)), default horizon, after 50 points, "
        f"{runs} runs per method"
    )
    times: dict[str, list[np.ndarray]] = {m: [] for m in METHODS}
    for _ in range(runs):
        for method in METHODS:
            planner = knotshift.OnlinePlanner(1.0, 2.0, dim=6, keep_history=False, method=method)
            t = np.empty(n)
            for k, row in enumerate(pts):
                t0 = time.perf_counter()
                planner.push(row)
                t[k] = time.perf_counter() - t0
            times[method].append(t[50:] * 1e6)  # skip the start-up
    for method in METHODS:
        pooled = np.concatenate(times[method])
        med, p99 = np.median(pooled), np.percentile(pooled, 99)
        per_run = ", ".join(f"{np.median(t):.1f}" for t in times[method])
        print(
            f"  {method:15s} Python-level: median {med:.1f} us, p99 {p99:.1f} us, "
            f"max {np.max(pooled):.1f} us (run medians {per_run} us)"
        )
    print("  (criterion: cargo bench -p knotshift-core --bench plan -- online)")


def horizons(paths: list[str]) -> None:
    factors = [0.25, 0.5, 1.0, 2.0, 4.0]
    for method in METHODS:
        print()
        print(
            f"duration online ({method}) / offline plan ({method}), one point per push, "
            "by horizon; last column: online at H0 / offline interior-point (plan's default)"
        )
        header = (
            f"{'path':14s} {'points':>6s} {'H0 [s]':>7s} "
            + " ".join(f"{f'{f:g} H0':>8s}" for f in factors)
            + f" {'vs IP':>8s}"
        )
        print(header)
        print("-" * len(header))
        for name in paths:
            pts = getattr(ex, name)()
            v, a = ex.DEFAULT_BOUNDS[name]
            off = knotshift.plan(pts, v, a, method=method)
            off_ip = knotshift.plan(pts, v, a)
            h0 = knotshift.OnlinePlanner(v, a, dim=pts.shape[1]).horizon
            cells = []
            at_h0 = float("nan")
            for f in factors:
                on = knotshift.OnlinePlanner(v, a, dim=pts.shape[1], horizon=f * h0, method=method)
                for row in pts:
                    on.push(row)
                on.finish()
                cells.append(f"{on.committed.duration / off.duration:8.3f}")
                if f == 1.0:
                    at_h0 = on.committed.duration / off_ip.duration
            cells.append(f"{at_h0:8.3f}")
            print(f"{name:14s} {len(pts):6d} {h0:7.3g} " + " ".join(cells))
    print("H0 = default horizon 4 max_i V_i / A_i (covers the stopping distance).")
    print("1.000 at long horizons on short paths: nothing was committed before finish, which")
    print("then plans offline.")


def dense(n: int) -> None:
    print()
    print(f"a dense 6-D stream (random_smooth({n}, 6)), one point per push, default horizon")
    pts = ex.random_smooth(n, 6, 0)
    off = knotshift.plan(pts, 1.0, 2.0)
    for method in METHODS:
        on = knotshift.OnlinePlanner(1.0, 2.0, dim=6, method=method)
        for row in pts:
            on.push(row)
        on.finish()
        print(f"  {method:15s} online / offline interior-point: "
              f"{on.committed.duration / off.duration:.4f}")  # fmt: skip


FLOOR_STREAMS = [(3_000, 3_000), (10_000, 10_000), (30_000, 30_000), (100_000, 100_000),
                 (40_000, 1_500), (40_000, 3_000), (100_000, 5_000)]  # fmt: skip


def floor_streams(streams: list[tuple[int, int]]) -> None:
    """Dense CAM streams at the floor: online (thinning) and offline (floor decimation)."""
    print()
    print("dense CAM streams at the floor eta (cam_like(M)[:m], default options and horizon),")
    print("one point per push: plan (floor decimation) and the online planner (thinning), and")
    print("without either (decimate=False: the pushes continue by sweeps at the floor)")
    v, a = ex.DEFAULT_BOUNDS["cam_like"]
    print(f"{'stream':26s} {'plan [s]':>9s} {'online':>9s} {'on/plan':>8s} {'thinned':>8s} "
          f"{'push med/p99 [us]':>18s} | {'plan nd':>9s} {'online nd':>9s} {'nd/nd':>7s} "
          f"{'nd/plan':>7s}")  # fmt: skip
    for total, take in streams:
        pts = ex.cam_like(total)[:take]
        row = []
        for decimate in (True, False):
            off = knotshift.plan(pts, v, a, decimate=decimate)
            on = knotshift.OnlinePlanner(v, a, dim=2, keep_history=False, decimate=decimate)
            lat = np.empty(len(pts))
            end = 0.0
            for k, p in enumerate(pts):
                t0 = time.perf_counter()
                segs = on.push(p)
                lat[k] = time.perf_counter() - t0
                if segs:
                    end = segs[-1].t_end
            for seg in on.finish():
                end = seg.t_end
            row.append((off.duration, end, on.stats["thinned"], lat * 1e6))
        (p1, o1, th, lat), (p0, o0, _, _) = row
        name = f"cam_like({total})[:{take}]"
        print(f"{name:26s} {p1:9.3f} {o1:9.3f} {o1 / p1:8.3f} {th:8d} "
              f"{np.median(lat):8.1f} /{np.percentile(lat, 99):8.1f} | {p0:9.3f} {o0:9.3f} "
              f"{o0 / p0:7.3f} {o0 / p1:7.3f}")  # fmt: skip
    print("nd: decimate=False. on/plan < 1: the streamed motion is shorter than plan's (plan")
    print("thins each floor run by one stride; the stream's stride follows the intervals before")
    print("its tail block). Above 1: short streams that end while the stride still grows.")


def memory(n: int) -> None:
    print()
    print(f"memory of a {n}-point stream (keep_history=False, cam_like path)")
    pts = ex.cam_like(n)
    v, a = ex.DEFAULT_BOUNDS["cam_like"]
    planner = knotshift.OnlinePlanner(v, a, dim=2, keep_history=False)
    print(f"  method {planner.method}")
    marks = {n // 10, n // 4, n // 2, n - 1}
    t0 = time.perf_counter()
    base = rss_mib()
    for k, row in enumerate(pts):
        planner.push(row)
        if k in marks:
            print(f"  after {k + 1:8d} points: RSS {rss_mib():7.1f} MiB (+{rss_mib() - base:.1f})")
    planner.finish()
    dt = time.perf_counter() - t0
    print(f"  {n / dt:,.0f} points/s; {planner.stats['segments']} segments committed")


BENCHMARKS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "BENCHMARKS.md")
ONLINE_BEGIN = "<!-- ONLINE_BEGIN: written by benches/bench_online.py --write -->"
ONLINE_END = "<!-- ONLINE_END -->"


def marked_section(markers: tuple[str, str], title: str, script: str, output: str) -> str:
    """A BENCHMARKS.md section holding one run's output of ``script``, between ``markers``."""
    begin, end = markers
    return (
        f"{begin}\n## {title}\n\n"
        f"One run of `python benches/{script}` (medians; a noisy 2-core machine), as it "
        "printed it.\n\n```\n" + output.rstrip() + f"\n```\n{end}\n"
    )


def replace_marked(text: str, section: str, markers: tuple[str, str], before: str = "") -> str:
    """``text`` with its section between ``markers`` replaced by ``section``; where it has none,
    inserted before the line starting with ``before`` (if given and found), else appended."""
    begin, end = markers
    if begin in text and end in text:
        start = text.index(begin)
        stop = text.index(end) + len(end) + 1
        return text[:start] + section + text[stop:]
    if before and before in text:
        at = text.index(before)
        return text[:at] + section + "\n" + text[at:]
    return text.rstrip("\n") + "\n\n" + section


def online_section(output: str) -> str:
    """The BENCHMARKS.md section holding one run's output, between its markers."""
    return marked_section(
        (ONLINE_BEGIN, ONLINE_END), "The online planner", "bench_online.py", output
    )


def replace_online_section(text: str, section: str) -> str:
    """``text`` with its online section replaced by ``section`` (appended if it has none)."""
    return replace_marked(text, section, (ONLINE_BEGIN, ONLINE_END))


class Tee(io.StringIO):
    """Prints and keeps what was printed."""

    def write(self, s: str) -> int:
        sys.__stdout__.write(s)
        return super().write(s)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--write", action="store_true", help="write BENCHMARKS.md's online section")
    args = ap.parse_args()
    out = Tee()
    with contextlib.redirect_stdout(out):
        print(f"knotshift {knotshift.__version__}, Python {platform.python_version()}, "
              f"{platform.machine()}")  # fmt: skip
        push_latency(2000 if args.quick else 10_000)
        horizons(
            ["triangle", "circle", "figure_eight", "random_smooth"]
            + ([] if args.quick else ["zigzag"])
        )
        dense(500 if args.quick else 2000)
        floor_streams(FLOOR_STREAMS[:2] if args.quick else FLOOR_STREAMS)
        memory(20_000 if args.quick else 100_000)
        if not args.quick:
            print()
            print("the hard stream classes (benches/bench_online_hard.py, which describes them)")
            bench_online_hard.run(list(bench_online_hard.SUITES))
    if args.write:
        if args.quick:
            print("--write needs the full run; nothing written")
            return
        with open(BENCHMARKS, encoding="utf-8") as f:
            text = f.read()
        with open(BENCHMARKS, "w", encoding="utf-8") as f:
            f.write(replace_online_section(text, online_section(out.getvalue())))
        print(f"wrote the online section of {os.path.normpath(BENCHMARKS)}")


if __name__ == "__main__":
    main()
