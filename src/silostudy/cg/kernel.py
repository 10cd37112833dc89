"""The coarse-graining function: a truncated Gaussian, normalised after truncation (Numba).

    phi(x) = A exp(-|x|^2 / (2 w^2))  for |x| < c,  0 beyond,
    A = 1 / ((2 pi w^2)^(3/2) [erf(a / sqrt 2) - sqrt(2 / pi) a exp(-a^2 / 2)]),  a = c / w,

so that the integral of phi over space is exactly 1. The line integral along a segment
(the contact-stress kernel of Goldhirsch, int_0^1 phi(p - x_a - s (x_b - x_a)) ds) is done in
closed form: the segment is cut to the part inside the cutoff sphere around p, and the Gaussian
integral along it is a difference of error functions (exact to round-off).
"""
from __future__ import annotations

import math

from ..dem.jit import kernel


def gaussian_norm(width: float, cutoff: float) -> float:
    """A of the truncated Gaussian (1/m^3) for width w and cutoff c (m)."""
    a = cutoff / width
    shell = math.erf(a / math.sqrt(2.0)) - math.sqrt(2.0 / math.pi) * a * math.exp(-0.5 * a * a)
    return 1.0 / ((2.0 * math.pi * width * width) ** 1.5 * shell)


@kernel(inline="always")
def phi(d2, inv2w2, c2, norm):
    """phi at squared distance d2 (m^2)."""
    if d2 >= c2:
        return 0.0
    return norm * math.exp(-d2 * inv2w2)


@kernel(inline="always")
def segment_integral(px, py, pz, ax, ay, az, bx, by, bz, width, c2, norm):
    """int_0^1 phi(p - a - s (b - a)) ds for the segment from a to b (dimension 1/m^3)."""
    dx = bx - ax
    dy = by - ay
    dz = bz - az
    L2 = dx * dx + dy * dy + dz * dz
    qx = px - ax
    qy = py - ay
    qz = pz - az
    q2 = qx * qx + qy * qy + qz * qz
    if L2 == 0.0:
        return phi(q2, 0.5 / (width * width), c2, norm)
    # |q - s d|^2 = L2 (s - s0)^2 + h2 with s0 the foot of the perpendicular
    s0 = (qx * dx + qy * dy + qz * dz) / L2
    h2 = q2 - s0 * s0 * L2
    if h2 < 0.0:
        h2 = 0.0
    if h2 >= c2:
        return 0.0
    half = math.sqrt((c2 - h2) / L2)  # the chord of the cutoff sphere: |s - s0| < half
    lo = max(0.0, s0 - half)
    hi = min(1.0, s0 + half)
    if hi <= lo:
        return 0.0
    k = math.sqrt(L2) / (math.sqrt(2.0) * width)
    return norm * math.exp(-0.5 * h2 / (width * width)) * math.sqrt(math.pi) / (2.0 * k) * (
        math.erf(k * (hi - s0)) - math.erf(k * (lo - s0)))
