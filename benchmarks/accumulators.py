"""The threads' force accumulators: each block of rows holding only the rows its pairs reach (this
core, silostudy.dem.stepper.accumulator_rows) against each holding all n (the layout before it).

    python benchmarks/accumulators.py [--rounds 30] [--calls 400] [--bed FILE] [--large 30144]
                                      [--rss-threads 16]

1. Layout, for 1, 2, 4, 8, 16, 32 and 64 blocks (one a thread): the rows of Work.acc and its
   bytes a grain, reached against all n a block, on the settled benchmark bed (4000 grains) and on
   a lattice bed of --large grains in the paper's silo (Rc = 9.5 cm, d = 5.8 mm; its list as
   built, unsettled: memory only).
2. Time on the settled bed, the two layouts taking turns in one process, the order swapped from
   round to round, `--calls` calls a round: the force pass alone (compute_forces, no kick) at one
   thread with 16 blocks (the sum per grain over the blocks, as a 16-thread machine makes it, on
   one core), and whole steps at two threads (one block each, this machine's case). Each mean
   ratio full / reached over rounds carries its 95% t interval. The two layouts give the same
   forces bit for bit (tests/test_engine.py); this checks it on the final states of the steps.
3. Memory: peak RSS a grain at --rss-threads threads (more than this machine's CPUs is fine:
   memory only), between lattice beds of 30144 and 1e5 grains (scaling.py's beds, 20 steps),
   each bed and layout in a process of its own (NUMBA_NUM_THREADS set to the count), after one
   that fills Numba's cache (a process that compiles peaks at the compiler's memory).
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time

import numba
import numpy as np

from silostudy.bench import bench_bed, bench_engine, bench_study, lattice_engine, scaled_study
from silostudy.dem import engine as engine_module
from silostudy.dem.stepper import (ACC_OFFSET, ROW_LAST, accumulator_rows, accumulator_size,
                                   compute_forces)
from silostudy.reduce.intervals import replicate_interval
from silostudy.silo.config import study_from_dict

BLOCKS = (1, 2, 4, 8, 16, 32, 64)


def full_rows(cost_start, row_start, partner, blocks):
    """The layout before: every block's accumulator over all n rows, one after another."""
    rows = accumulator_rows(cost_start, row_start, partner, blocks)
    n = row_start.shape[0] - 1
    rows[:, ROW_LAST] = n - 1
    rows[:, ACC_OFFSET] = np.arange(blocks) * n
    return rows


def layout(e) -> dict:
    """Rows and bytes a grain of the reached layout, and of all n a block, for each count."""
    out = {}
    for blocks in BLOCKS:
        rows = accumulator_size(accumulator_rows(e.cost_start, e.row_start, e.partner, blocks))
        out[blocks] = {"rows": rows, "bytes_a_grain": 48 * rows / e.n,
                       "full_bytes_a_grain": 48 * blocks}
    return out


def in_turns(runs: dict, rounds: int, calls: int) -> dict:
    """Microseconds a call of each run, `rounds` rounds in turns; mean ratio full / reached."""
    times = {k: [] for k in runs}
    for r in range(rounds):
        for k in (tuple(runs) if r % 2 == 0 else tuple(runs)[::-1]):
            t = time.perf_counter()
            runs[k](calls)
            times[k].append((time.perf_counter() - t) / calls * 1e6)
    est = replicate_interval(np.array(times["full"]) / np.array(times["reached"]))
    return {"full_median_us": float(np.median(times["full"])),
            "reached_median_us": float(np.median(times["reached"])),
            "full_over_reached": est.value, "ci95": est.half_width,
            "resolved": bool(abs(est.value - 1.0) > est.half_width)}


def force_pass(e, blocks: int):
    """Runs of the force pass alone with `blocks` blocks, for each layout (springs restored)."""
    grains, pairs, work = e.bundles()
    springs = e.pair_xi.copy(), e.g["wall_xi"].copy()
    works = {}
    for name, make in (("full", full_rows), ("reached", accumulator_rows)):
        rows = make(e.cost_start, e.row_start, e.partner, blocks)
        works[name] = work._replace(acc=np.zeros((accumulator_size(rows), 6)), acc_rows=rows)

    def run(name):
        def calls(k):
            for _ in range(k):
                compute_forces(grains, pairs, e.w, e.contact, e.consts, works[name], 0.0, False)
            e.pair_xi[:], e.g["wall_xi"][:] = springs
        return calls
    return {name: run(name) for name in works}


def steps(engines: dict):
    """e.run(calls) for each engine with its own layout (the engine's accumulator_rows)."""
    def run(name):
        def calls(k):
            saved = engine_module.accumulator_rows
            engine_module.accumulator_rows = full_rows if name == "full" else saved
            try:
                engines[name].run(k)
            finally:
                engine_module.accumulator_rows = saved
        return calls
    return {name: run(name) for name in engines}


def one_rss(n: int, threads: int, name: str) -> float:
    """Peak RSS (MB) of a process that runs 20 steps of scaling.py's lattice bed of n grains."""
    numba.set_num_threads(threads)
    if name == "full":
        engine_module.accumulator_rows = full_rows
    lattice_engine(scaled_study(n)).run(20)
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def rss_a_grain(threads: int) -> dict:
    """KB a grain of each layout between 30144 and 1e5 grains at `threads` threads."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    # a first process fills Numba's cache: one that compiles peaks at its compiler's memory
    subprocess.run([sys.executable, __file__, "--one-rss", f"30144,{threads},reached"], env=env,
                   check=True, capture_output=True)
    out = {}
    for name in ("full", "reached"):
        mb = [float(subprocess.run([sys.executable, __file__, "--one-rss", f"{n},{threads},{name}"],
                                   env=env, check=True, capture_output=True, text=True).stdout)
              for n in (30144, 100000)]
        out[name] = {"peak_rss_mb": mb, "kb_a_grain": (mb[1] - mb[0]) * 1024 / (100000 - 30144)}
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=30)
    ap.add_argument("--calls", type=int, default=400)
    ap.add_argument("--bed", help="a fill.nc of the benchmark study (made when missing)")
    ap.add_argument("--large", type=int, default=30144, help="grains of the large lattice bed")
    ap.add_argument("--rss-threads", type=int, default=16)
    ap.add_argument("--one-rss", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one_rss:
        n, threads, name = a.one_rss.split(",")
        print(one_rss(int(n), int(threads), name))
        return
    study = study_from_dict(bench_study(4000))
    bed = bench_bed(study, a.bed)
    numba.set_num_threads(1)
    e = bench_engine(study, bed)
    e.run(300)
    out = {"layout_settled_4000": layout(e),
           f"layout_lattice_{a.large}": layout(lattice_engine(scaled_study(a.large, 0.095)))}
    passes = force_pass(e, 16)
    for run in passes.values():
        run(2)                                            # compile
    out["force_pass_16_blocks_1_thread"] = in_turns(passes, a.rounds, a.calls)
    threads = min(2, numba.config.NUMBA_NUM_THREADS)
    numba.set_num_threads(threads)
    engines = {k: bench_engine(study, bed) for k in ("full", "reached")}
    runs = steps(engines)
    for run in runs.values():
        run(300)                                          # compile, develop
    out[f"steps_{threads}_threads"] = in_turns(runs, a.rounds, a.calls)
    out["identical"] = all(np.array_equal(engines["full"].g[q], engines["reached"].g[q])
                           for q in ("pos", "vel", "omega"))
    out[f"peak_rss_{a.rss_threads}_threads"] = rss_a_grain(a.rss_threads)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
