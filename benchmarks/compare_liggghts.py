"""silostudy versus LIGGGHTS on the same settled bed, same machine, same run.

    python benchmarks/compare_liggghts.py [--particles 4000] [--steps 2000] [--rounds 3]
                                          [--skins 0.1] [--out FILE.json]

Needs the `liggghts` executable (Debian: apt-get install liggghts). Makes the bed with
`silostudy fill` (the standard benchmark scene), writes it as a LIGGGHTS data file, times LIGGGHTS
(serial) on it, then silostudy with 1 and 2 threads on the same bed, and prints particle-steps/s.
The two codes take turns for --rounds rounds and each keeps its best round (the ratios are also
given per round, with a 95% t interval over rounds, and as the per-round ratios' geometric
mean with its 95% interval, `*_per_round_geometric` [value, low, high]: the arithmetic mean of
ratios rises with the noise of their denominators, the geometric one does not), so a slow spell
of the machine does not favour either. The discharge scene (30 mm orifice, bottom at 1 Hz) is
timed on the same bed in the same rounds, per grain in the silo. --skins: silostudy's neighbour skins (grain diameters) to
time, serially, on the same bed (LIGGGHTS keeps its 2 mm skin); --discharge-skins the same for
the discharge scene, whose fast grains below the orifice trigger a rebuild every ~75 steps.
Each round also times the two scenes in one process, advanced in turn in chunks of
--steps / 8 steps, 16 each (discharge_over_settled_interleaved): the same spells of the machine for both, which the
round's separate timings (discharge_over_settled_per_round) do not share. Each round also times benchmarks/second_cpu.py (a
perfectly parallel, compute-bound loop at one and two threads) right after silostudy's two
threads: second_cpu_gain well below 2 says the machine's two CPUs share a core or a host
neighbour takes one, so that two-thread figures from it say little about two real cores.
Each round also times two threads over one on the settled bed with two engines in one process
(one run with each thread count), in turn in 16 chunks of --steps / 8 steps, each turn followed
by second_cpu.py's two loops at one and two threads (thread_scaling_interleaved,
second_cpu_gain_interleaved, latency_chain_gain_interleaved): the machine's spells shared by
both thread counts and by the loops.
"""
from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from second_cpu import LOOPS, second_cpu_rates, sweep_rate, sweeps_for

from silostudy.bench import (TWO_THREAD_TARGET, bench_bed, bench_engine, bench_study, best_rate,
                             print_and_save)
from silostudy.reduce.intervals import geometric_interval, replicate_interval
from silostudy.silo.config import study_from_dict

HERE = Path(__file__).parent


def write_data(path: Path, pos: np.ndarray, diameter: float, density: float, rc: float) -> None:
    top = pos[:, 2].max() + 0.05
    lines = ["LIGGGHTS data file of a silostudy bed", "", f"{len(pos)} atoms", "1 atom types", "",
             f"{-rc - 0.01} {rc + 0.01} xlo xhi", f"{-rc - 0.01} {rc + 0.01} ylo yhi",
             f"-0.01 {top} zlo zhi", "", "Atoms", ""]
    lines += [f"{i + 1} 1 {diameter} {density} {x:.9e} {y:.9e} {z:.9e}"
              for i, (x, y, z) in enumerate(pos)]
    path.write_text("\n".join(lines) + "\n")


def liggghts_rate(workdir: Path, steps: int, n: int) -> float:
    shutil.copy(HERE / "liggghts" / "settled.in", workdir / "settled.in")
    res = subprocess.run(["liggghts", "-in", "settled.in", "-var", "steps", str(steps), "-echo",
                          "none", "-log", "log.liggghts"], cwd=workdir, capture_output=True,
                         text=True, check=True)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms",
                       res.stdout)
    seconds, nsteps, atoms = loops[-1]
    return int(atoms) * int(nsteps) / float(seconds)


def silostudy_rate(study, filled, steps: int, threads: int, skin: float | None = None) -> float:
    import numba
    numba.set_num_threads(threads)
    if skin is not None:
        study = study_from_dict(bench_study(len(filled.position), skin))
    e = bench_engine(study, filled)
    e.run(200)
    return best_rate(e, steps)


def discharge_rate(study, filled, steps: int, threads: int, develop: int = 3000,
                   skin: float | None = None) -> tuple[float, dict]:
    """silostudy on the same bed with the 30 mm orifice open and the bottom at 1 Hz (the
    `silostudy bench --scene discharge` scene), timed after `develop` steps of flow: (rate,
    {steps_per_rebuild, rebuild_share} of the timed steps)."""
    import numba
    numba.set_num_threads(threads)
    if skin is not None:
        study = study_from_dict(bench_study(len(filled.position), skin))
    e = bench_engine(study, filled, "discharge")
    e.run(develop)
    step0, rebuilds0, seconds0, t0 = e.step_count, e.rebuilds, e.rebuild_seconds, time.perf_counter()
    rate = best_rate(e, steps)
    return rate, {"steps_per_rebuild": (e.step_count - step0) / max(1, e.rebuilds - rebuilds0),
                  "rebuild_share": (e.rebuild_seconds - seconds0) / (time.perf_counter() - t0)}


