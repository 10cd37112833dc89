"""Time to coarse-grain one snapshot of a paper-sized bed on a 100 x 100 (r, z) grid.

    python benchmarks/cg_timing.py FILL.nc      (e.g. a fill of ~30000 grains)

Density, momentum and kinetic stress (two passes), then contact stress with the bed's contacts.
"""
import sys
import time

import numpy as np
import xarray as xr

from silostudy.cg.axisymmetric import AxisymmetricCG, Grid


def main(path: str) -> None:
    ds = xr.load_dataset(path)
    pos, vel = ds.position.values, ds.velocity.values
    r = float(ds.radius.values[0])
    mass = float(ds.attrs["density"]) * 4 / 3 * np.pi * r ** 3
    grid = Grid.uniform(float(ds.attrs["silo_radius"]), 0.0, float(pos[:, 2].max()), 100, 100)
    cg = AxisymmetricCG(grid, r)
    cg.compute(pos[:100], vel[:100], mass)   # compile
    t = time.perf_counter()
    cg.compute(pos, vel, mass)
    kinetic = time.perf_counter() - t
    # contacts: every pair closer than 2 r, with a made-up force along the branch (timing only)
    from scipy.spatial import cKDTree
    pairs = np.array(sorted(cKDTree(pos).query_pairs(2 * r)))
    start, end = pos[pairs[:, 0]], pos[pairs[:, 1]]
    force = (start - end) * 1e3
    cg.compute(pos[:100], vel[:100], mass, (start[:10], end[:10], force[:10]))
    t = time.perf_counter()
    cg.compute(pos, vel, mass, (start, end, force))
    total = time.perf_counter() - t
    print(f"{len(pos)} grains, {len(pairs)} contacts, 100 x 100 grid: density + momentum + kinetic "
          f"stress {kinetic:.2f} s; with contact stress {total:.2f} s")


if __name__ == "__main__":
    main(sys.argv[1])
