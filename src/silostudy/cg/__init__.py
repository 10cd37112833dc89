"""Coarse-graining: kernels (kernel.py), azimuthal ring sums (rings.py), fields of a frame and
their time average (axisymmetric.py).

rings.py inlines kernels from kernel.py into cached functions, which Numba's cache does not see:
the cache files of this package are dropped whenever any of its sources changes, as for dem/.
"""
from pathlib import Path

from ..dem.jit import drop_stale_cache

drop_stale_cache(Path(__file__).parent)
