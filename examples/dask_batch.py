"""Plan more paths than one process should hold: spread knotshift.plan over a Dask cluster.

`Trajectory` pickles, so the same call that `knotshift.plan_many` makes on one machine's cores
maps over workers of a Dask cluster (here a local one; point `Client` at a real scheduler for a
cluster). Run: ``python examples/dask_batch.py`` (needs ``pip install "dask[distributed]"``).
"""

import numpy as np
from dask.distributed import Client, LocalCluster

import knotshift
from knotshift import examples as ex


def main() -> None:
    paths = [ex.random_smooth(300, 6, seed) for seed in range(16)]
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster:
        with Client(cluster) as client:
            futures = client.map(knotshift.plan, paths, vmax=1.0, amax=2.0)
            trajectories = client.gather(futures)
    local = knotshift.plan_many(paths, 1.0, 2.0)
    same = all(a == b for a, b in zip(trajectories, local))
    durations = np.array([t.duration for t in trajectories])
    print(f"{len(trajectories)} paths planned on the cluster; durations {durations.min():.3f} "
          f"to {durations.max():.3f} s; identical to plan_many: {same}")  # fmt: skip
    if not same:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
