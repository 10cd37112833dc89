"""Where a step goes: each part of the step timed alone in a compiled loop, one thread.

    python benchmarks/step_parts.py [--particles 4000] [--repeats 200] [--scene discharge]
                                    [--law-asm] [--blocks] [--regions] [--phases]

The standard benchmark bed (silostudy.bench.bench_study, filled once into a temporary folder,
or read from --bed), settled, or with --scene discharge the discharge scene of
compare_liggghts.py (orifice open, bottom turning, sink below) after 3000 steps of flow; then,
best of 5 rounds of `--repeats` calls, in thread CPU time (so that another process on the core
does not count): the grain-grain pass alone (pair_block over all
rows), the grain-wall pass alone (wall_block over all rows), the whole force pass (pairs, the sum
of the accumulators per grain, walls, gravity), the same without walls, the drift (as most
steps make it, and with the test of the list that follows it on the steps the last split
asked for: silostudy.dem.neighbours.list_outdated), the split of the list
into near pairs (silostudy.dem.pairs.split_near), and whole steps (with their list rebuilds and
splits; best of 5 rounds of 5 x `--repeats` steps, as the parts are best of 5). Prints
microseconds per step and nanoseconds per contact, the cost of a near pair, of a list pair's
share and of a grain-wall candidate (the last two: the ratio that
silostudy.dem.stepper.WALL_WEIGHT rounds), and how many steps a rebuild and a split come in.
--law-asm prints instead what the vectorised contact law (silostudy.dem.columns.contact_law,
alike grains, no energy books) compiles to on this machine: its vector instructions, square
roots and divisions on 256-bit (ymm, AVX2) and 512-bit (zmm, AVX-512) registers, counted in
Numba's assembly.
--blocks times instead each of two threads' blocks of rows alone (their grain-grain and
grain-wall passes, one thread), the rows split by pairs alone and by work (stepper.row_costs),
and then the blocks split by work side by side on two threads against each alone, in wall-clock
time (what two threads lose when both run).
--regions times instead the start of a parallel region (an almost empty prange loop, best of 5
rounds of 20000, wall clock) with one and with two threads: a step starts two (three before
the force pass made the next drift too).
--phases times instead the grain-grain pass cut short: its gather alone, the gather and the
law, and the whole pass, so that the differences give each phase's share (the gather zeroes
the springs, which without the scatter stay zero: the law's vectorised loop costs the same
whatever they hold, and nothing runs after these timings).
"""
from __future__ import annotations

import argparse
import json
import time

import numba
import numpy as np
from numba import njit, prange

from silostudy.bench import DEVELOP_STEPS, SCENES, bench_bed, bench_engine, bench_study
from silostudy.dem.columns import BATCH, COLUMNS, contact_law
from silostudy.dem.integrate import drift
from silostudy.dem.neighbours import list_outdated
from silostudy.dem.pairs import gather_pairs, pair_block, scatter_rows, split_near
from silostudy.dem.stepper import block_first_row, compute_forces
from silostudy.dem.walls import wall_block, with_candidates
from silostudy.silo.config import study_from_dict


@njit
def pairs_loop(reps, g, p, c, run, acc):
    for _ in range(reps):
        pair_block(0, g.pos.shape[0], g, p, c, run, acc)


@njit
def phases_loop(reps, upto, g, p, c, run, acc):
    """pair_block's batches over all rows, stopped after the gather (upto 1), the law (2) or
    the scatter (3, the whole pass)."""
    near_start = p.near_start
    n = g.pos.shape[0]
    cols = np.empty((COLUMNS, BATCH))
    pair = np.empty(BATCH, dtype=np.uint32)
    pair_j = np.empty(BATCH, dtype=np.uint32)
    for _ in range(reps):
        first = 0
        while first < n:      # (pair_block's batches; no row here is longer than a batch)
            last = first + 1
            while last < n and near_start[last + 1] - near_start[first] <= BATCH:
                last += 1
            m = gather_pairs(near_start[first], near_start[last], g, p, run, cols, pair, pair_j)
            if upto >= 2:
                contact_law(m, c, run.mono_r_eff, run.mono_m_eff, run.dt, run.track, cols)
            if upto >= 3:
                scatter_rows(first, last, m, g, p, run, cols, pair, pair_j, acc)
            first = last


