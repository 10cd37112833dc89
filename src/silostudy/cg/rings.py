"""Coarse-grained fields averaged over the azimuth, on an (r, z) grid of rings (Numba kernels).

A field at the ring (r, z) is the azimuthal mean of the 3D coarse-grained field on that ring.
Each grain (or contact) visits only the nodes within the kernel's reach, and on each node only the
arc of the ring inside the cutoff, integrated by Gauss-Legendre in the angle: the cost grows with
grains times kernel support, not with grid size times grains.

Vector and tensor fields are given in the local cylindrical basis (e_r, e_theta, e_z) of each
point of the ring before averaging; tensors have 9 components in the order
(rr, r theta, rz, theta r, theta theta, theta z, zr, z theta, zz), the first index being the
force (or velocity) component, the second the branch (or velocity) component.

Sign conventions (Goldhirsch; the paper's Eqs. 5 and 6): sigma_c = -sum f_ij (x) r_ij int phi ds
(one term per contact, force on i, r_ij = x_i - x_j; for a wall, the branch from the centre to the
contact point), sigma_k = -sum m v' (x) v' phi. Both are tension-positive, so a static bed under
gravity has sigma_zz < 0 and d sigma_zz / dz + (1/r) d(r sigma_zr) / dr = rho g.
"""
from __future__ import annotations

import math

import numpy as np

from ..dem.jit import kernel
from .kernel import phi, segment_integral

GL_T, GL_W = np.polynomial.legendre.leggauss(16)


@kernel(inline="always")
def _arc(rk, rho, base, c2):
    """Half-angle of the arc of the ring r = rk inside the cutoff around a point at radius rho."""
    if rk == 0.0 or rho == 0.0:
        return math.pi
    cosmax = 1.0 - (c2 - base) / (2.0 * rk * rho)
    if cosmax <= -1.0:
        return math.pi
    if cosmax >= 1.0:
        return 0.0
    return math.acos(cosmax)


@kernel(inline="always")
def _range(nodes, lo, hi):
    """Indices [a, b) of the sorted `nodes` in the open interval (lo, hi)."""
    return np.searchsorted(nodes, lo, side="right"), np.searchsorted(nodes, hi, side="left")


@kernel()
def grain_sums(pos, vel, mass, r_nodes, z_nodes, width, cutoff, norm, gl_t, gl_w, kinetic, V,
               rho, mom, sk):
    """One pass over the grains, each visiting the ring nodes and arcs inside its cutoff.

    kinetic=False: add sum m phi (kg/m^3) to rho[r, z] and sum m v phi to mom[r, z, (r, t, z)].
    kinetic=True: add -sum m v' v' phi (Pa) to sk[r, z, 9], v' = v - V(r, z) (V in (r, t, z)).
    """
    c2 = cutoff * cutoff
    inv2w2 = 0.5 / (width * width)
    for i in range(pos.shape[0]):
        x = pos[i, 0]
        y = pos[i, 1]
        z = pos[i, 2]
        if not math.isfinite(x):
            continue
        ri = math.hypot(x, y)
        ti = math.atan2(y, x)
        k0, k1 = _range(r_nodes, ri - cutoff, ri + cutoff)
        l0, l1 = _range(z_nodes, z - cutoff, z + cutoff)
        m = mass[i]
        for k in range(k0, k1):
            rk = r_nodes[k]
            for l in range(l0, l1):
                dz = z_nodes[l] - z
                base = (rk - ri) ** 2 + dz * dz
                if base >= c2:
                    continue
                half = _arc(rk, ri, base, c2)
                for q in range(gl_t.shape[0]):
                    delta = half * gl_t[q]
                    d2 = base + 2.0 * rk * ri * (1.0 - math.cos(delta))
                    wgt = m * phi(d2, inv2w2, c2, norm) * half * gl_w[q] / (2.0 * math.pi)
                    th = ti + delta
                    ct = math.cos(th)
                    st = math.sin(th)
                    a0 = vel[i, 0] * ct + vel[i, 1] * st
                    a1 = -vel[i, 0] * st + vel[i, 1] * ct
                    a2 = vel[i, 2]
                    if not kinetic:
                        rho[k, l] += wgt
                        mom[k, l, 0] += wgt * a0
                        mom[k, l, 1] += wgt * a1
                        mom[k, l, 2] += wgt * a2
                        continue
                    a0 -= V[k, l, 0]
                    a1 -= V[k, l, 1]
                    a2 -= V[k, l, 2]
                    sk[k, l, 0] -= wgt * a0 * a0
                    sk[k, l, 1] -= wgt * a0 * a1
                    sk[k, l, 2] -= wgt * a0 * a2
                    sk[k, l, 3] -= wgt * a1 * a0
                    sk[k, l, 4] -= wgt * a1 * a1
                    sk[k, l, 5] -= wgt * a1 * a2
                    sk[k, l, 6] -= wgt * a2 * a0
                    sk[k, l, 7] -= wgt * a2 * a1
                    sk[k, l, 8] -= wgt * a2 * a2


