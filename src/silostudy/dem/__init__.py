"""The DEM engine: hot loops as module-level @njit kernels over flat arrays.

Numba's on-disk cache (`cache=True`) checks only the source file of the cached function, not the
kernels it inlines from other files. So that an edited contact law never runs from a stale cache,
the cache files of this package are dropped whenever any source file here changes.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path


def _drop_stale_numba_cache() -> None:
    here = Path(__file__).parent
    digest = hashlib.sha256()
    for src in sorted(here.glob("*.py")):
        digest.update(src.name.encode())
        digest.update(src.read_bytes())
    cache = here / "__pycache__"
    stamp = cache / "silostudy-kernels.sha256"
    try:
        if stamp.exists() and stamp.read_text() == digest.hexdigest():
            return
        cache.mkdir(exist_ok=True)
        for f in list(cache.glob("*.nbi")) + list(cache.glob("*.nbc")):
            f.unlink(missing_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:  # read-only install: Numba then compiles in memory
        pass


def _pin_threading_layer() -> None:
    """OpenMP first: on the 2-core development machine it scales 1.9x with 2 threads, workqueue
    1.4x (and workqueue is 2x slower serially). A user's NUMBA_THREADING_LAYER still wins."""
    import numba
    if "NUMBA_THREADING_LAYER" not in os.environ:
        numba.config.THREADING_LAYER_PRIORITY = ["omp", "tbb", "workqueue"]


_drop_stale_numba_cache()
_pin_threading_layer()
