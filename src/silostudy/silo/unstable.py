"""Runs that went bad, recorded instead of failed (`silostudy fill|discharge --record-unstable`).

A study that measures where a setting stops working (the trade study's ladders) needs a blown-up
run as a result, not as a failed job: the command then writes, in place of each output it owes, a
small netCDF file with no data whose attribute `unstable` says what went wrong, and exits 0. A
discharge from such a fill, and the coarse-graining of such a discharge, pass the mark on. Readers
ask `problem_of(path)`: None for a real output, else the cause.
"""
from __future__ import annotations

from pathlib import Path

import xarray as xr

from ..io import write_netcdf

#: the attribute that marks a stand-in for an output of a run that went bad
ATTRIBUTE = "unstable"


def write_marker(path: str | Path, problem: str, **attrs) -> Path:
    """Write the stand-in for one output: no data, `unstable` = the cause (atomically)."""
    ds = xr.Dataset(attrs={ATTRIBUTE: str(problem), **attrs})
    return write_netcdf(ds, path)


def problem_of(path: str | Path) -> str | None:
    """The cause if `path` is the stand-in of a run that went bad, else None."""
    with xr.open_dataset(path) as ds:
        problem = ds.attrs.get(ATTRIBUTE)
    return None if problem is None else str(problem)
