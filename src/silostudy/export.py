"""`silostudy export-vtk`: snapshots as VTK files for ParaView or OVITO (via meshio).

One VTU file of points per snapshot (grain centres; point data radius, velocity, angular velocity,
grain id; removed grains are left out), the walls as one surface (`walls.vtu`: each wall's kind
triangulates itself, silostudy.dem.wallkinds; cell data `wall` is the wall's index), and a
ParaView `.pvd` collection listing the frames with their times. Open `snapshots.pvd` in ParaView and use a Glyph filter (sphere, scale by
radius) to see the grains.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np
import xarray as xr

from .io import atomic_path
from .silo.geometry import walls_of
from .validate import ConfigError


def walls_surface(attrs: dict) -> meshio.Mesh:
    """The walls of a snapshot file as one triangle mesh (silostudy.silo.geometry.walls_of)."""
    walls, extent = walls_of(attrs)
    pts, tri, owner = walls.surfaces(extent)
    return meshio.Mesh(pts, [("triangle", tri)], cell_data={"wall": [owner]})


def export_vtk(snapshots: str | Path, out: str | Path) -> list[Path]:
    """Write the VTU frames, walls.vtu and snapshots.pvd into `out`; returns the frame files."""
    path = Path(snapshots)
    if not path.is_file():
        raise ConfigError(f"no such snapshot file: {path}")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    ds = xr.open_dataset(path)
    radius = float(ds.attrs.get("grain_radius", np.nan))
    frames = []
    for k in range(ds.sizes["time"]):
        f = ds.isel(time=k)
        pos = f.position.values
        keep = np.isfinite(pos[:, 0])
        ids = np.nonzero(keep)[0]
        data = {"radius": np.full(len(ids), radius), "grain_id": ids.astype(np.int64)}
        for name in ("velocity", "angular_velocity"):
            if name in f:
                data[name] = f[name].values[keep]
        mesh = meshio.Mesh(pos[keep], [("vertex", np.arange(len(ids)).reshape(-1, 1))],
                           point_data=data)
        target = out / f"frame_{k:05d}.vtu"
        with atomic_path(target, suffix=".vtu") as tmp:     # (meshio picks the format by it)
            meshio.write(tmp, mesh)
        frames.append(target)
    if "silo_radius" in ds.attrs or "walls" in ds.attrs:
        with atomic_path(out / "walls.vtu", suffix=".vtu") as tmp:
            meshio.write(tmp, walls_surface(ds.attrs))
    root = ET.Element("VTKFile", type="Collection", version="0.1")
    coll = ET.SubElement(root, "Collection")
    for t, frame in zip(ds.time.values, frames):
        ET.SubElement(coll, "DataSet", timestep=f"{float(t):.9g}", part="0", file=frame.name)
    with atomic_path(out / "snapshots.pvd") as tmp:
        ET.ElementTree(root).write(tmp, xml_declaration=True)
    ds.close()
    return frames