def phases(e, reps: int) -> dict:
    """Microseconds a step of the grain-grain pass's phases (one thread, best of 5 rounds)."""
    g, p, _ = e.bundles()
    acc = np.zeros((e.n, 6))
    out = {name: best_seconds(lambda r, u=upto: phases_loop(r, u, g, p, e.contact, e.consts, acc),
                              reps) * 1e6
           for upto, name in ((1, "gather"), (2, "gather and law"), (3, "whole pass"))}
    return {"gather": out["gather"], "law": out["gather and law"] - out["gather"],
            "scatter": out["whole pass"] - out["gather and law"], "whole pass": out["whole pass"]}


@njit(parallel=True)
def regions_loop(reps, a):
    for _ in range(reps):
        for b in prange(a.shape[0]):
            a[b] += 1.0


def regions() -> dict:
    """Microseconds to start and end one parallel region, with 1 and 2 threads."""
    out = {}
    a = np.zeros(2)
    for threads in (1, 2):
        numba.set_num_threads(threads)
        out[f"a parallel region, {threads} thread(s)"] = best_seconds(
            lambda r: regions_loop(r, a), 20000, clock=time.perf_counter) * 1e6
    numba.set_num_threads(1)
    return out


@njit
def split_loop(reps, g, p, run, work):
    for _ in range(reps):
        split_near(g, p, run, work)     # the same positions: the same split each time


@njit
def walls_loop(reps, g, walls, c, run, wacc):
    for _ in range(reps):
        wall_block(0, g.pos.shape[0], g, walls, c, run, wacc)
        wacc[:] = 0.0


@njit
def block_loop(reps, lo, hi, g, p, walls, c, run, acc, wacc):
    for _ in range(reps):
        pair_block(lo, hi, g, p, c, run, acc)
        wall_block(lo, hi, g, walls, c, run, wacc)
        wacc[:] = 0.0


def two_blocks(e, reps: int) -> dict:
    """Each of two threads' blocks (grain-grain and grain-wall passes) timed alone, one thread,
    the rows split by pairs alone and by work (stepper.row_costs): the larger sets the pace."""
    g, p, work = e.bundles()
    acc, wacc = np.zeros((e.n, 6)), np.zeros_like(work.wall_acc)
    out = {}
    for name, split in (("by pairs", p.row_start), ("by work", p.cost_start)):
        bounds = [block_first_row(b, 2, split) for b in range(3)]
        out[name] = [best_seconds(lambda r, lo=lo, hi=hi: block_loop(
            r, lo, hi, g, p, e.w, e.contact, e.consts, acc, wacc), reps) * 1e6
            for lo, hi in zip(bounds[:-1], bounds[1:])]
        out[name + ": first row of block 1"] = int(bounds[1])
    # the blocks split by work, side by side on two threads as a step runs them, against each
    # alone, both in wall-clock time (a thread's CPU time counts its wait for the other)
    bounds = np.array([block_first_row(b, 2, p.cost_start) for b in range(3)])
    acc2 = np.zeros((2, e.n, 6))
    alone = []
    for b in range(2):
        alone.append(best_seconds(lambda r, b=b: block_loop(
            r, bounds[b], bounds[b + 1], g, p, e.w, e.contact, e.consts, acc, wacc), reps,
            clock=time.perf_counter))
    numba.set_num_threads(2)
    try:
        both = best_seconds(lambda r: blocks_side_by_side(r, bounds, g, p, e.w, e.contact,
                                                          e.consts, acc2, wacc), reps,
                            clock=time.perf_counter)
    finally:
        numba.set_num_threads(1)
    out["by work, each alone (wall clock)"] = [t * 1e6 for t in alone]
    out["by work, side by side on two threads (wall clock)"] = [both * 1e6]
    return out


