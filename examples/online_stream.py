"""Stream a path into the online planner in chunks and print the committed segments as they
appear, then compare with the offline plan of the same points.

Run: ``python examples/online_stream.py``
"""

import numpy as np

import knotshift
from knotshift import examples as ex

points = ex.figure_eight(120)  # a CAM stream, say, arriving 10 points at a time
planner = knotshift.OnlinePlanner(vmax=1.0, amax=2.0, dim=2)
print(f"horizon {planner.horizon:.3f} s (default: covers the stopping distance)")

for chunk in np.array_split(points, 12):
    for seg in planner.push(chunk):
        print(f"  committed {seg}")
for seg in planner.finish():
    print(f"  committed {seg} (finish)")

online = planner.committed
# The same stream continued by the paper's sweeps instead of the (default) warm-started barrier.
by_sweeps = knotshift.OnlinePlanner(vmax=1.0, amax=2.0, dim=2, method="sweep")
for chunk in np.array_split(points, 12):
    by_sweeps.push(chunk)
by_sweeps.finish()
best = knotshift.plan(points, vmax=1.0, amax=2.0)
print(f"online  duration {online.duration:.3f} s (interior-point)")
print(f"offline duration {best.duration:.3f} s (plan, interior-point)")
print(f"online / offline = {online.duration / best.duration:.3f}")
print(f"online by sweeps / offline = {by_sweeps.committed.duration / best.duration:.3f}")
print(
    f"max |v|/V = {np.max(online.max_velocity()):.4f}, max |a|/A = "
    f"{np.max(online.max_acceleration() / 2.0):.4f}"
)