@kernel()
def contact_stress(start, end, force, r_nodes, z_nodes, width, cutoff, norm, gl_t, gl_w, sc):
    """Add -f (x) b int phi ds (Pa) to sc[r, z, 9] for every contact.

    For a contact, the segment runs from `start` (the centre of the grain the force acts on) to
    `end` (the partner's centre, or the contact point on a wall); b = start - end.
    """
    c2 = cutoff * cutoff
    for m in range(start.shape[0]):
        ax, ay, az = start[m, 0], start[m, 1], start[m, 2]
        bx, by, bz = end[m, 0], end[m, 1], end[m, 2]
        # reach of the segment: a sphere around its midpoint, radius cutoff + half its length
        mx, my, mz = 0.5 * (ax + bx), 0.5 * (ay + by), 0.5 * (az + bz)
        half_len = 0.5 * math.sqrt((bx - ax) ** 2 + (by - ay) ** 2 + (bz - az) ** 2)
        reach = cutoff + half_len
        reach2 = reach * reach
        rm = math.hypot(mx, my)
        tm = math.atan2(my, mx)
        k0, k1 = _range(r_nodes, rm - reach, rm + reach)
        l0, l1 = _range(z_nodes, mz - reach, mz + reach)
        fx, fy, fz = force[m, 0], force[m, 1], force[m, 2]
        brx, bry, brz = ax - bx, ay - by, az - bz
        for k in range(k0, k1):
            rk = r_nodes[k]
            for l in range(l0, l1):
                zl = z_nodes[l]
                dz = zl - mz
                base = (rk - rm) ** 2 + dz * dz
                if base >= reach2:
                    continue
                half = _arc(rk, rm, base, reach2)
                for q in range(gl_t.shape[0]):
                    th = tm + half * gl_t[q]
                    ct = math.cos(th)
                    st = math.sin(th)
                    s = segment_integral(rk * ct, rk * st, zl, ax, ay, az, bx, by, bz, width, c2,
                                         norm)
                    if s == 0.0:
                        continue
                    wgt = s * half * gl_w[q] / (2.0 * math.pi)
                    f0 = fx * ct + fy * st
                    f1 = -fx * st + fy * ct
                    b0 = brx * ct + bry * st
                    b1 = -brx * st + bry * ct
                    sc[k, l, 0] -= wgt * f0 * b0
                    sc[k, l, 1] -= wgt * f0 * b1
                    sc[k, l, 2] -= wgt * f0 * brz
                    sc[k, l, 3] -= wgt * f1 * b0
                    sc[k, l, 4] -= wgt * f1 * b1
                    sc[k, l, 5] -= wgt * f1 * brz
                    sc[k, l, 6] -= wgt * fz * b0
                    sc[k, l, 7] -= wgt * fz * b1
                    sc[k, l, 8] -= wgt * fz * brz