@njit(parallel=True)
def blocks_side_by_side(reps, bounds, g, p, walls, c, run, acc2, wacc):
    for _ in range(reps):
        for b in prange(2):
            pair_block(bounds[b], bounds[b + 1], g, p, c, run, acc2[b])
            wall_block(bounds[b], bounds[b + 1], g, walls, c, run, wacc)
        wacc[:] = 0.0


@njit
def forces_loop(reps, g, p, walls, c, run, work):
    for _ in range(reps):
        compute_forces(g, p, walls, c, run, work, 0.0, False)


@njit(parallel=True)
def drift_loop(reps, pos, vel, omega, pred, force, torque, inv_mass, inv_inertia, pos_build,
               pos_split, wall_room, check):
    moved = 0
    for _ in range(reps):
        for i in prange(pos.shape[0]):     # dt = 0: the same work, the grains stay put
            moved += drift(i, 0.0, pos, vel, omega, pred, force, torque, inv_mass, inv_inertia,
                           pos_split, 1.0)
        if check:
            moved += list_outdated(pos, pos_build, wall_room, 1.0, 0.0, 1)[0]
    return moved


def best_seconds(call, reps: int, rounds: int = 5, clock=time.thread_time) -> float:
    """Seconds per rep of `call(reps)`, best of `rounds`, by `clock` (the thread's CPU time, or
    time.perf_counter for wall-clock time where a thread waits for another)."""
    call(1)
    best = np.inf
    for _ in range(rounds):
        t = clock()
        call(reps)
        best = min(best, (clock() - t) / reps)
    return best


