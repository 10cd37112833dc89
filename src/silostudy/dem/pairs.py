"""Grain-grain forces over the half Verlet list (Numba kernels).

`pair_block` evaluates the contacts of a block of rows i of the list (pairs i < j) in three
passes: it gathers the pairs that overlap into contiguous columns, runs the contact law over them
in one loop that LLVM vectorises (silostudy.dem.contact.hertz_mindlin has no branches), and
scatters force and torque to both grains (Newton's third law) into an accumulator. The caller
gives each thread's block of rows its own accumulator and sums the accumulators per grain in a
fixed order afterwards: no two threads write the same memory, and a run is deterministic for a
given thread count (different counts agree to round-off). The sums run in the same order as a
row-by-row loop: a row's forces on i are summed, then added to acc[i] when the row ends.
Torques use the branch length a = r - overlap/2 to the contact point in the middle of the overlap.
"""
from __future__ import annotations

import math

from .jit import kernel

from .contact import elastic_energy, hertz_mindlin


#: contacts evaluated together: gathered into contiguous columns, the law over them in one
#: branch-free loop (LLVM vectorises it), then scattered to the grains
BATCH = 256
#: columns of the batch buffer (float64): geometry and relative velocity in, forces out
NX, NY, NZ, OVERLAP, VX, VY, VZ, XIX, XIY, XIZ, R_EFF, M_EFF, AI, AJ, FX, FY, FZ, DISS = range(18)
COLUMNS = 18


@kernel(inline="always")
def _law(buf, m, c, dt, track):
    """The contact law over columns 0..m-1 of the batch (vectorised: no branches, no calls)."""
    for q in range(m):
        fx, fy, fz, hx, hy, hz, d = hertz_mindlin(
            c, buf[NX, q], buf[NY, q], buf[NZ, q], buf[OVERLAP, q], buf[R_EFF, q], buf[M_EFF, q],
            buf[VX, q], buf[VY, q], buf[VZ, q], buf[XIX, q], buf[XIY, q], buf[XIZ, q], dt, track)
        buf[FX, q] = fx
        buf[FY, q] = fy
        buf[FZ, q] = fz
        buf[XIX, q] = hx
        buf[XIY, q] = hy
        buf[XIZ, q] = hz
        buf[DISS, q] = d


@kernel(inline="always")
def _scatter(buf, ibuf, m, p, acc, dissipated, row, store, track):
    """Forces and torques of the batch into `acc`, springs back into the list. `row` carries the
    running sum of the current row i across batches: (i, fx, fy, fz, tx, ty, tz, diss); a row's
    sum is added to acc[i] when the next row starts, as the row-by-row loop did."""
    for q in range(m):
        k = ibuf[0, q]
        i = ibuf[1, q]
        if i != row[0]:
            _close_row(row, acc, dissipated, track)
            row[0] = i
        j = p.partner[k]
        fx = buf[FX, q]
        fy = buf[FY, q]
        fz = buf[FZ, q]
        p.xi[k, 0] = buf[XIX, q]
        p.xi[k, 1] = buf[XIY, q]
        p.xi[k, 2] = buf[XIZ, q]
        nx = buf[NX, q]
        ny = buf[NY, q]
        nz = buf[NZ, q]
        ai = buf[AI, q]
        aj = buf[AJ, q]
        # torque on i: (-a_i n) x F = a_i q; on j: (a_j n) x (-F) = a_j q, with q = -(n x F)
        qx = nz * fy - ny * fz
        qy = nx * fz - nz * fx
        qz = ny * fx - nx * fy
        row[1] += fx
        row[2] += fy
        row[3] += fz
        row[4] += ai * qx
        row[5] += ai * qy
        row[6] += ai * qz
        acc[j, 0] -= fx
        acc[j, 1] -= fy
        acc[j, 2] -= fz
        acc[j, 3] += aj * qx
        acc[j, 4] += aj * qy
        acc[j, 5] += aj * qz
        if store:
            p.force[k, 0] = fx
            p.force[k, 1] = fy
            p.force[k, 2] = fz
            p.half[k] = 0.5 * buf[OVERLAP, q]
        row[7] += buf[DISS, q]


