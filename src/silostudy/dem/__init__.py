"""The DEM engine: hot loops as module-level @njit kernels over flat arrays.

Numba's on-disk cache (`cache=True`) checks only the source file of the cached function, not the
kernels it inlines from other files. So that an edited contact law never runs from a stale cache,
the cache files of this package are dropped whenever any source file here changes.
"""
from __future__ import annotations

import hashlib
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


_drop_stale_numba_cache()
