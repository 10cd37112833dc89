"""Grain-grain forces over the half Verlet list (Numba kernels).

`pair_block` evaluates the contacts of a block of rows i of the list (pairs i < j) and adds force
and torque to both grains (Newton's third law) in an accumulator. The caller gives each thread's
block of rows its own accumulator and sums the accumulators per grain in a fixed order
afterwards: no two threads write the same memory, and a run is deterministic for a given thread
count (different counts agree to round-off).
Torques use the branch length a = r - overlap/2 to the contact point in the middle of the overlap.

Measured (README, "Speed"): a contact costs ~45 ns, of which the law is 10 ns scalar and 5 ns
when 256 contacts are gathered into columns and evaluated by one vectorised loop; the gathering
and scattering cost more than that saves (50-70 ns per contact), so the loop stays row by row.
"""
from __future__ import annotations

import math

from .jit import kernel

from .contact import elastic_energy, hertz_mindlin


@kernel()
def pair_block(lo, hi, g, p, c, run, acc):
    """Grain-grain contacts of rows lo..hi-1 of the half list: force and torque of both grains
    (Newton's third law) into `acc` (n, 6), the springs updated, and with run.store the force on
    i and overlap/2 per pair kept. Returns the rows' dissipation, added to g.dissipated per row
    with run.track. With run.mono_r_eff > 0 all grains are alike and the reduced radius and mass
    are these constants (two divisions less per contact)."""
    pos = g.pos
    vpred = g.vpred
    wpred = g.wpred
    radius = g.radius
    mass = g.mass
    row_start = p.row_start
    partner = p.partner
    pair_xi = p.xi
    store = run.store
    track = run.track
    dt = run.dt
    mono_r_eff = run.mono_r_eff
    mono_m_eff = run.mono_m_eff
    for i in range(lo, hi):
        xi_ = pos[i, 0]
        yi_ = pos[i, 1]
        zi_ = pos[i, 2]
        ri = radius[i]
        mi = mass[i]
        diss = 0.0
        fxi = 0.0
        fyi = 0.0
        fzi = 0.0
        txi = 0.0
        tyi = 0.0
        tzi = 0.0
        for k in range(row_start[i], row_start[i + 1]):
            j = partner[k]
            rj = radius[j]
            dx = xi_ - pos[j, 0]
            dy = yi_ - pos[j, 1]
            dz = zi_ - pos[j, 2]
            dist2 = dx * dx + dy * dy + dz * dz
            reach = ri + rj
            if dist2 >= reach * reach:
                if pair_xi[k, 0] != 0.0 or pair_xi[k, 1] != 0.0 or pair_xi[k, 2] != 0.0:
                    pair_xi[k, 0] = 0.0
                    pair_xi[k, 1] = 0.0
                    pair_xi[k, 2] = 0.0
                if store:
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
            vx = vpred[i, 0] - vpred[j, 0] - (wy * nz - wz * ny)
            vy = vpred[i, 1] - vpred[j, 1] - (wz * nx - wx * nz)
            vz = vpred[i, 2] - vpred[j, 2] - (wx * ny - wy * nx)
            if mono_r_eff > 0.0:
                r_eff = mono_r_eff
                m_eff = mono_m_eff
            else:
                mj = mass[j]
                r_eff = ri * rj / reach
                m_eff = mi * mj / (mi + mj)
            fx, fy, fz, hx, hy, hz, d = hertz_mindlin(
                c, nx, ny, nz, overlap, r_eff, m_eff, vx, vy, vz, pair_xi[k, 0], pair_xi[k, 1],
                pair_xi[k, 2], dt, track)
            pair_xi[k, 0] = hx
            pair_xi[k, 1] = hy
            pair_xi[k, 2] = hz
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
            if store:
                p.force[k, 0] = fx
                p.force[k, 1] = fy
                p.force[k, 2] = fz
                p.half[k] = half
            diss += d
        acc[i, 0] += fxi
        acc[i, 1] += fyi
        acc[i, 2] += fzi
        acc[i, 3] += txi
        acc[i, 4] += tyi
        acc[i, 5] += tzi
        if track:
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
