"""Where a neighbour-list rebuild goes: each part of Engine._rebuild timed alone, 1 and 2 threads.

    python benchmarks/rebuild_parts.py [--particles 4000] [--repeats 50]

The standard benchmark bed (silostudy.bench.bench_study, filled once into a temporary folder, or
read from --bed). For each thread count: the whole rebuild, the cell sort, the re-sort of the
grains' arrays (silostudy.dem.neighbours.reordered, and NumPy's fancy indexing of the same
arrays beside it, in the same run), the list build, the carried springs, the walls' near masks
and the approach-speed scans; mean wall-clock microseconds a call over --repeats calls after one
warm-up call. Prints the rebuilds per step of a short run too, to turn a rebuild's cost into a
share of a step.
"""
from __future__ import annotations

import argparse
import json
import time

import numba
import numpy as np

from silostudy.bench import bench_bed, bench_engine, bench_study
from silostudy.dem.engine import GRAIN_FIELDS
from silostudy.dem.neighbours import build_pairs, carry_history, cell_sort, reordered
from silostudy.dem.pairs import pair_max_approach
from silostudy.dem.walls import wall_max_approach
from silostudy.silo.config import study_from_dict


def mean_us(call, repeats: int) -> float:
    call()
    t = time.perf_counter()
    for _ in range(repeats):
        call()
    return (time.perf_counter() - t) / repeats * 1e6


def parts(e, repeats: int) -> dict[str, float]:
    """Microseconds a call of each part of a rebuild, on the engine's current state."""
    g = e.g
    fields = [k for k in GRAIN_FIELDS if g[k].shape[0] == e.n]
    cell = 2.0 * float(g["radius"].max()) + e.skin
    order, cell_of, cell_start, _origin, dims = cell_sort(g["pos"], cell)
    return {
        "whole rebuild": mean_us(e._rebuild, repeats),
        "cell sort": mean_us(lambda: cell_sort(g["pos"], cell), repeats),
        "re-sort (reordered)": mean_us(lambda: [reordered(g[k], order) for k in fields], repeats),
        "re-sort (NumPy fancy indexing)": mean_us(
            lambda: [np.ascontiguousarray(g[k][order]) for k in fields], repeats),
        "list build": mean_us(lambda: build_pairs(g["pos"], g["radius"], e.skin, cell_of,
                                                  cell_start, dims), repeats),
        "carried springs": mean_us(lambda: carry_history(order, e.row_start, e.partner,
                                                         e.row_start, e.partner, e.pair_xi),
                                   repeats),
        "walls near": mean_us(e._mark_walls_near, repeats),
        "approach-speed scans": mean_us(lambda: (
            pair_max_approach(g["pos"], g["vel"], g["radius"], e.row_start, e.partner),
            wall_max_approach(g["pos"], g["vel"], e.w, e.wall_near)), repeats),
    }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=50)
    ap.add_argument("--bed", help="a fill.nc of the benchmark study (made when missing)")
    a = ap.parse_args()
    study = study_from_dict(bench_study(a.particles))
    bed = bench_bed(study, a.bed)
    out = {}
    for threads in (1, 2):
        e = bench_engine(study, bed)
        numba.set_num_threads(threads)
        e.run(300)
        rebuilds0 = e.rebuilds
        e.run(2000)
        per_rebuild = 2000 / max(e.rebuilds - rebuilds0, 1)
        out[threads] = {**parts(e, a.repeats), "steps per rebuild": per_rebuild}
        for k, v in out[threads].items():
            print(f"{threads} thread(s)  {k:32s} {v:9.1f}" + ("" if "steps" in k else " us"))
    print(json.dumps(out))


if __name__ == "__main__":
    main()
