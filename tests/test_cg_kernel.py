"""The truncated Gaussian kernel: normalisation and the closed-form line integral."""
import math

import numpy as np
import pytest
from scipy import integrate

from silostudy.cg.kernel import gaussian_norm, phi, segment_integral

W = 2.9e-3
C = 3 * W


@pytest.mark.parametrize("cutoff", [2 * W, 3 * W, 4 * W])
def test_truncated_gaussian_integrates_to_one(cutoff):
    norm = gaussian_norm(W, cutoff)
    total, _ = integrate.quad(lambda r: 4 * math.pi * r * r * norm * math.exp(-r * r / (2 * W * W)),
                              0, cutoff, epsabs=0, epsrel=1e-13)
    assert total == pytest.approx(1.0, abs=1e-10)


def test_segment_integral_matches_brute_force_quadrature():
    rng = np.random.default_rng(3)
    norm = gaussian_norm(W, C)
    checked = 0
    for _ in range(200):
        a = rng.uniform(-1, 1, 3) * 6e-3
        b = a + rng.normal(size=3) * 4e-3
        p = rng.uniform(-1, 1, 3) * 8e-3

        def f(s):
            x = p - a - s * (b - a)
            return phi(float(x @ x), 0.5 / W ** 2, C * C, norm)

        # split the brute-force quadrature at the cutoff crossings (the kernel jumps there)
        d = b - a
        q = p - a
        A, B, Cq = d @ d, -2 * q @ d, q @ q - C * C
        disc = B * B - 4 * A * Cq
        pts = []
        if disc > 0:
            pts = [s for s in ((-B - math.sqrt(disc)) / (2 * A), (-B + math.sqrt(disc)) / (2 * A))
                   if 0 < s < 1]
        ref, _ = integrate.quad(f, 0, 1, points=pts or None, epsabs=1e-12 * norm, epsrel=1e-12,
                                limit=200)
        got = segment_integral(*p, *a, *b, W, C * C, norm)
        assert got == pytest.approx(ref, abs=1e-6 * norm)
        checked += ref > 0
    assert checked > 50


def test_an_edited_cg_source_drops_the_cached_kernels(tmp_path):
    """cg/ inlines kernel.py into cached ring sums: a change of any of its sources must drop the
    cache (silostudy.dem.jit.drop_stale_cache), as for dem/."""
    from silostudy.dem.jit import drop_stale_cache
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "kernel.py").write_text("x = 1\n")
    drop_stale_cache(pkg)
    stale = pkg / "__pycache__" / "rings.f-1.py311.nbi"
    stale.write_text("cached")
    drop_stale_cache(pkg)            # nothing changed: the cache stays
    assert stale.exists()
    (pkg / "kernel.py").write_text("x = 2\n")
    drop_stale_cache(pkg)            # an inlined source changed: the cache goes
    assert not stale.exists()
