"""`silostudy run`: advance a scene and write trajectory.nc and energy.nc."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

import json
import sys

from .dem.watchdog import SimulationError, diagnose
from .io import SnapshotWriter, write_netcdf
from .material import grain_mass
from .progress import Progress
from .provenance import provenance
from .regime import RegimeGuard, kinetic_ceiling
from .scene import Scene

#: per-grain snapshot fields: (components, units, long name)
SNAPSHOT_FIELDS = {
    "position": (3, "m", "grain centre"),
    "velocity": (3, "m s-1", "grain velocity"),
    "angular_velocity": (3, "rad s-1", "grain angular velocity"),
    "orientation": (4, "1", "orientation quaternion (w, x, y, z)"),
}
_ENGINE_NAME = {"position": "pos", "velocity": "vel", "angular_velocity": "omega_full",
                "orientation": "quat"}


def snapshot_values(engine, fields) -> dict[str, np.ndarray]:
    """The requested per-grain fields in original grain order (NaN for removed grains)."""
    return {f: engine.by_id(_ENGINE_NAME[f]) for f in fields}


def interval_steps(interval: float | None, dt: float, total: int) -> int:
    """An output interval (s) in whole steps (at least 1); the whole run when None."""
    if interval is None:
        return max(total, 1)
    return max(1, int(round(interval / dt)))


def run_scene(scene: Scene, out_dir: str | Path, progress_every: float = 10.0, log=None) -> dict:
    """Run `scene` for its duration; write `out_dir`/trajectory.nc and energy.nc. Returns a summary.

    The watchdog (NaN, overlap, the energy ceiling at the scene's a-priori impact speed) and the
    regime guard (silostudy.regime: impacts beyond the accuracy limit warn in the log, beyond the
    stability limit stop) look at the run after every output interval; both outputs carry the
    regime attributes."""
    log = log or sys.stderr
    out = Path(out_dir)
    engine = scene.engine()
    dt = scene.time_step
    total = int(round(scene.duration / dt))
    k_snap = interval_steps(scene.outputs.snapshot_interval, dt, total)
    k_energy = interval_steps(scene.outputs.energy_interval, dt, total)
    fields = [f for f in scene.outputs.fields]
    attrs = {"scene": scene.source, "time_step": dt, "duration": scene.duration,
             "n_grains": engine.n_total, "grain_radius": scene.radius,
             "walls": scene.walls.to_docs(),
             **provenance(config_files=[scene.path] if scene.path else ())}
    writer = SnapshotWriter(out / "trajectory.nc", engine.n_total,
                            {f: SNAPSHOT_FIELDS[f] for f in fields}, attrs)
    energy_rows: list[dict] = []
    times: list[float] = []
    progress = Progress("run", scene.duration, every=progress_every, stream=log)
    guard = RegimeGuard(scene.material, scene.radius, dt, "run", log=log)
    ceiling = kinetic_ceiling(grain_mass(scene.radius, scene.material.density),
                              scene.collision_speed())

    def record(step: int) -> None:
        if step % k_snap == 0 or step == total:
            writer.append(engine.time, snapshot_values(engine, fields))
        if step % k_energy == 0 or step == total:
            times.append(engine.time)
            energy_rows.append(engine.energies())

    def close_partial() -> None:
        writer.set_attrs(guard.attrs())
        writer.close(finish=False)

    record(0)
    step = 0
    while step < total:
        nxt = min(total, (step // k_snap + 1) * k_snap, (step // k_energy + 1) * k_energy)
        try:
            engine.run(nxt - step)
        except SimulationError:   # (a list build met a NaN before the watchdog's check)
            close_partial()
            raise
        progress.add_work((nxt - step) * engine.n)
        step = nxt
        problem = diagnose(engine, kinetic_ceiling=ceiling) or guard.observe(engine)
        if problem:
            record(step)
            close_partial()
            raise SimulationError(problem)
        record(step)
        progress.update(engine.time)
    writer.set_attrs(guard.attrs())
    writer.close()
    progress.update(engine.time, force=True)
    names = list(energy_rows[0]) if energy_rows else []
    ds = xr.Dataset({k: ("time", np.array([r[k] for r in energy_rows]), {"units": "J"})
                     for k in names}, coords={"time": ("time", np.array(times), {"units": "s"})})
    ds["total"] = sum(ds[k] for k in names if k != "dissipated")
    ds["total"].attrs["units"] = "J"
    ds["total"].attrs["long_name"] = "kinetic + elastic + gravitational potential energy"
    ds.attrs.update({k: json.dumps(v, default=str) if isinstance(v, (dict, list)) else v
                     for k, v in attrs.items()})
    ds.attrs.update(guard.attrs())
    write_netcdf(ds, out / "energy.nc")
    return {"steps": total, "rebuilds": engine.rebuilds, "particle_steps_per_s": progress.rate,
            "max_overlap": engine.max_overlap(), **guard.attrs()}
