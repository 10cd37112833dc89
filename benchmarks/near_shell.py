"""Whole steps at several near shells (silostudy.dem.engine.NEAR_FRACTION), one thread.

    python benchmarks/near_shell.py [--scene discharge|settled] [--fractions 0.125,0.0625,0.25]
                                    [--rounds 10] [--steps 400] [--particles 4000] [--bed FILL]

The shell only decides which pairs of the list the force pass visits and how often the list is
split into them; the results are the same bit for bit whatever it is
(tests/test_engine.py::test_visiting_only_the_near_pairs_changes_nothing, and checked here at
the end). One engine a fraction is built from the same state of the standard benchmark bed
(silostudy.bench: settled, or the discharge scene after 3000 steps of flow); in each round every
engine runs --steps steps in turn, the order reversed from round to round, timed in thread CPU
time. Prints each fraction's median microseconds a step, how many steps a split of the list comes
in, and the mean over rounds of the first fraction's time over this one's (below 1: this one is
slower) with its 95% t interval and whether it resolves a difference.
"""
from __future__ import annotations

import argparse
import time

import numba

from silostudy.bench import DEVELOP_STEPS, SCENES, bench_bed, bench_engine, bench_study
from silostudy.dem import engine as engine_module
from silostudy.reduce.intervals import replicate_interval, resolution
from silostudy.silo.config import study_from_dict


def engines_at(fractions, study, bed, scene: str) -> list:
    """One engine a near-shell fraction, all from the same state of the scene."""
    saved = engine_module.NEAR_FRACTION
    engines = []
    try:
        for fraction in fractions:
            engine_module.NEAR_FRACTION = fraction     # read when an engine is made
            e = bench_engine(study, bed, scene)
            e.run(DEVELOP_STEPS[scene])
            engines.append(e)
    finally:
        engine_module.NEAR_FRACTION = saved
    return engines


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", choices=SCENES, default="discharge")
    ap.add_argument("--fractions", default="0.125,0.0625,0.1875,0.25,0.375",
                    help="near shells as fractions of the skin (comma list; the first is the base)")
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--bed", help="a fill.nc of the benchmark study (made when missing)")
    a = ap.parse_args()
    fractions = [float(x) for x in a.fractions.split(",")]
    if any(not 0.0 < f <= 1.0 for f in fractions):
        ap.error(f"--fractions: each in (0, 1] (a fraction of the skin), got {a.fractions}")
    numba.set_num_threads(1)
    study = study_from_dict(bench_study(a.particles))
    engines = engines_at(fractions, study, bench_bed(study, a.bed), a.scene)
    seconds = [[] for _ in fractions]
    splits = [0] * len(fractions)
    for r in range(a.rounds):
        order = range(len(fractions)) if r % 2 == 0 else reversed(range(len(fractions)))
        for k in order:
            e = engines[k]
            before = e.splits
            started = time.thread_time()
            e.run(a.steps)
            seconds[k].append((time.thread_time() - started) / a.steps)
            splits[k] += e.splits - before
        print(f"round {r + 1}: " + ", ".join(f"{f}: {s[-1] * 1e6:.1f} us"
                                             for f, s in zip(fractions, seconds)), flush=True)
    states = {e.g["pos"].tobytes() + e.g["vel"].tobytes() for e in engines}
    print(f"{a.scene}, one thread, {a.rounds} rounds of {a.steps} steps; the same state at every "
          f"shell: {len(states) == 1}")
    for k, fraction in enumerate(fractions):
        est = replicate_interval([b / s for b, s in zip(seconds[0], seconds[k])])
        steps_a_split = a.rounds * a.steps / max(splits[k], 1)
        median = sorted(seconds[k])[len(seconds[k]) // 2] * 1e6
        print(f"  shell {fraction} of the skin: {median:.1f} us a step, a split every "
              f"{steps_a_split:.1f} steps; {fractions[0]} / {fraction}: {est.value:.3f} +- "
              f"{est.half_width:.3f} ({resolution(est.value - 1.0, est.half_width)})")
    if len(states) != 1:
        raise SystemExit("the shells gave different states: the near pairs changed a result")


if __name__ == "__main__":
    main()