def law_asm() -> dict:
    """Instruction counts of the contact law's loop as compiled here (a fresh compilation)."""
    import re

    from silostudy.dem import columns
    from silostudy.dem.contact import Contact
    from silostudy.dem.jit import FASTMATH
    law = njit(fastmath=FASTMATH, error_model="numpy")(columns.contact_law.py_func)
    law(4, Contact.from_moduli(2.7e7, 1e7, -0.03, 0.5), 1e-3, 1e-4, 1e-5, False,
        np.ones((columns.COLUMNS, columns.BATCH)))
    asm = law.inspect_asm(law.signatures[0]).splitlines()
    pats = {"vfmadd/vfmsub pd": r"vf(n)?m(add|sub)\w*pd"}
    for reg in ("ymm", "zmm"):      # AVX2's 256-bit registers, AVX-512's 512-bit ones
        pats.update({f"{reg} instructions": rf"%{reg}", f"vsqrtpd {reg}": rf"vsqrtpd\s.*%{reg}",
                     f"vdivpd {reg}": rf"vdivpd\s.*%{reg}"})
    count = {name: sum(1 for line in asm if re.search(pat, line)) for name, pat in pats.items()}
    count["vector bodies"] = len(re.findall(r"^vector\.body[0-9]*:",
                                            law.inspect_llvm(law.signatures[0]), flags=re.M))
    return count


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--particles", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--bed", help="a fill.nc of the benchmark study (made when missing)")
    ap.add_argument("--scene", default="settled", choices=SCENES,
                    help="the settled bed, or the discharge scene after 3000 steps of flow")
    ap.add_argument("--law-asm", action="store_true", help="count the law's vector instructions")
    ap.add_argument("--blocks", action="store_true",
                    help="time two threads' blocks alone, split by pairs and by work")
    ap.add_argument("--regions", action="store_true",
                    help="time the start of a parallel region with 1 and 2 threads")
    ap.add_argument("--phases", action="store_true",
                    help="time the grain-grain pass's gather, law and scatter")
    a = ap.parse_args()
    if a.law_asm:
        print(json.dumps(law_asm()))
        return
    if a.regions:
        for k, v in regions().items():
            print(f"{k:32s} {v:6.2f} us")
        return
    numba.set_num_threads(1)
    study = study_from_dict(bench_study(a.particles))
    e = bench_engine(study, bench_bed(study, a.bed), a.scene)
    e.run(DEVELOP_STEPS[a.scene])
    if a.blocks:
        for k, v in two_blocks(e, a.repeats).items():
            print(f"{k:32s} " + (" / ".join(f"{t:.1f} us" for t in v) if isinstance(v, list)
                                 else str(v)))
        return
    if a.phases:
        contacts = 0.5 * e.contacts_per_grain() * e.n
        for k, v in phases(e, a.repeats).items():
            print(f"{k:44s} {v:7.1f} us a step  {v / contacts * 1e3:5.1f} ns a contact")
        return
    g, p, work = e.bundles()
    c, run = e.contact, e.consts
    contacts = 0.5 * e.contacts_per_grain() * e.n
    acc = np.zeros((e.n, 6))
    # no grain near a wall: no candidates (walls.with_candidates), no bits
    g_no_walls = g._replace(wall_near=np.zeros_like(g.wall_near))
    no_walls = with_candidates(e.w, g_no_walls.wall_near)
    pos_build, pos_split = work.pos_build.copy(), work.pos_split.copy()
    vel, omega = g.vel.copy(), g.omega.copy()
    parts = {
        "grain-grain pass": lambda r: pairs_loop(r, g, p, c, run, acc),
        "grain-wall pass": lambda r: walls_loop(r, g, e.w, c, run, np.zeros_like(work.wall_acc)),
        "force pass": lambda r: forces_loop(r, g, p, e.w, c, run, work),
        "force pass without walls": lambda r: forces_loop(r, g_no_walls, p, no_walls, c, run,
                                                          work),
        "drift": lambda r: drift_loop(r, g.pos, vel, omega, g.pred, g.force, g.torque, g.inv_mass,
                                      g.inv_inertia, pos_build, pos_split, work.wall_room,
                                      False),
        "drift checking the build": lambda r: drift_loop(
            r, g.pos, vel, omega, g.pred, g.force, g.torque, g.inv_mass, g.inv_inertia,
            pos_build, pos_split, work.wall_room, True),
        "split into near pairs": lambda r: split_loop(r, g, p, run, work),
    }
    out = {"particles": e.n, "contacts": contacts,
           "contacts_per_grain": e.contacts_per_grain(),
           "pairs_per_grain": len(e.partner) / e.n,
           "near_pairs_per_grain": int(p.near_start[-1]) / e.n}
    for name, call in parts.items():
        out[name] = best_seconds(call, a.repeats) * 1e6
    # whole steps as the parts, best of 5 rounds; each round long enough to hold its rebuilds
    # (~5 at the standard bed's 200 steps a rebuild), so that the best round is not one
    # without any
    steps = 5 * a.repeats
    rebuild0 = e.rebuild_seconds
    counts0 = e.rebuilds, e.splits
    out["step"] = best_seconds(e.run, steps, rounds=5) * 1e6
    steps = 5 * steps + 1      # (and best_seconds' first, warm-up step)
    out["rebuilds per step (wall clock)"] = (e.rebuild_seconds - rebuild0) / steps * 1e6
    out["steps a rebuild"] = steps / max(e.rebuilds - counts0[0], 1)
    out["steps a split"] = steps / max(e.splits - counts0[1], 1)
    for k, v in out.items():
        if isinstance(v, float) and k not in ("contacts", "contacts_per_grain", "pairs_per_grain",
                                              "near_pairs_per_grain", "steps a rebuild",
                                              "steps a split"):
            print(f"{k:32s} {v:8.1f} us a step  {v / contacts * 1e3:6.1f} ns a contact")
    # what one unit of each kind of work costs (stepper.WALL_WEIGHT is their ratio)
    candidates = int(np.bitwise_count(g.wall_near).sum())
    near = int(p.near_start[-1])
    out["ns a near pair"] = out["grain-grain pass"] * 1e3 / near
    share = out["ns a list pair's share"] = out["grain-grain pass"] * 1e3 / len(e.partner)
    out["ns a wall candidate"] = out["grain-wall pass"] * 1e3 / max(candidates, 1)
    print(f"a near pair {out['ns a near pair']:.1f} ns ({near} of the list's "
          f"{len(e.partner)}: {share:.1f} ns a list "
          f"pair), a wall candidate {out['ns a wall candidate']:.1f} ns "
          f"({candidates}); a rebuild every {out['steps a rebuild']:.0f} steps, a split into "
          f"near pairs every {out['steps a split']:.0f}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
