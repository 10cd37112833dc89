"""The DEM engine: hot loops as module-level @njit kernels over flat arrays.

Numba's on-disk cache (`cache=True`) checks only the source file of the cached function, not the
kernels it inlines from other files. So that an edited contact law never runs from a stale cache,
the cache files of this package are dropped whenever any source file here changes
(silostudy.dem.jit.drop_stale_cache; silostudy.cg does the same for its kernels).
"""
from __future__ import annotations

import os
from pathlib import Path

from .jit import drop_stale_cache


def _pin_threading_layer() -> None:
    """OpenMP first: on the 2-core development machine it scales 1.9x with 2 threads, workqueue
    1.4x (and workqueue is 2x slower serially). A user's NUMBA_THREADING_LAYER still wins."""
    import numba
    if "NUMBA_THREADING_LAYER" not in os.environ:
        numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]


drop_stale_cache(Path(__file__).parent)
_pin_threading_layer()
