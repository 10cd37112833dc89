"""netCDF outputs written atomically, a streaming snapshot writer, and the checkpoint format.

Every final output is written to `<name>.partial` next to its destination and renamed into place
(os.replace is atomic on POSIX; `atomic_path`), so a killed run never leaves a truncated file under
the final name, and a write that fails removes its partial.
Checkpoints are .npz archives with a SHA-256 of their content and the hash of the configuration
that produced them; a corrupt or foreign checkpoint is refused with a clear error.
"""
from __future__ import annotations

import hashlib
import io as _io
import json
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

from . import __version__
from .validate import ConfigError


def partial_path(path: Path, suffix: str = "") -> Path:
    """`<name>.partial` next to `path` (`suffix` after it, for writers that pick their format
    by the extension: matplotlib, Pillow)."""
    return path.with_name(path.name + ".partial" + suffix)


@contextmanager
def atomic_path(path: str | Path, suffix: str = "") -> Iterator[Path]:
    """The partial path to write `path` through, its folder made: renamed to `path` when the
    block ends, removed when it raises (the old file, if any, then stays as it was). Every
    final output goes through it."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = partial_path(path, suffix)
    try:
        yield tmp
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    os.replace(tmp, path)


def write_text(text: str, path: str | Path) -> Path:
    """Write a text output (markdown, HTML, YAML) atomically, UTF-8 (atomic_path)."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)


