"""Hertz-Mindlin contact law with tangential history truncated at Coulomb (Numba kernels).

`Contact` holds the law's constants, built once from the material by `Contact.of(material)`; the
kernels take it whole. One function, `hertz_mindlin`, serves grain-grain and grain-wall contacts.
It sees scalars only and returns a tuple, so it inlines without allocation. The grain-grain and
grain-wall passes call it in a loop over contacts gathered into columns, which LLVM vectorises,
turning its branches into selects (silostudy.dem.columns; tests/test_pairs.py checks it): a
branch added here must stay one that LLVM can do so with (no loads or stores under it).

Conventions: `n` is the unit normal pointing from the partner (grain j or the wall) towards grain i;
`overlap` delta > 0; `(vx, vy, vz)` is the velocity of i relative to the partner at the contact point;
the returned force acts on i. The tangential spring `xi` is the accumulated relative tangential
displacement of i with respect to the partner (m), kept in the current tangent plane.

    k_n = 4/3 Y* sqrt(R* delta)       S_n = 2 Y* sqrt(R* delta)       gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*)
    k_t = 8 G* sqrt(R* delta) = S_t   gamma_t = -2 sqrt(5/6) beta sqrt(S_t m*)
    F_n = max(0, k_n delta - gamma_n v_n) n,   F_t = -(k_t xi + gamma_t v_t),   |F_t| <= mu |F_n|

While sliding, F_t = mu |F_n| along the trial force and the spring is truncated to xi = -F_t / k_t.

A new contact parameter: a field of `Contact` (and its line in `Contact.of`), the material
property it comes from (silostudy.material), and its use in `hertz_mindlin`; nothing else.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from .jit import kernel

SQRT_5_6 = math.sqrt(5.0 / 6.0)


class Contact(NamedTuple):
    """Constants of the contact law (SI), for grain-grain and grain-wall contacts alike."""

    y_eff: float      # Y* (Pa)
    g_eff: float      # G* (Pa)
    beta: float       # calibrated damping exponent (< 0; silostudy.material.calibrated_beta)
    mu: float         # Coulomb friction coefficient
    kn: float         # 4/3 Y*: k_n = kn sqrt(R* delta)
    kt: float         # 8 G*:   k_t = kt sqrt(R* delta)
    damp_n: float     # -2 sqrt(5/6) beta sqrt(2 Y*): gamma_n = damp_n sqrt(sqrt(R* delta) m*)
    damp_t: float     # -2 sqrt(5/6) beta sqrt(8 G*)
    # model conventions (silostudy.material.Conventions; the defaults are silostudy's own, the
    # alternatives those of other codes, for the cross-check with LIGGGHTS):
    clip_normal: float = 1.0     # 1: F_n clipped at 0 (no attraction); 0: allowed below 0
    rescale_spring: float = 1.0  # 1: the spring keeps its length when rotated onto the tangent
    #                              plane; 0: it is projected only
    wall_arm_radius: float = 0.0  # 0: wall torques act at the wall surface point (r - overlap);
    #                               1: at the grain radius r

    @classmethod
    def of(cls, material) -> "Contact":
        """From a silostudy.material.Material (its conventions included)."""
        conv = material.conventions
        beta = material.textbook_beta if conv.damping == "textbook" else material.damping_beta
        return cls.from_moduli(material.effective_youngs_modulus,
                               material.effective_shear_modulus, beta, material.friction,
                               clip_normal=float(conv.normal_force == "clipped"),
                               rescale_spring=float(conv.spring_rotation == "rescale"),
                               wall_arm_radius=float(conv.wall_lever == "radius"))

    @classmethod
    def from_moduli(cls, y_eff: float, g_eff: float, beta: float, mu: float,
                    **conventions) -> "Contact":
        return cls(y_eff, g_eff, beta, mu, 4.0 / 3.0 * y_eff, 8.0 * g_eff,
                   -2.0 * SQRT_5_6 * beta * math.sqrt(2.0 * y_eff),
                   -2.0 * SQRT_5_6 * beta * math.sqrt(8.0 * g_eff), **conventions)


@kernel(inline="always")
def hertz_mindlin(c, nx, ny, nz, overlap, r_eff, m_eff, vx, vy, vz, xix, xiy, xiz, dt, track):
    """Force on grain i and the updated tangential spring of one contact (`c`: a Contact).

    Returns (fx, fy, fz, xix, xiy, xiz, dissipated) with `dissipated` the energy (J) taken out of
    the contact during this step by viscous damping and Coulomb sliding when `track` is true
    (0 otherwise: the energy books cost ~10 flops a contact and only energy output reads them).
    """
    sqrt_rd = math.sqrt(r_eff * overlap)
    k_n = c.kn * sqrt_rd
    k_t = c.kt * sqrt_rd
    # sqrt(S m*) = sqrt(const) sqrt(sqrt_rd m*): one square root for both damping coefficients
    root = math.sqrt(sqrt_rd * m_eff)
    gamma_n = c.damp_n * root
    gamma_t = c.damp_t * root

    v_n = vx * nx + vy * ny + vz * nz
    elastic = k_n * overlap
    f_n = elastic - gamma_n * v_n
    if f_n < 0.0 and c.clip_normal > 0.0:
        f_n = 0.0                        # no attraction (a NaN stays NaN for the watchdog)
    # what the elastic force does on the relative motion but the contact does not pass on
    dissipated = (elastic - f_n) * v_n * dt if track else 0.0

    # tangential relative velocity
    tx = vx - v_n * nx
    ty = vy - v_n * ny
    tz = vz - v_n * nz

    # rotate the stored spring onto the current tangent plane, keeping its length
    old2 = xix * xix + xiy * xiy + xiz * xiz
    if old2 > 0.0:
        xi_n = xix * nx + xiy * ny + xiz * nz
        xix -= xi_n * nx
        xiy -= xi_n * ny
        xiz -= xi_n * nz
        new2 = old2 - xi_n * xi_n
        if new2 > 0.0:
            ratio = xi_n * xi_n / new2
            # sqrt(old2 / new2) = sqrt(1 + ratio); the plane turns little in a step, so the
            # series (error < ratio^3 / 16 < 1e-13 here) saves a square root
            if ratio < 1e-4:
                scale = 1.0 + ratio * (0.5 - 0.125 * ratio)
            else:
                scale = math.sqrt(1.0 + ratio)
            if c.rescale_spring > 0.0:
                xix *= scale
                xiy *= scale
                xiz *= scale
    xix += tx * dt
    xiy += ty * dt
    xiz += tz * dt

    fx = -(k_t * xix + gamma_t * tx)
    fy = -(k_t * xiy + gamma_t * ty)
    fz = -(k_t * xiz + gamma_t * tz)
    ft2 = fx * fx + fy * fy + fz * fz
    f_coulomb = c.mu * abs(f_n)
    if ft2 > f_coulomb * f_coulomb:
        # sliding: cap the force at the Coulomb limit and truncate the spring to match
        ratio = f_coulomb / math.sqrt(ft2) if ft2 > 0.0 else 0.0
        fx *= ratio
        fy *= ratio
        fz *= ratio
        # the spring carries the whole Coulomb force while sliding (no damping part), so that
        # 1/2 k_t xi^2 is energy the contact really holds
        if k_t > 0.0:
            xix = -fx / k_t
            xiy = -fy / k_t
            xiz = -fz / k_t
        if track:
            kept2 = xix * xix + xiy * xiy + xiz * xiz
            # work fed into the contact by the slip, less what the spring gained
            dissipated += -(fx * tx + fy * ty + fz * tz) * dt - 0.5 * k_t * (kept2 - old2)
    elif track:
        dissipated += gamma_t * (tx * tx + ty * ty + tz * tz) * dt

    return (f_n * nx + fx, f_n * ny + fy, f_n * nz + fz, xix, xiy, xiz, dissipated)


@kernel(inline="always")
def elastic_energy(overlap, r_eff, y_eff, g_eff, xix, xiy, xiz):
    """Energy (J) stored in one contact: Hertz normal 8/15 Y* sqrt(R*) delta^(5/2) plus 1/2 k_t xi^2."""
    sqrt_rd = math.sqrt(r_eff * overlap)
    k_t = 8.0 * g_eff * sqrt_rd
    return 8.0 / 15.0 * y_eff * sqrt_rd * overlap * overlap + 0.5 * k_t * (
        xix * xix + xiy * xiy + xiz * xiz)
