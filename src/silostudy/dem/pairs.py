"""Grain-grain forces over the half Verlet list (Numba kernels).

`pair_block` evaluates the contacts of a block of rows i of the list (pairs i < j) and adds force
and torque to both grains (Newton's third law) in an accumulator. The caller gives each thread's
block of rows its own accumulator and sums the accumulators per grain in a fixed order
afterwards: no two threads write the same memory, and a run is deterministic for a given thread
count (different counts agree to round-off).
Torques use the branch length a = r - overlap/2 to the contact point in the middle of the overlap.

A block runs in three passes over batches of whole rows (BATCH pairs or more):
  1. gather (scalar, one flat loop over the batch's pairs, each pair's row i from p.row, without
     a branch on whether a pair touches): every pair's normal, overlap,
     branch lengths, relative velocity at the contact point and spring go to the next free place
     of the columns (silostudy.dem.columns: one row of `cols` a quantity), which only a pair
     that touches keeps; the list's springs are zeroed (a pair that parted keeps the zero);
  2. the contact law over the columns (silostudy.dem.columns.contact_law: one loop that LLVM
     vectorises; for alike grains the reduced radius and mass are constants, not columns);
  3. scatter (scalar): the springs back to the list, force and torque onto j, row sums onto i,
     in the same order as a row-by-row loop.
The same operations in the same order as the row-by-row loop with the law inlined that this
replaced: the results are bit-identical to it (benchmarks/bit_identity.py --base 4017858).
Measured (settled bed of 4000 grains, one thread, the pass alone): ~33 ns per contact against
~49 for the row-by-row loop, of which the gather takes ~16, the law ~6, the scatter ~10. What
did not pay: the branch on whether a pair touches (mispredicted for a third of the pairs: +7
ns), the contact's geometry or its torques inside the vectorised loop (with more columns LLVM's
run-time alias checks between them grow past its limit and the loop stays scalar; a flat array
with constant column offsets vectorises but ran ~4 ns slower), a law rewritten without
branches (1.6 ns faster here, slower for the walls, and not bit-identical), and a first pass
that only tests and compacts the touching pairs before gathering them (~28% slower in a scratch
harness, session 8; not a repo command, so only its direction is worth quoting). Nor, for alike
grains, the radius as a constant instead of a load a pair (1.003 +- 0.011 by paired.py; a first
form of it, the loop's body as an inlined helper taking the bundles, ran at 0.55x: keep the
arrays of a hot loop unpacked before it).
"""
from __future__ import annotations

import math

import numpy as np

from .columns import (ARM_I, ARM_J, BATCH, COLUMNS, DISSIPATED, FX, FY, FZ, M_EFF, NEW_XI_X,
                      NEW_XI_Y, NEW_XI_Z, NX, NY, NZ, OVERLAP, R_EFF, VX, VY, VZ, XI_X, XI_Y, XI_Z,
                      contact_law)
from .contact import elastic_energy
from .jit import kernel


@kernel()
def pair_block(lo, hi, g, p, c, run, acc):
    """Grain-grain contacts of rows lo..hi-1 of the half list: force and torque of both grains
    (Newton's third law) into `acc` (n, 6), the springs updated, and with run.store the force on
    i and overlap/2 per pair kept. With run.track each row's dissipation is added to
    g.dissipated. With run.mono_r_eff > 0 all grains are alike and the reduced radius and mass
    are these constants (two divisions less per contact)."""
    row_start = p.row_start
    widest = 0
    for i in range(lo, hi):
        widest = max(widest, row_start[i + 1] - row_start[i])
    size = max(BATCH, widest)
    cols = np.empty((COLUMNS, size))
    pair = np.empty(size, dtype=np.int64)     # the contact's place in the list (k)
    first = lo
    while first < hi:
        last = first + 1
        while last < hi and row_start[last + 1] - row_start[first] <= size:
            last += 1
        m = gather_pairs(row_start[first], row_start[last], g, p, run, cols, pair)
        contact_law(m, c, run.mono_r_eff, run.mono_m_eff, run.dt, run.track, cols)
        scatter_rows(first, last, m, g, p, run, cols, pair, acc)
        first = last


@kernel(inline="always")
def gather_pairs(k0, k1, g, p, run, cols, pair):
    """Pairs k0..k1-1 of the list into the columns, the ones that touch kept; returns how many.
    One flat loop over the pairs (the row of each from p.row): a loop over rows around it
    would end at a place that changes from row to row, a branch mispredicted about once a row."""
    pos = g.pos
    vpred = g.vpred
    wpred = g.wpred
    radius = g.radius
    mass = g.mass
    partner = p.partner
    pair_row = p.row
    pair_xi = p.xi
    m = 0
    for k in range(k0, k1):
        i = pair_row[k]
        j = partner[k]
        xi_ = pos[i, 0]
        yi_ = pos[i, 1]
        zi_ = pos[i, 2]
        ri = radius[i]
        rj = radius[j]
        dx = xi_ - pos[j, 0]
        dy = yi_ - pos[j, 1]
        dz = zi_ - pos[j, 2]
        dist2 = dx * dx + dy * dy + dz * dz
        reach = ri + rj
        touch = not dist2 >= reach * reach      # (a NaN touches: the watchdog sees it)
        cols[XI_X, m] = pair_xi[k, 0]
        cols[XI_Y, m] = pair_xi[k, 1]
        cols[XI_Z, m] = pair_xi[k, 2]
        pair_xi[k, 0] = 0.0
        pair_xi[k, 1] = 0.0
        pair_xi[k, 2] = 0.0
        if run.store:
            p.half[k] = -1.0
        dist = math.sqrt(dist2)
        inv = 1.0 / dist
        nx = dx * inv
        ny = dy * inv
        nz = dz * inv
        overlap = reach - dist
        half = 0.5 * overlap
        ai = ri - half
        aj = rj - half
        # velocity of i relative to j at the contact point: b_i = -a_i n, b_j = a_j n
        wx = ai * wpred[i, 0] + aj * wpred[j, 0]
        wy = ai * wpred[i, 1] + aj * wpred[j, 1]
        wz = ai * wpred[i, 2] + aj * wpred[j, 2]
        cols[VX, m] = vpred[i, 0] - vpred[j, 0] - (wy * nz - wz * ny)
        cols[VY, m] = vpred[i, 1] - vpred[j, 1] - (wz * nx - wx * nz)
        cols[VZ, m] = vpred[i, 2] - vpred[j, 2] - (wx * ny - wy * nx)
        if run.mono_r_eff <= 0.0:        # (alike grains: the law takes run's constants)
            mi = mass[i]
            mj = mass[j]
            cols[R_EFF, m] = ri * rj / reach
            cols[M_EFF, m] = mi * mj / (mi + mj)
        cols[NX, m] = nx
        cols[NY, m] = ny
        cols[NZ, m] = nz
        cols[OVERLAP, m] = overlap
        cols[ARM_I, m] = ai
        cols[ARM_J, m] = aj
        pair[m] = k
        m += 1 if touch else 0
    return m