@kernel(inline="always")
def _close_row(row, acc, dissipated, track):
    i = int(row[0])
    if i >= 0:
        acc[i, 0] += row[1]
        acc[i, 1] += row[2]
        acc[i, 2] += row[3]
        acc[i, 3] += row[4]
        acc[i, 4] += row[5]
        acc[i, 5] += row[6]
        if track:
            dissipated[i] += row[7]
    for a in range(1, 8):
        row[a] = 0.0


@kernel()
def pair_block(lo, hi, g, p, c, run, acc, buf, ibuf, row):
    """Grain-grain contacts of rows lo..hi-1 of the half list: force and torque of both grains
    (Newton's third law) into `acc` (n, 6), the springs updated, and with run.store the force on
    i and overlap/2 per pair kept. The contacts that overlap are gathered BATCH at a time into
    `buf` (COLUMNS, BATCH) and `ibuf` (2, BATCH: pair, row), the law runs over the batch, then
    the batch is scattered; `row` (8,) is the row's running sum. With run.mono_r_eff > 0 all
    grains are alike and the reduced radius and mass are these constants."""
    pos = g.pos
    vpred = g.vpred
    wpred = g.wpred
    radius = g.radius
    mass = g.mass
    row[0] = -1.0
    m = 0
    for i in range(lo, hi):
        xi_ = pos[i, 0]
        yi_ = pos[i, 1]
        zi_ = pos[i, 2]
        ri = radius[i]
        for k in range(p.row_start[i], p.row_start[i + 1]):
            j = p.partner[k]
            rj = radius[j]
            dx = xi_ - pos[j, 0]
            dy = yi_ - pos[j, 1]
            dz = zi_ - pos[j, 2]
            dist2 = dx * dx + dy * dy + dz * dz
            reach = ri + rj
            if dist2 >= reach * reach:
                if p.xi[k, 0] != 0.0 or p.xi[k, 1] != 0.0 or p.xi[k, 2] != 0.0:
                    p.xi[k, 0] = 0.0
                    p.xi[k, 1] = 0.0
                    p.xi[k, 2] = 0.0
                if run.store:
                    p.half[k] = -1.0
                continue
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
            buf[VX, m] = vpred[i, 0] - vpred[j, 0] - (wy * nz - wz * ny)
            buf[VY, m] = vpred[i, 1] - vpred[j, 1] - (wz * nx - wx * nz)
            buf[VZ, m] = vpred[i, 2] - vpred[j, 2] - (wx * ny - wy * nx)
            if run.mono_r_eff > 0.0:
                buf[R_EFF, m] = run.mono_r_eff
                buf[M_EFF, m] = run.mono_m_eff
            else:
                mi = mass[i]
                mj = mass[j]
                buf[R_EFF, m] = ri * rj / reach
                buf[M_EFF, m] = mi * mj / (mi + mj)
            buf[NX, m] = nx
            buf[NY, m] = ny
            buf[NZ, m] = nz
            buf[OVERLAP, m] = overlap
            buf[XIX, m] = p.xi[k, 0]
            buf[XIY, m] = p.xi[k, 1]
            buf[XIZ, m] = p.xi[k, 2]
            buf[AI, m] = ai
            buf[AJ, m] = aj
            ibuf[0, m] = k
            ibuf[1, m] = i
            m += 1
            if m == BATCH:
                _law(buf, m, c, run.dt, run.track)
                _scatter(buf, ibuf, m, p, acc, g.dissipated, row, run.store, run.track)
                m = 0
    if m > 0:
        _law(buf, m, c, run.dt, run.track)
        _scatter(buf, ibuf, m, p, acc, g.dissipated, row, run.store, run.track)
    _close_row(row, acc, g.dissipated, run.track)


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
