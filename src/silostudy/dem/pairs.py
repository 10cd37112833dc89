"""Grain-grain forces over the half Verlet list (Numba kernels).

`pair_row` evaluates the contacts of one row i of the list (pairs i < j) and stores, per pair, the
force on i (`pair_force`), the vector q = -(n x F) from which both torques follow
(torque_i = a_i q, torque_j = a_j q with a = r - overlap/2 the branch length to the contact point,
which sits in the middle of the overlap), and overlap/2 (`pair_half`). `gather_pairs` then sums,
per grain, what its rows and its reverse rows hold: no two threads ever write the same element, so
the result is the same for any thread count, bit for bit.
"""
from __future__ import annotations

import math

from numba import njit

from .contact import elastic_energy, hertz_mindlin


@njit(cache=True, inline="always")
def pair_row(i, pos, vpred, wpred, radius, mass, row_start, partner, pair_xi, pair_force,
             pair_q, pair_half, y_eff, g_eff, beta, mu, dt):
    """Contacts of row i: fills pair_force/pair_q/pair_half, updates pair_xi; returns dissipation."""
    xi_ = pos[i, 0]
    yi_ = pos[i, 1]
    zi_ = pos[i, 2]
    ri = radius[i]
    mi = mass[i]
    diss = 0.0
    for k in range(row_start[i], row_start[i + 1]):
        j = partner[k]
        rj = radius[j]
        dx = xi_ - pos[j, 0]
        dy = yi_ - pos[j, 1]
        dz = zi_ - pos[j, 2]
        dist2 = dx * dx + dy * dy + dz * dz
        reach = ri + rj
        if dist2 >= reach * reach:
            pair_xi[k, 0] = 0.0
            pair_xi[k, 1] = 0.0
            pair_xi[k, 2] = 0.0
            pair_half[k] = -1.0
            continue
        dist = math.sqrt(dist2)
        nx = dx / dist
        ny = dy / dist
        nz = dz / dist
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
        mj = mass[j]
        fx, fy, fz, hx, hy, hz, d = hertz_mindlin(
            nx, ny, nz, overlap, ri * rj / reach, mi * mj / (mi + mj), y_eff, g_eff, beta, mu,
            vx, vy, vz, pair_xi[k, 0], pair_xi[k, 1], pair_xi[k, 2], dt)
        pair_xi[k, 0] = hx
        pair_xi[k, 1] = hy
        pair_xi[k, 2] = hz
        pair_force[k, 0] = fx
        pair_force[k, 1] = fy
        pair_force[k, 2] = fz
        pair_q[k, 0] = -(ny * fz - nz * fy)
        pair_q[k, 1] = -(nz * fx - nx * fz)
        pair_q[k, 2] = -(nx * fy - ny * fx)
        pair_half[k] = half
        diss += d
    return diss


@njit(cache=True, inline="always")
def gather_pairs(i, radius, row_start, rev_start, rev_pair, pair_force, pair_q, pair_half):
    """Total grain-grain force and torque on grain i from the stored pair results."""
    fx = 0.0
    fy = 0.0
    fz = 0.0
    tx = 0.0
    ty = 0.0
    tz = 0.0
    ri = radius[i]
    for k in range(row_start[i], row_start[i + 1]):
        h = pair_half[k]
        if h < 0.0:
            continue
        a = ri - h
        fx += pair_force[k, 0]
        fy += pair_force[k, 1]
        fz += pair_force[k, 2]
        tx += a * pair_q[k, 0]
        ty += a * pair_q[k, 1]
        tz += a * pair_q[k, 2]
    for m in range(rev_start[i], rev_start[i + 1]):
        k = rev_pair[m]
        h = pair_half[k]
        if h < 0.0:
            continue
        a = ri - h
        fx -= pair_force[k, 0]
        fy -= pair_force[k, 1]
        fz -= pair_force[k, 2]
        tx += a * pair_q[k, 0]
        ty += a * pair_q[k, 1]
        tz += a * pair_q[k, 2]
    return fx, fy, fz, tx, ty, tz


@njit(cache=True)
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
