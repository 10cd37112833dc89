"""What each optional part of a scene costs per step, on the standard settled bed (1 thread).

    python benchmarks/optional_costs.py [--particles 4000] [--steps 1000] [--out FILE.json]

Variants, each from the same settled bed: the baseline (closed flat bottom at rest, lateral wall);
+ orientation quaternions; + an orifice rim (a 4 mm hole: rim tests, no grain leaves); + a rotating
bottom (wall velocity in every bottom contact); + contact output (pair forces and wall forces
stored every step); + snapshots (positions, velocities, angular velocities written every 1 ms).
A scene that does not declare a part runs the baseline code path.
"""
from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np


def main() -> None:
    import numba

    from silostudy.bench import bench_bed, bench_study, best_rate
    from silostudy.io import SnapshotWriter
    from silostudy.runner import SNAPSHOT_FIELDS, snapshot_values
    from silostudy.silo.config import study_from_dict
    from silostudy.silo.geometry import silo_walls
    from silostudy.silo.protocol import silo_engine

    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=1000)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    numba.set_num_threads(1)
    study = study_from_dict(bench_study(a.particles))
    tmp = tempfile.mkdtemp()
    filled = bench_bed(study)
    state = (filled.position.values, filled.velocity.values, filled.angular_velocity.values)

    def build(walls=None, **kw):
        e = silo_engine(study, *state, walls or silo_walls(study.silo_radius), **kw)
        return e

    def timed(e, per_chunk=None, chunk=100):
        """ns per grain-step, best of 3."""
        e.run(20)
        return 1e9 / best_rate(e, a.steps, between=per_chunk, chunk=chunk)

    results = {}
    results["baseline"] = timed(build())
    e = build()
    e.g["quat"] = np.tile([1.0, 0.0, 0.0, 0.0], (e.n, 1))
    results["orientation quaternions"] = timed(e)
    results["orifice rim (4 mm hole)"] = timed(build(silo_walls(study.silo_radius, 0.004)))
    results["rotating bottom (1 Hz)"] = timed(build(silo_walls(study.silo_radius, 0.0,
                                                              2 * math.pi)))
    results["contact output"] = timed(build(contact_output=True))
    e = build()
    fields = ("position", "velocity", "angular_velocity")
    writer = SnapshotWriter(Path(tmp) / "snap.nc", e.n_total,
                            {f: SNAPSHOT_FIELDS[f] for f in fields}, {})
    results["snapshots every 1 ms"] = timed(
        e, lambda eng: writer.append(eng.time, snapshot_values(eng, fields)), chunk=100)
    writer.close()
    base = results["baseline"]
    out = {k: {"ns_per_grain_step": v, "relative": v / base} for k, v in results.items()}
    from silostudy.bench import print_and_save
    print_and_save(out, a.out)


if __name__ == "__main__":
    main()
