"""One place for the Numba options of every kernel.

error_model="numpy": divisions need no zero check (the kernels guard their divisions);
fastmath without nnan/ninf, so NaN detection keeps working: contraction to FMA, no signed zeros,
reciprocal approximations allowed. Same compiler and flags give the same results, bit for bit.
"""
from numba import njit

FASTMATH = {"nsz", "arcp", "contract"}


def kernel(**kw):
    """@njit with the package's options (cache on disk, numpy error model, safe fastmath)."""
    opts = {"cache": True, "error_model": "numpy", "fastmath": FASTMATH}
    opts.update(kw)
    return njit(**opts)