def rates_in_turns(engines, threads, chunk: int, pairs: int, after_turn=None) -> list[float]:
    """Particle-steps a second of each of two engines (alive in one process), advanced in turn
    `pairs` times `chunk` steps each, engine k always with threads[k] threads, the order
    within a turn alternating; `after_turn(order)` runs after each turn (other work timed in
    the same turns). Both see the same spells of the machine."""
    import numba
    seconds = [0.0, 0.0]
    work0 = [e.particle_steps for e in engines]
    for k in range(pairs):
        order = (0, 1) if k % 2 == 0 else (1, 0)
        for which in order:
            numba.set_num_threads(threads[which])
            t = time.perf_counter()
            engines[which].run(chunk)
            seconds[which] += time.perf_counter() - t
        if after_turn is not None:
            after_turn(order)
    numba.set_num_threads(1)
    return [(e.particle_steps - w) / s for e, w, s in zip(engines, work0, seconds)]


def discharge_over_settled_interleaved(study, filled, steps: int, develop: int = 3000,
                                       pairs: int = 16) -> float:
    """The discharge scene's rate per grain over the settled bed's, serially, the two engines
    advanced in turn, `pairs` times `steps` // 8 steps each (rates_in_turns; the discharge
    after `develop` steps of flow): both see the same spells of the machine, which the round's
    separate timings do not."""
    import numba
    numba.set_num_threads(1)
    settled = bench_engine(study, filled)
    settled.run(200)
    discharge = bench_engine(study, filled, "discharge")
    discharge.run(develop)
    rate = rates_in_turns((settled, discharge), (1, 1), steps // 8, pairs)
    return rate[1] / rate[0]


def thread_scaling_interleaved(study, filled, steps: int, pairs: int = 16) -> dict[str, float]:
    """Two threads over one on the settled bed, and what a second CPU gives benchmarks/
    second_cpu.py's two loops (compute-bound vector arithmetic; latency-bound chains), in the
    same turns: two engines, one always run with one thread and one with two (each keeps its
    blocks), advanced in turn `pairs` times `steps` // 8 steps each (rates_in_turns), each turn
    followed by each loop at one and at two threads (~ as long as the two-thread chunk), in the
    turn's other order. Returns {thread_scaling, second_cpu_gain, latency_chain_gain}, each two
    threads / one from the summed times: all see the same spells of the machine, which the
    round's separate timings do not."""
    import numba
    engines = []
    for threads in (1, 2):
        numba.set_num_threads(threads)
        engines.append(bench_engine(study, filled))
        engines[-1].run(200)
    t = time.perf_counter()
    engines[1].run(steps // 8)
    chunk = time.perf_counter() - t
    sweeps = {loop: sweeps_for(chunk, loop) for loop in LOOPS}
    loop_seconds = {loop: [0.0, 0.0] for loop in LOOPS}     # a sweep, summed over turns

    def loops(order):
        for loop in LOOPS:
            for which in reversed(order):
                loop_seconds[loop][which] += 1.0 / sweep_rate(sweeps[loop], which + 1, loop)

    rate = rates_in_turns(engines, (1, 2), steps // 8, pairs, loops)
    gain = {loop: one / two for loop, (one, two) in loop_seconds.items()}
    return {"thread_scaling": rate[1] / rate[0], "second_cpu_gain": gain["vector"],
            "latency_chain_gain": gain["chain"]}


def machine_verdict(out: dict) -> str:
    """What the interleaved loops say about the machine's second CPU, and so about whether this
    run can judge the two-thread target (1.9x): from the 95% intervals of the vector loop's
    and the chain's gains."""
    def interval(k):
        v, h = out[f"{k}_interleaved_per_round"], out[f"{k}_interleaved_per_round_ci95"]
        return v - h, v + h
    vector, chain = interval("second_cpu_gain"), interval("latency_chain_gain")
    if not np.all(np.isfinite(vector + chain)):
        return "not judged: an interval needs two rounds or more"
    if vector[0] >= 1.8:
        return (f"two cores (a perfectly parallel loop gains {vector[0]:.2f}x or more here): "
                "the two-thread target can be judged here")
    if not vector[1] < TWO_THREAD_TARGET:
        return (f"not decided: the perfectly parallel loop's interval [{vector[0]:.2f}, "
                f"{vector[1]:.2f}] holds both 1.8x and {TWO_THREAD_TARGET}x (more rounds)")
    kind = ("hardware threads of one core (the latency-bound chain gains ~2x, the vector "
            "loop less)" if chain[0] >= 1.8 else "a second CPU shared with other work (even "
            "the latency-bound chain gains less than 1.8x)")
    return (f"{kind}: a perfectly parallel, compute-bound loop gains at most {vector[1]:.2f}x "
            "here (the upper end of its interval), so this run cannot judge the two-thread "
            f"target of {TWO_THREAD_TARGET}x")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--skins", default="0.1", help="silostudy skins in grain diameters")
    ap.add_argument("--discharge-skins", default="",
                    help="also time the discharge scene serially at these skins (comma list)")
    ap.add_argument("--out", default=None, help="write the figures as JSON here")
    a = ap.parse_args()
    skins = [float(x) for x in a.skins.split(",")]
    discharge_skins = [float(x) for x in a.discharge_skins.split(",") if x]
    study = study_from_dict(bench_study(a.particles))
    best: dict[str, float] = {}
    rounds: list[dict[str, float]] = []
    rebuilds: dict = {}      # the last round's discharge rebuilds, per skin (None: the study's)

    def keep(name, rate):
        best[name] = max(best.get(name, 0.0), rate)
        rounds[-1][name] = rate

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        filled = bench_bed(study)
        write_data(tmp / "bed.data", filled.position.values, study.diameter,
                   study.material.density, study.silo_radius)
        for _ in range(a.rounds):
            rounds.append({})
            keep("liggghts_serial", liggghts_rate(tmp, a.steps, a.particles))
            for skin in skins:
                keep(f"silostudy_serial_skin{skin:g}", silostudy_rate(study, filled, a.steps, 1, skin))
            keep("silostudy_serial", rounds[-1][f"silostudy_serial_skin{skins[0]:g}"])
            keep("silostudy_2_threads", silostudy_rate(study, filled, a.steps, 2, skins[0]))
            # what a second CPU gives compute-bound work here in the same round (second_cpu.py)
            one, two = second_cpu_rates()
            keep("second_cpu_1_thread", one)
            keep("second_cpu_2_threads", two)
            for skin in [None] + discharge_skins:
                rate, rebuilds[skin] = discharge_rate(study, filled, a.steps, 1, skin=skin)
                keep("silostudy_discharge_serial" + ("" if skin is None else f"_skin{skin:g}"),
                     rate)
            rounds[-1]["discharge_over_settled_interleaved"] = \
                discharge_over_settled_interleaved(study, filled, a.steps)
            for k, v in thread_scaling_interleaved(study, filled, a.steps).items():
                rounds[-1][f"{k}_interleaved"] = v
            print(json.dumps(rounds[-1]), flush=True)
    lig = best["liggghts_serial"]
    ratios = {"serial_ratio": ("silostudy_serial", "liggghts_serial"),
              "thread_scaling": ("silostudy_2_threads", "silostudy_serial"),
              "discharge_over_settled": ("silostudy_discharge_serial", "silostudy_serial"),
              "second_cpu_gain": ("second_cpu_2_threads", "second_cpu_1_thread")}
    out = {"particles": a.particles, "steps": a.steps, "rounds": a.rounds, **best,
           **{k: best[num] / best[den] for k, (num, den) in ratios.items()}}
    # the same ratios within each round (both figures from the same spell of the machine), with
    # the 95% t interval over rounds: the figure to quote, with its interval; and their
    # geometric mean with its interval [value, low, high] (reduce.intervals.geometric_interval:
    # the arithmetic mean of ratios rises with the noise of their denominators)
    def per_round(k, values):
        est = replicate_interval(values)
        out[f"{k}_per_round"] = est.value
        out[f"{k}_per_round_ci95"] = est.half_width
        out[f"{k}_per_round_geometric"] = list(geometric_interval(values)[:3])

    for k, (num, den) in ratios.items():
        per_round(k, [r[num] / r[den] for r in rounds])
    for k in ("discharge_over_settled_interleaved", "thread_scaling_interleaved",
              "second_cpu_gain_interleaved", "latency_chain_gain_interleaved"):
        per_round(k, [r[k] for r in rounds])
    # silostudy's two-thread gain as a share of the loop's, turn by turn: above 1 where the
    # second CPU helps memory-bound work more than compute-bound work (hardware threads)
    est = replicate_interval([r["thread_scaling_interleaved"] / r["second_cpu_gain_interleaved"]
                              for r in rounds])
    out["thread_scaling_over_second_cpu_interleaved_per_round"] = est.value
    out["thread_scaling_over_second_cpu_interleaved_per_round_ci95"] = est.half_width
    out["machine"] = machine_verdict(out)
    for skin in skins:
        out[f"serial_ratio_skin{skin:g}"] = best[f"silostudy_serial_skin{skin:g}"] / lig
    for skin in discharge_skins:     # per round against the settled bed at the first skin
        est = replicate_interval([r[f"silostudy_discharge_serial_skin{skin:g}"]
                                  / r["silostudy_serial"] for r in rounds])
        out[f"discharge_over_settled_skin{skin:g}_per_round"] = est.value
        out[f"discharge_over_settled_skin{skin:g}_per_round_ci95"] = est.half_width
    for skin, stats in rebuilds.items():
        for k, v in stats.items():
            out[f"discharge_{k}" + ("" if skin is None else f"_skin{skin:g}")] = v
    print_and_save(out, a.out)


if __name__ == "__main__":
    main()
