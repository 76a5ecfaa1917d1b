"""Throughput of a 10,000-point sweep: rayon on this machine against a Dask LocalCluster.

Run: python python/bench/throughput.py [points]   (needs dask[distributed])

The sweep: the conventional truck's k_px over 2,500 log-spaced values (1e4–1e7 lbf/ft) on the
2.5°, 5°, 10° and 20° curves, 6 in superelevation at balance speed — 10,000 steady solves in
625 library tasks. It runs once with `Model.sweep` (rayon, all cores of one process) and once
with `railcurve.dask.sweep` on a LocalCluster of 2 single-threaded worker processes on
127.0.0.1, checks that the two tables are identical, and prints points per second of each.
"""

import sys
import time

import railcurve as rc
import railcurve.dask as rcd


def main(points=10_000):
    from distributed import Client, LocalCluster

    per_curve = points // 4
    kw = dict(vary=f"k_px=1e4 lbf/ft:1e7 lbf/ft:{per_curve}", log=True, curve_deg=[2.5, 5, 10, 20])
    m = rc.Model("conventional")
    m.sweep(vary="k_px=1e4 lbf/ft:1e7 lbf/ft:2", curve_deg=[10])  # tables into the cache
    t = time.perf_counter()
    local = m.sweep(**kw).to_pandas()
    t_rayon = time.perf_counter() - t
    with LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", dashboard_address="127.0.0.1:0") as cl, Client(cl) as c:
        rcd.sweep(c, m, vary="k_px=1e4 lbf/ft:1e7 lbf/ft:2", curve_deg=[10])  # warm the workers
        t = time.perf_counter()
        dist = rcd.sweep(c, m, **kw).to_pandas()
        t_dask = time.perf_counter() - t
    n = len(local)
    print(f"{n} points: rayon {t_rayon:.2f} s ({n / t_rayon:.0f} points/s); "
          f"Dask LocalCluster 2x1 {t_dask:.2f} s ({n / t_dask:.0f} points/s); "
          f"ratio dask/rayon {t_dask / t_rayon:.2f}; identical tables: {dist.equals(local)}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10_000)
