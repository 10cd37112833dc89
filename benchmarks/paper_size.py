"""Pace and memory of a discharge at the paper's size (N = 30144, Rc/d = 16.4): one job alone,
and two jobs at once (the packing of `snakemake -j2` with `threads: 1`).

    python benchmarks/paper_size.py --fill results/paper_silo/fill/<hash>/seed1.nc \
        [--config config/paper_silo.yaml] [--steps 2000] [--rounds 2] [--out FILE.json]

Every job is a process of its own: config/paper_silo.yaml's discharge engine on a paper_silo
fill (springs as the config says), the 36 mm orifice, the bottom at 1 Hz. It runs --steps steps
once to warm up and then times --steps more (particle-steps/s: grains x steps / wall time).
Serial and packed take turns for --rounds rounds; each figure is the median over rounds, with
every round printed. Memory: a job's peak RSS, and the KB a grain as the difference of the peak
RSS of the full bed and of a bed of its lowest 300 grains (the interpreter, Numba and its
compiled code cancel), over the grains between.
"""
from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time

SMALL = 300


def one(config: str, fill: str, steps: int, grains: int | None, diameter: float,
        frequency: float) -> dict:
    """One job in this process: its pace and peak RSS."""
    import math

    import numpy as np
    import xarray as xr

    from silostudy.silo.config import load_study
    from silostudy.silo.geometry import silo_walls
    from silostudy.silo.protocol import discharge_engine, set_threads, silo_engine

    study = load_study(config)
    set_threads(study)
    filled = xr.load_dataset(fill)
    walls = silo_walls(study.silo_radius, diameter, 2 * math.pi * frequency, study.rim_sides)
    if grains is None:
        engine = discharge_engine(study, filled, walls, sink_z=-study.sink_depth)
    else:
        low = np.argsort(filled.position.values[:, 2])[:grains]
        engine = silo_engine(study, filled.position.values[low], filled.velocity.values[low],
                             filled.angular_velocity.values[low], walls,
                             sink_z=-study.sink_depth)
    engine.run(steps)                                   # warm: Numba's cache, the first lists
    work, t = engine.particle_steps, time.perf_counter()
    engine.run(steps)
    seconds = time.perf_counter() - t
    return {"grains": engine.n, "rate": (engine.particle_steps - work) / seconds,
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def jobs(a, count: int, grains: int | None = None) -> list[dict]:
    """`count` jobs at once, each a process; their results."""
    cmd = [sys.executable, __file__, "--one", "--config", a.config, "--fill", a.fill,
           "--steps", str(a.steps), "--diameter", str(a.diameter), "--frequency",
           str(a.frequency)] + (["--grains", str(grains)] if grains else [])
    procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True) for _ in range(count)]
    out = []
    for p in procs:
        stdout, _ = p.communicate()
        if p.returncode:
            raise RuntimeError(f"a job failed: {' '.join(cmd)}")
        out.append(json.loads(stdout.splitlines()[-1]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="config/paper_silo.yaml")
    ap.add_argument("--fill", required=True, help="a fill.nc of that config")
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--diameter", type=float, default=0.036)
    ap.add_argument("--frequency", type=float, default=1.0)
    ap.add_argument("--grains", type=int, default=None, help=argparse.SUPPRESS)
    ap.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--out", help="write the figures (JSON) here too")
    a = ap.parse_args()
    if a.one:
        print(json.dumps(one(a.config, a.fill, a.steps, a.grains, a.diameter, a.frequency)))
        return
    serial, packed = [], []
    for r in range(a.rounds):
        s = jobs(a, 1)[0]
        p = jobs(a, 2)
        serial.append(s)
        packed.append(p)
        print(f"round {r + 1}: alone {s['rate']:.3g} particle-steps/s; two at once "
              f"{p[0]['rate']:.3g} and {p[1]['rate']:.3g}", file=sys.stderr)
    small = jobs(a, 1, SMALL)[0]
    n = serial[0]["grains"]
    rss = statistics.median(s["peak_rss_mb"] for s in serial)
    figures = {
        "grains": n,
        "rate_alone": statistics.median(s["rate"] for s in serial),
        "rate_packed_per_job": statistics.median(x["rate"] for p in packed for x in p),
        "rate_packed_total": statistics.median(sum(x["rate"] for x in p) for p in packed),
        "rounds_alone": [s["rate"] for s in serial],
        "rounds_packed": [[x["rate"] for x in p] for p in packed],
        "peak_rss_mb": rss,
        "peak_rss_mb_small_bed": small["peak_rss_mb"],
        "kb_a_grain": (rss - small["peak_rss_mb"]) * 1024 / (n - small["grains"]),
    }
    text = json.dumps(figures, indent=1)
    print(text)
    if a.out:
        from silostudy.io import write_text
        write_text(text, a.out)


if __name__ == "__main__":
    main()
