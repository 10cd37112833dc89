"""Atomic outputs (silostudy.io.atomic_path): a write that fails keeps the old file, no partial."""
import numpy as np
import pytest
import xarray as xr

from silostudy.io import atomic_path, write_netcdf


def test_a_netcdf_write_that_fails_keeps_the_old_file_and_leaves_no_partial(tmp_path):
    path = tmp_path / "table.nc"
    write_netcdf(xr.Dataset({"Q": ("D", np.array([1.0, 2.0]))}), path)
    with pytest.raises(Exception):          # an object array netCDF cannot store
        write_netcdf(xr.Dataset({"Q": ("D", np.array([{}, {}], dtype=object))}), path)
    assert xr.load_dataset(path).Q.values.tolist() == [1.0, 2.0]
    assert not list(tmp_path.glob("*.partial*"))


def test_the_partial_becomes_the_file_only_when_the_block_ends(tmp_path):
    path = tmp_path / "sub" / "fig.png"
    with atomic_path(path, suffix=".png") as tmp:
        assert tmp.name == "fig.png.partial.png" and tmp.parent.is_dir()
        tmp.write_bytes(b"x")
        assert not path.exists()
    assert path.read_bytes() == b"x" and not tmp.exists()