@kernel(inline="always")
def scatter_rows(first, last, m, g, p, run, cols, pair, acc):
    """The forces of rows first..last-1 (the m contacts in the columns, in row order) onto both
    grains."""
    pair_xi = p.xi
    partner = p.partner
    row_start = p.row_start
    q = 0
    for i in range(first, last):
        fxi = 0.0
        fyi = 0.0
        fzi = 0.0
        txi = 0.0
        tyi = 0.0
        tzi = 0.0
        diss = 0.0
        end = row_start[i + 1]
        while q < m and pair[q] < end:
            k = pair[q]
            j = partner[k]
            fx = cols[FX, q]
            fy = cols[FY, q]
            fz = cols[FZ, q]
            pair_xi[k, 0] = cols[NEW_XI_X, q]
            pair_xi[k, 1] = cols[NEW_XI_Y, q]
            pair_xi[k, 2] = cols[NEW_XI_Z, q]
            nx = cols[NX, q]
            ny = cols[NY, q]
            nz = cols[NZ, q]
            ai = cols[ARM_I, q]
            aj = cols[ARM_J, q]
            # torque on i: (-a_i n) x F = a_i q; on j: (a_j n) x (-F) = a_j q, with q = -(n x F)
            qx = nz * fy - ny * fz
            qy = nx * fz - nz * fx
            qz = ny * fx - nx * fy
            fxi += fx
            fyi += fy
            fzi += fz
            txi += ai * qx
            tyi += ai * qy
            tzi += ai * qz
            acc[j, 0] -= fx
            acc[j, 1] -= fy
            acc[j, 2] -= fz
            acc[j, 3] += aj * qx
            acc[j, 4] += aj * qy
            acc[j, 5] += aj * qz
            if run.store:
                p.force[k, 0] = fx
                p.force[k, 1] = fy
                p.force[k, 2] = fz
                p.half[k] = 0.5 * cols[OVERLAP, q]
            diss += cols[DISSIPATED, q]
            q += 1
        acc[i, 0] += fxi
        acc[i, 1] += fyi
        acc[i, 2] += fzi
        acc[i, 3] += txi
        acc[i, 4] += tyi
        acc[i, 5] += tzi
        if run.track:
            g.dissipated[i] += diss


@kernel()
def pair_max_overlap(pos, radius, row_start, partner):
    """Largest grain-grain overlap (m)."""
    worst = 0.0
    for i in range(radius.shape[0]):
        for k in range(row_start[i], row_start[i + 1]):
            j = partner[k]
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dz = pos[i, 2] - pos[j, 2]
            worst = max(worst, radius[i] + radius[j] - math.sqrt(dx * dx + dy * dy + dz * dz))
    return worst


@kernel()
def pair_elastic_energy(pos, radius, row_start, partner, pair_xi, y_eff, g_eff):
    """Elastic energy (J) stored in all grain-grain contacts."""
    e = 0.0
    n = radius.shape[0]
    for i in range(n):
        for k in range(row_start[i], row_start[i + 1]):
            j = partner[k]
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dz = pos[i, 2] - pos[j, 2]
            reach = radius[i] + radius[j]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dist < reach:
                e += elastic_energy(reach - dist, radius[i] * radius[j] / reach, y_eff, g_eff,
                                    pair_xi[k, 0], pair_xi[k, 1], pair_xi[k, 2])
    return e


@kernel()
def pair_max_approach(pos, vel, radius, row_start, partner):
    """Fastest normal approach (m/s) over the pairs of the list: -(v_i - v_j) . n, n from j to i.

    Called at a list build: every pair that can touch before the next build is in the list."""
    worst = 0.0
    for i in range(radius.shape[0]):
        for k in range(row_start[i], row_start[i + 1]):
            j = partner[k]
            dx = pos[i, 0] - pos[j, 0]
            dy = pos[i, 1] - pos[j, 1]
            dz = pos[i, 2] - pos[j, 2]
            dist = math.sqrt(dx * dx + dy * dy + dz * dz)
            if dist == 0.0:
                continue
            vn = ((vel[i, 0] - vel[j, 0]) * dx + (vel[i, 1] - vel[j, 1]) * dy
                  + (vel[i, 2] - vel[j, 2]) * dz) / dist
            if -vn > worst:
                worst = -vn
    return worst