def write_netcdf(ds: xr.Dataset, path: str | Path, provenance: dict | None = None) -> Path:
    """Write a dataset atomically (NETCDF4, zlib level 1 on float variables), with the git state
    of silostudy, the `provenance` attributes given (silostudy.provenance.provenance) and the CF
    conventions (silostudy.provenance.with_cf)."""
    from .provenance import git_state, with_cf
    encoding = {k: {"zlib": True, "complevel": 1} for k, v in ds.data_vars.items()
                if v.dtype.kind == "f"}
    ds.attrs.setdefault("silostudy_version", __version__)
    commit, dirty = git_state()
    ds.attrs.setdefault("git_commit", commit)
    ds.attrs.setdefault("git_dirty", dirty)
    ds.attrs.update(provenance or {})
    with_cf(ds)
    with atomic_path(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
    return Path(path)


def benchmark_seconds(path: str | Path, column: str = "s") -> float:
    """A job's figure from its Snakemake benchmark file (TSV): `s` wall seconds, `cpu_time`
    CPU seconds (user + system, all threads); NaN if absent."""
    p = Path(path)
    if not p.is_file():
        return float("nan")
    lines = p.read_text().splitlines()
    if len(lines) < 2:
        return float("nan")
    header, row = lines[0].split("\t"), lines[-1].split("\t")
    try:
        return float(row[header.index(column)])
    except (ValueError, IndexError):
        return float("nan")


def core_seconds(path: str | Path, threads: int = 1) -> float:
    """Core-seconds a job held: wall time x threads. (Snakemake's `cpu_time` samples the process
    every few seconds and misses the end of a job: 30-40% short on the 50 s discharges of the
    reproduce study. Wall time is right on a machine the study has to itself, and grows when
    other work shares it.)"""
    return benchmark_seconds(path) * threads


def config_hash(doc) -> str:
    """A stable hash of a configuration mapping (JSON with sorted keys)."""
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


class SnapshotWriter:
    """Appends per-grain snapshots to a netCDF file (dims time, grain, xyz), then renames it.

    The file grows under `<path>.partial`; `seek(k)` lets a resumed run overwrite from record k.
    """

    def __init__(self, path: str | Path, n_grains: int, fields: dict[str, tuple[int, str, str]],
                 attrs: dict, resume: bool = False) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.tmp = partial_path(self.path)
        self.saved = self.path.with_name(self.path.name + ".ckpt")
        self.count = 0
        self.contact_offset = 0
        if resume and self.saved.exists():
            # HDF5 files are not crash-safe: resume from the copy made at the last checkpoint
            shutil.copyfile(self.saved, self.tmp)
            self.ds = netCDF4.Dataset(self.tmp, "a")
            return
        self.ds = netCDF4.Dataset(self.tmp, "w", format="NETCDF4")
        ds = self.ds
        ds.createDimension("time", None)
        ds.createDimension("grain", n_grains)
        ds.createDimension("xyz", 3)
        ds.createDimension("wxyz", 4)
        t = ds.createVariable("time", "f8", ("time",))
        t.units = "s"
        t.long_name = "simulated time"
        for name, (ncomp, units, long_name) in fields.items():
            dims = ("time", "grain") + (("xyz",) if ncomp == 3 else ("wxyz",) if ncomp == 4 else ())
            v = ds.createVariable(name, "f8", dims, zlib=True, complevel=1,
                                  chunksizes=(1, n_grains) + ((ncomp,) if ncomp > 1 else ()))
            v.units = units
            v.long_name = long_name
        ds.setncatts({k: _attr(v) for k, v in attrs.items()})
        ds.setncattr("silostudy_version", __version__)
        ds.setncattr("Conventions", "CF-1.10")

    def seek(self, k: int) -> None:
        """Continue writing at record k (after a resume), contacts included."""
        self.count = k
        self.contact_offset = 0
        if k > 0 and "contact_start" in self.ds.variables:
            self.contact_offset = int(self.ds["contact_start"][k - 1] + self.ds["contact_count"][k - 1])

    def _contact_variables(self) -> None:
        ds = self.ds
        if "contact_start" in ds.variables:
            return
        ds.createDimension("contact", None)
        for name, dims, long_name in (
                ("contact_start", ("time",), "index of the snapshot's first contact along dim "
                                             "contact"),
                ("contact_count", ("time",), "contacts in the snapshot"),
                ("contact_first", ("contact",), "grain the force acts on"),
                ("contact_second", ("contact",), "partner grain, or -1 - wall index for a wall "
                                                 "(0: bottom, 1: lateral)")):
            v = ds.createVariable(name, "i8", dims)
            v.units = "1"
            v.long_name = long_name
        v = ds.createVariable("contact_force", "f8", ("contact", "xyz"), zlib=True, complevel=1)
        v.units = "N"
        v.long_name = "force on the first grain"
        v = ds.createVariable("contact_point", "f8", ("contact", "xyz"), zlib=True, complevel=1)
        v.units = "m"
        v.long_name = "contact point"

    def append(self, time: float, values: dict[str, np.ndarray], contacts=None) -> None:
        """Write one snapshot; `contacts` = (first, second, force, point) arrays or None."""
        k = self.count
        self.ds["time"][k] = time
        for name, a in values.items():
            self.ds[name][k] = a
        if contacts is not None:
            self._contact_variables()
            first, second, force, point = contacts
            off = getattr(self, "contact_offset", 0)
            m = len(first)
            self.ds["contact_start"][k] = off
            self.ds["contact_count"][k] = m
            if m:
                self.ds["contact_first"][off:off + m] = first
                self.ds["contact_second"][off:off + m] = second
                self.ds["contact_force"][off:off + m] = force
                self.ds["contact_point"][off:off + m] = point
            self.contact_offset = off + m
        self.count += 1
        self.ds.sync()

    def checkpoint(self) -> None:
        """Copy the file as it is now next to the checkpoint (atomically); call before saving one."""
        self.ds.close()
        with atomic_path(self.saved) as tmp:
            shutil.copyfile(self.tmp, tmp)
        self.ds = netCDF4.Dataset(self.tmp, "a")

    def set_attrs(self, attrs: dict) -> None:
        """Add (or overwrite) global attributes, e.g. the run's regime before closing."""
        self.ds.setncatts({k: _attr(v) for k, v in attrs.items()})

    def close(self, finish: bool = True) -> None:
        self.ds.close()
        if finish:
            os.replace(self.tmp, self.path)
            self.saved.unlink(missing_ok=True)


def _attr(v):
    if isinstance(v, (bool, np.bool_)):
        return int(v)
    if isinstance(v, (dict, list, tuple)):
        return json.dumps(v, default=str)
    if v is None:
        return "none"
    return v


def save_checkpoint(path: str | Path, arrays: dict[str, np.ndarray], meta: dict) -> None:
    """Write a checkpoint atomically: arrays plus JSON metadata plus a SHA-256 of both."""
    buf = _io.BytesIO()
    meta_bytes = json.dumps(meta, sort_keys=True, default=str).encode()
    np.savez(buf, __meta__=np.frombuffer(meta_bytes, dtype=np.uint8), **arrays)
    payload = buf.getvalue()
    digest = hashlib.sha256(payload).hexdigest().encode()
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        f.write(digest + b"\n" + payload)
        f.flush()
        os.fsync(f.fileno())


def load_checkpoint(path: str | Path, expected_config: str | None = None):
    """(arrays, meta) of a checkpoint; ConfigError if corrupt or written for another config."""
    path = Path(path)
    raw = path.read_bytes()
    digest, _, payload = raw.partition(b"\n")
    if hashlib.sha256(payload).hexdigest().encode() != digest:
        raise ConfigError(f"checkpoint {path} is corrupt (checksum mismatch); delete it to start "
                          "the run afresh")
    with np.load(_io.BytesIO(payload)) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(arrays.pop("__meta__").tobytes().decode())
    if expected_config is not None and meta.get("config_hash") != expected_config:
        raise ConfigError(f"checkpoint {path} was written for another configuration "
                          f"({meta.get('config_hash')} != {expected_config}); delete it or use the "
                          "configuration it was written with")
    return arrays, meta
