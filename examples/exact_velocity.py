"""Sparse programmed points, where the velocity binds between them: the paper's control-polygon
velocity bound against the exact one (``exact_velocity=True``), with the velocity's largest
value by dense evaluation, so that both are seen to hold V while the exact one is faster.

Run: ``python examples/exact_velocity.py``
"""

import time

import numpy as np

import knotshift

# The corners of a pocket outline and a few points on its arcs, in mm, as a CAM system would
# send them (V = 50 mm/s per axis, A = 500 mm/s^2).
corners = np.array([[0, 0], [60, 0], [80, 20], [80, 50], [60, 70], [20, 70], [0, 50], [0, 0]])
points = np.vstack([np.linspace(a, b, 4, endpoint=False) for a, b in zip(corners, corners[1:])])
points = np.vstack([points, corners[-1:]]).astype(float)
vmax, amax = 50.0, 500.0

for exact in (False, True):
    t0 = time.perf_counter()
    traj = knotshift.plan(points, vmax, amax, exact_velocity=exact)
    ms = (time.perf_counter() - t0) * 1e3
    t = np.linspace(0.0, traj.duration, 20_001)
    speed = np.abs(traj(t, nu=1)).max(axis=0)
    polygon = np.abs(3.0 * traj.derivative_control_points()[0]).max(axis=0)
    bound = "exact  " if exact else "polygon"
    print(
        f"{bound} bound: duration {traj.duration:.4f} s, planned in {ms:.2f} ms; largest "
        f"|v| per axis {speed.round(3)} (V = {vmax:g}); velocity control polygon "
        f"{polygon.round(3)}"
    )
    assert np.all(speed <= vmax * (1 + 1e-9)) and traj.verify().ok
