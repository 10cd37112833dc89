"""VTK export: the files read back (with the same library) give the snapshot's arrays."""
import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import meshio
import numpy as np
import pytest
import xarray as xr

from test_silo import filled, study  # noqa: F401  (module fixture: a settled tiny silo)
from silostudy.silo.protocol import discharge


def test_export_vtk_round_trip(filled, tmp_path):  # noqa: F811
    _, path = filled
    s = study(discharge={"duration": 0.2, "clog_time": 1.0, "snapshots": {"interval": 0.05}})
    discharge(s, path, 0.02, 1.0, tmp_path / "run", log=open(os.devnull, "w"))
    snap = tmp_path / "run" / "snapshots.nc"
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "export-vtk", str(snap),
                          "--out", str(tmp_path / "vtk")], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    ds = xr.open_dataset(snap)
    pvd = ET.parse(tmp_path / "vtk" / "snapshots.pvd").getroot()
    entries = pvd.find("Collection").findall("DataSet")
    assert len(entries) == ds.sizes["time"] == 4
    for k, entry in enumerate(entries):
        assert float(entry.get("timestep")) == pytest.approx(float(ds.time[k]))
        mesh = meshio.read(tmp_path / "vtk" / entry.get("file"))
        frame = ds.isel(time=k)
        keep = np.isfinite(frame.position.values[:, 0])
        ids = mesh.point_data["grain_id"]
        assert np.array_equal(ids, np.nonzero(keep)[0])
        assert np.array_equal(mesh.points, frame.position.values[keep])
        assert np.array_equal(mesh.point_data["velocity"], frame.velocity.values[keep])
        assert np.array_equal(mesh.point_data["angular_velocity"],
                              frame.angular_velocity.values[keep])
        assert np.allclose(mesh.point_data["radius"], s.radius)
    walls = meshio.read(tmp_path / "vtk" / "walls.vtu")
    rho = np.hypot(walls.points[:, 0], walls.points[:, 1])
    assert np.isclose(rho.max(), s.silo_radius) and np.isclose(rho.min(), 0.01)
    assert not list((tmp_path / "vtk").glob("*.partial*"))     # (each file written atomically)


def test_export_of_a_missing_file_is_a_clear_error(tmp_path):
    res = subprocess.run([sys.executable, "-m", "silostudy.cli", "export-vtk",
                          str(tmp_path / "none.nc"), "--out", str(tmp_path / "vtk")],
                         capture_output=True, text=True)
    assert res.returncode == 2 and "no such snapshot file" in res.stderr
