"""One place for the Numba options of every kernel.

error_model="numpy": divisions need no zero check (the kernels guard their divisions);
fastmath without nnan/ninf, so NaN detection keeps working: contraction to FMA, no signed zeros,
reciprocal approximations allowed. Same compiler and flags give the same results, bit for bit.
"""
import hashlib
from pathlib import Path

from numba import njit

FASTMATH = {"nsz", "arcp", "contract"}


def kernel(**kw):
    """@njit with the package's options (cache on disk, numpy error model, safe fastmath)."""
    opts = {"cache": True, "error_model": "numpy", "fastmath": FASTMATH}
    opts.update(kw)
    return njit(**opts)


#: a parallel scan's chunks: at most MAX_CHUNKS, none under CHUNK_MIN items (scan_chunks)
MAX_CHUNKS = 64
CHUNK_MIN = 256


@kernel(inline="always")
def scan_chunks(n):
    """How many chunks a parallel scan over n items takes (at least 1): for scans whose answer
    does not depend on the split (a maximum), so that it is the same for any thread count."""
    return max(1, min(MAX_CHUNKS, n // CHUNK_MIN))


def drop_stale_cache(package: Path) -> None:
    """Drop the Numba cache files of `package` whenever any of its sources changed.

    Numba's on-disk cache (`cache=True`) checks only the source file of the cached function, not
    the kernels it inlines from other files; so that an edited contact law (or CG kernel) never
    runs from a stale cache, silostudy.dem and silostudy.cg call this at import.
    """
    digest = hashlib.sha256()
    for src in sorted(package.glob("*.py")):
        digest.update(src.name.encode())
        digest.update(src.read_bytes())
    cache = package / "__pycache__"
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
