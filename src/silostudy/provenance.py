"""Where an output came from: attributes that trace a table or a run back to its code, config and
inputs, and the CF conventions every netCDF output follows.

Every netCDF file silostudy writes (silostudy.io.write_netcdf) carries:

- `git_commit` and `git_dirty` of the silostudy checkout that wrote it ("unknown" outside a git
  clone), and `silostudy_version`;
- `study`, `physics_hash`, `protocol_hash` (the hashes that key the outputs) where known;
- `config_files` and `config_sha256`: the config file(s) it was made from and their SHA-256;
- `inputs`: a JSON list of {path, sha256} of the files it was reduced from;
- `Conventions = "CF-1.10"`, `units` on every numeric variable and coordinate, and a `long_name`
  on every variable and coordinate (`cf_problems` lists what is missing).
"""
from __future__ import annotations

import hashlib
import json
import subprocess
from functools import lru_cache
from pathlib import Path

import numpy as np
import xarray as xr

CONVENTIONS = "CF-1.10"


@lru_cache(maxsize=None)
def git_state(start: str | None = None) -> tuple[str, str]:
    """(commit, dirty) of the git checkout holding `start` (default: the silostudy package):
    dirty is "1" when tracked files differ from the commit, "unknown" outside a clone."""
    where = Path(start) if start else Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "-C", str(where), "rev-parse", "HEAD"], check=True,
                                capture_output=True, text=True, timeout=10).stdout.strip()
        status = subprocess.run(["git", "-C", str(where), "status", "--porcelain",
                                 "--untracked-files=no"], check=True, capture_output=True,
                                text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown", "unknown"
    return commit, "1" if status.strip() else "0"


def sha256_file(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def provenance(study: str | None = None, config_files=(), inputs=(), **hashes) -> dict:
    """The provenance attributes (see the module docstring); `hashes`: physics_hash=...,
    protocol_hash=... (None values are left out)."""
    commit, dirty = git_state()
    out = {"git_commit": commit, "git_dirty": dirty}
    if study:
        out["study"] = study
    out.update({k: v for k, v in hashes.items() if v is not None})
    files = [str(p) for p in config_files]
    if files:
        out["config_files"] = json.dumps(files)
        out["config_sha256"] = json.dumps([sha256_file(p) if Path(p).is_file() else "missing"
                                           for p in files])
    if inputs:
        out["inputs"] = json.dumps([{"path": str(p), "sha256": sha256_file(p)} for p in inputs])
    return out


def cf_problems(ds: xr.Dataset) -> list[str]:
    """What keeps `ds` from the CF attributes silostudy promises (empty when none)."""
    problems = []
    if ds.attrs.get("Conventions") != CONVENTIONS:
        problems.append(f"Conventions is not {CONVENTIONS}")
    for name, var in list(ds.data_vars.items()) + list(ds.coords.items()):
        if "long_name" not in var.attrs:
            problems.append(f"{name}: no long_name")
        if np.issubdtype(var.dtype, np.number) and "units" not in var.attrs:
            problems.append(f"{name}: no units")
    return problems


def with_cf(ds: xr.Dataset) -> xr.Dataset:
    """`ds` with Conventions set and a long_name on every variable and coordinate that lacks
    one (its name, spelt out); units are never invented (cf_problems reports them)."""
    ds.attrs["Conventions"] = CONVENTIONS
    for name in list(ds.data_vars) + list(ds.coords):
        var = ds[name]
        if "long_name" not in var.attrs:
            var.attrs["long_name"] = str(name).replace("_", " ")
    return ds


def for_rule(smk) -> dict:
    """The provenance of a Snakemake rule's output, from inside its script: the rule's
    `params.provenance` (study, hashes, config files) and its input files."""
    given = dict(smk.params.get("provenance", {}) or {})
    inputs = [str(p) for p in smk.input if Path(str(p)).is_file()]
    return provenance(given.pop("study", None), given.pop("config_files", ()), inputs, **given)
