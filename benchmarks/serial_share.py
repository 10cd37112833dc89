"""The serial share of a step, and the most p real cores could gain over one (Amdahl's bound).

    python benchmarks/serial_share.py [--scene settled|discharge] [--rounds 10] [--steps 1500]
                                      [--particles 4000] [--bed FILL] [--json]

One thread, wall clock. The standard benchmark bed (silostudy.bench.bench_study, filled once into
a temporary folder, or read from --bed), settled or in the discharge scene of
compare_liggghts.py (after 3000 steps of flow). Each round runs --steps steps with
Engine.run and times the whole run (T) and the time spent inside the kernels that run in
parallel with more threads (P): `advance` (every step's passes, drifts, list tests and splits;
less the cost of a call that makes no step, timed apart: unboxing the bundles is serial) and, at
each rebuild, the re-sort of the grains' arrays, the list build, the carried springs, the walls'
near masks, the split into near pairs, the approach-speed scans and the blocks' layout. What is
left, S = T - P, runs serially whatever the thread count: the rebuild's serial kernels (the
split at the sink, the cell sort and the row costs, each timed and printed), the Python between
the kernels and the calls into them (`python_us`: mostly the first call of each NumPy
operation after the step's kernels have filled the caches, several times its warm cost). Per
round: the serial share s = S / T and Amdahl's bound T / (S + P / p) for p = 2 and 16 cores;
their means over rounds with 95% t intervals, and whether the two-core bound leaves room for
the 1.9x of two threads over one (silostudy.bench.TWO_THREAD_TARGET; resolved above or below
it, or not resolved).

The bound is an upper one: the parallel kernels' own serial bits (a prefix over blocks, say)
count as parallel here, and what p cores lose when they run together (the memory and caches
they share, blocks that do not finish together, the start of each parallel region) is not in
it. It needs one thread only, so a machine whose CPUs are hardware threads of one core measures
it as well as one with real cores: it says how far the code's own structure lets p cores go.
"""
from __future__ import annotations

import argparse
import json
import time

import numba

from silostudy.bench import (DEVELOP_STEPS, SCENES, TWO_THREAD_TARGET, bench_bed, bench_engine,
                             bench_study)
from silostudy.dem import engine as engine_module
from silostudy.reduce.intervals import replicate_interval, resolution
from silostudy.silo.config import study_from_dict

#: kernels of silostudy.dem.engine that run in parallel with more than one thread
PARALLEL = ("advance", "reordered", "build_pairs", "carry_history", "walls_near", "split_near",
            "pair_max_approach", "wall_max_approach", "accumulator_rows")
#: kernels that run serially whatever the thread count
SERIAL = ("split_at_height", "cell_sort", "row_costs")
CORES = (2, 16)


class Clock:
    """Wall-clock seconds and calls of the engine's kernels, by name, while installed."""

    def __init__(self, names):
        self.names = names
        self.seconds = dict.fromkeys(names, 0.0)
        self.calls = dict.fromkeys(names, 0)
        self.saved = {}

    def _timed(self, name, kernel):
        def call(*args, **kw):
            started = time.perf_counter()
            out = kernel(*args, **kw)
            self.seconds[name] += time.perf_counter() - started
            self.calls[name] += 1
            return out
        return call

    def __enter__(self):
        for name in self.names:
            self.saved[name] = getattr(engine_module, name)
            setattr(engine_module, name, self._timed(name, self.saved[name]))
        return self

    def __exit__(self, *exc):
        for name, kernel in self.saved.items():
            setattr(engine_module, name, kernel)


def empty_call_seconds(e, repeats: int = 2000) -> float:
    """Mean seconds of a call of `advance` that makes no step (its bundles unboxed, nothing run)."""
    grains, pairs, work = e.bundles()
    args = (0, False, grains, pairs, e.w, e.contact, e.consts, work)
    engine_module.advance(*args)
    started = time.perf_counter()
    for _ in range(repeats):
        engine_module.advance(*args)
    return (time.perf_counter() - started) / repeats


def one_round(e, steps: int, empty_call: float) -> dict:
    """Times of one round of `steps` steps (seconds a step, and the shares)."""
    rebuilds = e.rebuilds
    with Clock(PARALLEL + SERIAL) as clock:
        started = time.perf_counter()
        e.run(steps)
        whole = time.perf_counter() - started
    parallel = sum(clock.seconds[k] for k in PARALLEL) - clock.calls["advance"] * empty_call
    serial = whole - parallel
    out = {"step_us": whole / steps * 1e6, "serial_us": serial / steps * 1e6,
           "serial_share": serial / whole,
           "steps_per_rebuild": steps / max(e.rebuilds - rebuilds, 1),
           "advance_calls": clock.calls["advance"]}
    for p in CORES:
        out[f"bound_{p}"] = whole / (serial + parallel / p)
    for k in SERIAL:
        out[f"{k}_us"] = clock.seconds[k] / steps * 1e6
    out["calls_us"] = clock.calls["advance"] * empty_call / steps * 1e6
    out["python_us"] = out["serial_us"] - out["calls_us"] - sum(out[f"{k}_us"] for k in SERIAL)
    return out


def verdict(bound: float, half_width: float) -> str:
    """Whether the serial parts leave room for TWO_THREAD_TARGET on two cores (resolved?)."""
    state = f"bound {bound:.3f} +- {half_width:.3f}"
    if resolution(bound - TWO_THREAD_TARGET, half_width) != "resolved":
        return (f"not resolved whether the serial parts allow {TWO_THREAD_TARGET}x on two cores "
                f"({state})")
    if bound > TWO_THREAD_TARGET:
        return (f"the serial parts allow {TWO_THREAD_TARGET}x on two cores ({state}, resolved "
                "above it)")
    return (f"the serial parts alone stop two cores short of {TWO_THREAD_TARGET}x ({state}, "
            "resolved below it)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--scene", choices=SCENES, default="discharge")
    ap.add_argument("--rounds", type=int, default=10)
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--bed", help="a fill.nc of the benchmark study (made when missing)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    numba.set_num_threads(1)
    study = study_from_dict(bench_study(a.particles))
    e = bench_engine(study, bench_bed(study, a.bed), a.scene)
    e.run(DEVELOP_STEPS[a.scene])
    empty_call = empty_call_seconds(e)
    rounds = []
    for r in range(a.rounds):
        rounds.append(one_round(e, a.steps, empty_call))
        print(f"round {r + 1}: {rounds[-1]['step_us']:.1f} us a step, serial "
              f"{rounds[-1]['serial_us']:.2f} us ({100 * rounds[-1]['serial_share']:.2f}%), "
              f"{e.n} grains", flush=True)
    summary = {"scene": a.scene, "grains_at_end": e.n, "steps_a_round": a.steps,
               "empty_call_us": empty_call * 1e6}
    for key in rounds[0]:
        est = replicate_interval([r[key] for r in rounds])
        summary[key] = [est.value, est.half_width]
    print(f"{a.scene}, one thread, {a.rounds} rounds of {a.steps} steps (mean +- 95% t interval):")
    for key in rounds[0]:
        value, half = summary[key]
        print(f"  {key:24s} {value:10.4f} +- {half:.4f}")
    summary["verdict"] = verdict(*summary["bound_2"])
    print(summary["verdict"])
    if a.json:
        print(json.dumps(summary))


if __name__ == "__main__":
    main()
