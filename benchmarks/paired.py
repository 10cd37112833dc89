"""Two versions of silostudy timed side by side, one per core, then swapped: an A/B test that the
machine's slow spells cannot bias (both versions live through the same spell).

    python benchmarks/paired.py --base HEAD~1 [--new WORKTREE] [--rounds 3] [--skin 0.1]
                                [--threads 1] [--turns] [--scene settled|discharge]

Checks `--base` out into a temporary git worktree (`--new` defaults to this working tree), fills
the standard benchmark bed once, and in each round runs the serial settled-bed benchmark of both
versions at the same time, `base` on core 0 and `new` on core 1, then the other way round. Prints
every round's best-of-3 rate and the ratio new / base per pair, then the mean ratio with its
95% t interval over pairs and whether it resolves a change. Needs two cores and `taskset`.
With --threads 2 each version runs alone on both cores with two threads, the two taking turns
(base then new, then new then base, in each round): a pair is two runs back to back.
--turns does the same serially: each version alone on core 0, the other core idle. Use it where
the machine's two CPUs share one core (benchmarks/second_cpu.py gains well below 2 there): side
by side, each version then runs on half a core, at a pace set by what the other one does.
--scene discharge times the discharge scene instead (silostudy.bench.bench_engine: the orifice
open, the bottom turning, the sink below), after 3000 steps of flow, per grain in the silo, as
compare_liggghts.py times it (best of 3 x 2000 steps, the flow going on between them).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one(bed: str, skin: float, threads: int = 1, scene: str = "settled") -> float:
    """Settled-bed rate (best of 3 x 2000 steps) of the silostudy on sys.path, or the discharge
    scene's after 3000 steps of flow."""
    import numba
    import xarray as xr

    from silostudy.bench import bench_study, best_rate
    from silostudy.silo.config import study_from_dict
    from silostudy.silo.geometry import silo_walls
    from silostudy.silo.protocol import fill
    try:
        from silostudy.silo.protocol import silo_engine
    except ImportError:       # versions before the silo's engine builder was public
        from silostudy.silo.protocol import _engine as silo_engine

    study = study_from_dict(bench_study(4000, skin))
    if not Path(bed).exists():
        fill(study, 1, bed, log=open(os.devnull, "w"))
    f = xr.load_dataset(bed)
    numba.set_num_threads(threads)
    if scene == "discharge":
        from silostudy.bench import bench_engine
        e = bench_engine(study, f, "discharge")
        e.run(3000)
        return best_rate(e, 2000)
    e = silo_engine(study, f.position.values, f.velocity.values, f.angular_velocity.values,
                    silo_walls(study.silo_radius))
    e.run(300)
    return best_rate(e, 2000)


def launch(src: Path, core: int, bed: str, skin: float, threads: int = 1,
           scene: str = "settled") -> subprocess.Popen:
    """One timing run of the tree `src`: on `core` serially, or on cores 0-1 with two threads."""
    env = {**os.environ, "PYTHONPATH": str(src), "OPENBLAS_NUM_THREADS": "1"}
    cores = str(core) if threads == 1 else ",".join(str(c) for c in range(threads))
    return subprocess.Popen(["taskset", "-c", cores, sys.executable, __file__, "--one", bed,
                             "--skin", str(skin), "--threads", str(threads), "--scene", scene],
                            env=env,
                            stdout=subprocess.PIPE, text=True)


def rate(proc: subprocess.Popen) -> float:
    out, _ = proc.communicate()
    return float(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--base", help="git revision to compare against")
    ap.add_argument("--new", default=str(ROOT), help="source tree of the new version")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--skin", type=float, default=0.1, help="neighbour skin in grain diameters")
    ap.add_argument("--threads", type=int, default=1, choices=(1, 2),
                    help="1: both versions at once, one core each; 2: in turn, two threads each")
    ap.add_argument("--turns", action="store_true",
                    help="serially too, the versions in turn, each alone (not side by side)")
    ap.add_argument("--scene", default="settled", choices=("settled", "discharge"))
    ap.add_argument("--one", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one:
        print(one(a.one, a.skin, a.threads, a.scene))
        return
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(base),
                        a.base], check=True)
        try:
            srcs = {"base": base / "src", "new": Path(a.new) / "src"}
            bed = str(Path(tmp) / "bed.nc")
            for name in srcs:      # compile each version once, and make the bed
                rate(launch(srcs[name], 0, bed, a.skin, scene=a.scene))
            rows = []
            for _ in range(a.rounds):
                if a.threads == 1 and not a.turns:
                    for cores in ((0, 1), (1, 0)):
                        procs = {n: launch(srcs[n], c, bed, a.skin, scene=a.scene)
                                 for n, c in zip(srcs, cores)}
                        r = {n: rate(p) for n, p in procs.items()}
                        rows.append({"base_core": cores[0], **r, "ratio": r["new"] / r["base"]})
                        print(json.dumps(rows[-1]), flush=True)
                    continue
                for turn in (("base", "new"), ("new", "base")):
                    r = {n: rate(launch(srcs[n], 0, bed, a.skin, a.threads, a.scene))
                         for n in turn}
                    rows.append({"first": turn[0], **r, "ratio": r["new"] / r["base"]})
                    print(json.dumps(rows[-1]), flush=True)
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)])
    from silostudy.reduce.intervals import replicate_interval   # this tree's, not the base's
    ratios = [r["ratio"] for r in rows]
    est = replicate_interval(ratios)
    print(json.dumps({"pairs": len(rows), "new_faster_in": sum(x > 1 for x in ratios),
                      "median_ratio": statistics.median(ratios), "mean_ratio": est.value,
                      "mean_ratio_ci95": est.half_width,
                      "resolved": bool(abs(est.value - 1.0) > est.half_width)}, indent=1))


if __name__ == "__main__":
    main()
