"""What a second CPU gives compute-bound work on this machine now: a perfectly parallel loop.

    python benchmarks/second_cpu.py [--rounds 10]

Each of two workers runs the same vector arithmetic (multiply-adds over 512 doubles of its own,
which stay in L1 even when both workers share one core's L1) for a fixed number of sweeps; no
memory is shared, nothing waits. One thread runs both workers one after the other, two threads
one each, in turns within a round. Their rate ratio is the most any code's two threads can gain
here: 2 on two free cores; about 1 when the machine's two CPUs are hardware threads of one core
(their vector units are shared), or when a neighbour on the host takes a core. On the virtual
machine of session 15 (AMD EPYC, Zen 4) it wandered from sitting to sitting between ~1.1 and
~1.96, while a latency-bound loop (a chain of dependent square roots and additions, a scratch
test) gained 2.0 in its one sitting: what two hardware threads of one core would show. benchmarks/compare_liggghts.py times it in each round
beside silostudy's two threads, so that their scaling can be read against what the machine
allowed in the same round.
"""
from __future__ import annotations

import argparse
import json
import time

import numba
import numpy as np
from numba import njit, prange

#: doubles a worker sweeps (8 KB for each of its two arrays)
WIDTH = 512


@njit(parallel=True, fastmath=True)
def _sweeps(sweeps, a, b):
    for t in prange(a.shape[0]):
        for _ in range(sweeps):
            for k in range(a.shape[1]):
                a[t, k] = a[t, k] * 0.999 + b[t, k] * (1e-3 + 1e-7 * a[t, k])
    return a[0, 0]


def sweeps_for(seconds: float) -> int:
    """Sweeps of both workers that take about `seconds` of wall clock on two threads."""
    a = np.ones((2, WIDTH))
    b = np.ones((2, WIDTH))
    was = numba.get_num_threads()
    numba.set_num_threads(2)
    _sweeps(1, a, b)
    sweeps = 1000
    t = time.perf_counter()
    _sweeps(sweeps, a, b)
    numba.set_num_threads(was)
    return max(1000, int(sweeps * seconds / max(time.perf_counter() - t, 1e-9)))


def sweep_rate(sweeps: int, threads: int) -> float:
    """Sweeps a second of both workers' `sweeps` with `threads` threads (numba's thread count is
    left at `threads`)."""
    a = np.ones((2, WIDTH))
    b = np.ones((2, WIDTH))
    numba.set_num_threads(threads)
    t = time.perf_counter()
    _sweeps(sweeps, a, b)
    return 2 * sweeps / (time.perf_counter() - t)


def second_cpu_rates(seconds: float = 0.3) -> tuple[float, float]:
    """Sweeps a second with one thread and with two (each ~`seconds` of wall clock), both
    workers' sweeps counted; numba's thread count is left as it was found."""
    a = np.ones((2, WIDTH))
    b = np.ones((2, WIDTH))
    was = numba.get_num_threads()
    _sweeps(1, a, b)
    sweeps = 1000
    t = time.perf_counter()
    _sweeps(sweeps, a, b)
    sweeps = max(1000, int(sweeps * seconds / max(time.perf_counter() - t, 1e-9) / 2))
    rates = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        t = time.perf_counter()
        _sweeps(sweeps, a, b)
        rates.append(2 * sweeps / (time.perf_counter() - t))
    numba.set_num_threads(was)
    return rates[0], rates[1]


def main() -> None:
    from silostudy.reduce.intervals import replicate_interval

    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=10)
    a = ap.parse_args()
    scaling = []
    for _ in range(a.rounds):
        one, two = second_cpu_rates()
        scaling.append(two / one)
        print(f"two threads / one: {scaling[-1]:.3f}", flush=True)
    est = replicate_interval(scaling)
    print(json.dumps({"rounds": a.rounds, "second_cpu_gain": est.value,
                      "second_cpu_gain_ci95": est.half_width, "min": min(scaling),
                      "max": max(scaling)}))


if __name__ == "__main__":
    main()
