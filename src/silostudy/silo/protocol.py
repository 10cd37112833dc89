"""The silo protocol on top of the engine: fill (rain and settle), then discharge (M(t), clogs).

Both commands checkpoint the whole state atomically at a wall-clock interval; rerunning the same
command after a kill resumes from the checkpoint and ends with outputs equal bit for bit to those
of an uninterrupted run (the run is deterministic for a given thread count).
"""
from __future__ import annotations

import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from .. import __version__
from ..dem.contact import Contact
from ..dem.engine import Engine, Setup, Start
from ..dem.watchdog import SimulationError, diagnose
from ..io import SnapshotWriter, load_checkpoint, save_checkpoint, write_netcdf
from ..progress import Progress
from ..provenance import provenance, sha256_file
from ..regime import RegimeGuard, check_time_step, kinetic_ceiling as energy_ceiling
from ..validate import ConfigError
from .config import FILL_SPEED, G, Study, load_study
from .fillfile import continuation_of, fill_dataset, require_history
from .geometry import lattice_in_cylinder, silo_walls
from .record import CLOGGED, EMPTIED, FINISHED, FLOWING, DischargeRecorder
from .unstable import problem_of, write_marker


#: the lattice's gap (in grain radii) of the `rain` fill protocol: spacing 1.4 d, the grains
#: start up to ~0.35 m high in the cross-check's silo and fall
RAIN_GAP = 0.2


class Checkpointer:
    """Saves engine + protocol state every `interval` wall-clock seconds, atomically."""

    def __init__(self, path: Path, interval: float, config: str) -> None:
        self.path = path
        self.interval = interval
        self.config = config
        self.last = time.perf_counter()

    def load(self):
        if not self.path.exists():
            return None
        return load_checkpoint(self.path, self.config)

    def maybe_save(self, arrays_fn, meta: dict, before=None) -> bool:
        """Save if the interval has passed; `before()` runs first (e.g. the snapshot file's copy)."""
        if time.perf_counter() - self.last < self.interval:
            return False
        if before is not None:
            before()
        save_checkpoint(self.path, arrays_fn(), {**meta, "config_hash": self.config})
        self.last = time.perf_counter()
        return True

    def done(self) -> None:
        self.path.unlink(missing_ok=True)


def set_threads(study: Study) -> None:
    """Numba's thread count for a run: the study's `threads`, at most what Numba was started
    with (NUMBA_NUM_THREADS)."""
    import numba
    numba.set_num_threads(min(study.threads, numba.config.NUMBA_NUM_THREADS))


def silo_engine(study: Study, pos, vel=None, omega=None, walls=None, sink_z=None,
                contact_output=False, material=None, continuation=None) -> Engine:
    """The engine of a study's silo (fill or discharge): the study's material (or `material`),
    grains, time step and skin, gravity along -z, the closed silo unless `walls` are given; no
    energy books. With `continuation` (silostudy.dem.history) it goes on from another engine's
    state (`omega` then the half-step angular velocity)."""
    m = material or study.material
    contact = Contact.of(m)
    return Engine(Start(pos, study.radius, m.density, vel, omega, continuation), contact,
                  walls or silo_walls(study.silo_radius),
                  Setup(study.time_step, (0.0, 0.0, -G), skin=study.skin, sink_z=sink_z,
                        contact_output=contact_output,
                        energy_books=False))   # nothing reads them


def discharge_engine(study: Study, filled: xr.Dataset, walls, sink_z=None,
                     contact_output=False) -> Engine:
    """The engine of a discharge from a fill dataset: with `discharge.contact_history: keep`
    the fill's whole state goes on (its springs, forces and the leap-frog's half-step spins; a
    grain over the orifice loses its spring on the bottom at the first force pass, when it no
    longer touches it); with `reset` the positions, velocities and full-step spins only, every
    spring zero."""
    material = study.discharge_material()
    if study.contact_history == "keep":
        pos, vel, omega, cont = continuation_of(filled)
        return silo_engine(study, pos, vel, omega, walls, sink_z=sink_z,
                           contact_output=contact_output, material=material,
                           continuation=cont)
    return silo_engine(study, filled.position.values, filled.velocity.values,
                       filled.angular_velocity.values, walls, sink_z=sink_z,
                       contact_output=contact_output, material=material)


def _attrs(study: Study, **extra) -> dict:
    doc = study.doc
    a = {"silostudy_version": __version__, "study": doc["study"], "n_grains": study.count,
         "grain_diameter": study.diameter, "silo_radius": study.silo_radius,
         "silo_height": study.silo_height, "time_step": study.time_step,
         "youngs_modulus": study.material.youngs_modulus,
         "poisson_ratio": study.material.poisson_ratio,
         "shear_modulus": study.material.shear, "restitution": study.material.restitution,
         "friction": study.material.friction, "density": study.material.density}
    a.update(provenance(doc["study"], [study.source] if study.source else (),
                        physics_hash=study.physics_hash(), protocol_hash=study.discharge_hash()))
    a.update(extra)
    return a


# ------------------------------------------------------------------------------------------ fill
def fill(study: Study, seed: int, out: str | Path, checkpoint_every: float | None = None,
         log=sys.stderr) -> xr.Dataset:
    """Rain N grains into the closed silo and let them settle; write and return fill.nc.

    Settled means: the mean kinetic energy per grain is below `fill.settle_kinetic_energy`
    (default 1e-3 m g d) after at least `fill.min_time`. Not settled by `fill.max_time` is an error.
    """
    out = Path(out)
    set_threads(study)
    rng_pos = lattice_in_cylinder(study.count, study.radius, study.silo_radius, study.silo_height,
                                  seed, gap=RAIN_GAP if study.fill_protocol == "rain" else 0.03)
    rng = np.random.default_rng(seed + 7919)
    vel = rng.normal(scale=FILL_SPEED / 4, size=rng_pos.shape)
    engine = silo_engine(study, rng_pos, vel)
    ckpt = Checkpointer(out.with_name(out.name + ".ckpt"),
                        checkpoint_every or study.checkpoint_interval,
                        study.physics_hash() + f"-seed{seed}")
    guard = _guard(study, "fill", log)
    saved = ckpt.load()
    if saved is not None:
        engine.restore(saved[0])
        guard.max_overlap = float(saved[1].get("regime_max_overlap", 0.0))
        print(f"[fill] resumed from {ckpt.path} at t = {engine.time:.4f} s", file=log)
    chunk = max(1, int(round(0.005 / study.time_step)))
    progress = Progress("fill", study.fill_max_time, stream=log)
    while True:
        engine.run(chunk)
        progress.add_work(chunk * engine.n)
        problem = diagnose(engine, kinetic_ceiling=kinetic_ceiling(study)) or guard.observe(engine)
        if problem:
            raise SimulationError(f"fill: {problem}")
        ke = 0.5 * float(np.sum(engine.mass[:, None] * engine.vel ** 2)) / engine.n
        progress.update(engine.time, f"mean KE per grain {ke:.3g} J "
                                     f"(settled below {study.settle_kinetic_energy:.3g} J)")
        if engine.time >= study.fill_min_time and ke < study.settle_kinetic_energy:
            break
        if engine.time >= study.fill_max_time:
            raise SimulationError(f"fill did not settle within fill.max_time = {study.fill_max_time} s "
                               f"(mean KE per grain {ke:.3g} J > {study.settle_kinetic_energy:.3g} J)")
        ckpt.maybe_save(engine.state, {"kind": "fill", "seed": seed,
                                       "regime_max_overlap": guard.max_overlap})
    bed_top = float(np.quantile(engine.by_id("pos")[:, 2], 0.98))
    ds = fill_dataset(engine, _attrs(
        study, seed=seed, settle_time=engine.time, mean_kinetic_energy=ke,
        settle_kinetic_energy=study.settle_kinetic_energy, bed_height=bed_top,
        max_overlap=engine.max_overlap(), **guard.attrs()))
    write_netcdf(ds, out)
    ckpt.done()
    progress.update(engine.time, "settled", force=True)
    return ds


def _with_threads(study: Study, threads: int | None) -> Study:
    if threads is None:
        return study
    if threads < 1:
        raise ConfigError(f"--threads {threads}: allowed: >= 1")
    return dataclasses.replace(study, threads=threads)


def fill_command(config: str, out: str, seed: int | None = None,
                 checkpoint_every: float | None = None, threads: int | None = None,
                 record_unstable: bool = False) -> None:
    """`silostudy fill`. With `record_unstable`, a fill that goes bad writes the stand-in of
    silostudy.silo.unstable at `out` (the cause in its `unstable` attribute) and returns."""
    study = _with_threads(load_study(config), threads)
    seed = study.doc["fill"]["seeds"][0] if seed is None else seed
    try:
        fill(study, seed, out, checkpoint_every)
    except SimulationError as exc:
        if not record_unstable:
            raise
        write_marker(out, str(exc), seed=seed, physics_hash=study.physics_hash())
        print(f"[fill] went bad, recorded as unstable in {out}: {exc}", file=sys.stderr)


# ------------------------------------------------------------------------------------- discharge
def _load_fill(study: Study, path: Path) -> xr.Dataset:
    if not path.is_file():
        raise ConfigError(f"no such fill file: {path}")
    ds = xr.load_dataset(path)
    if study.contact_history == "keep" and not study.stand_in and "unstable" not in ds.attrs:
        require_history(ds, path, study.source)
    ds.attrs["_inputs"] = json.dumps([{"path": str(path), "sha256": sha256_file(path)}])
    if ds.attrs.get("physics_hash") != study.physics_hash():
        raise ConfigError(f"fill {path} was made with other physics (material, grains, silo, "
                          "time step or fill settings differ from this config); run `silostudy fill` "
                          "again")
    return ds


def discharge(study: Study, fill_path: str | Path, diameter: float, frequency: float,
              out_dir: str | Path, checkpoint_every: float | None = None,
              log=sys.stderr) -> xr.Dataset:
    """Open an orifice of `diameter` (m), turn the bottom at `frequency` (Hz); write discharge.nc.

    Runs for `discharge.duration` or until `discharge.stop_fraction` of the mass has left; with
    f = 0 a clog (no grain leaving for `discharge.clog_time`) ends the run as `clogged`.
    """
    if not diameter > 0:
        raise ConfigError(f"--diameter {diameter}: allowed: > 0 m")
    if diameter >= 2 * study.silo_radius:
        raise ConfigError(f"--diameter {diameter}: allowed: < 2 * silo.radius = "
                          f"{2 * study.silo_radius} m")
    if not frequency >= 0:
        raise ConfigError(f"--frequency {frequency}: allowed: >= 0 Hz")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    set_threads(study)
    filled = _load_fill(study, Path(fill_path))
    if study.stand_in:
        return _stand_in(study, filled, diameter, frequency, out)
    omega = 2.0 * math.pi * frequency
    # the bottom moves at omega r: the fastest impacts may be faster than free fall
    check_time_step(study.time_step, study.collision_time(omega), study.material.restitution,
                    speed=study.impact_speed(omega))
    snaps = study.snapshots
    want_snapshots = "interval" in snaps
    engine = discharge_engine(
        study, filled, silo_walls(study.silo_radius, diameter, omega, study.rim_sides),
        sink_z=-study.sink_depth,
        contact_output=want_snapshots and bool(snaps.get("contacts", False)))
    recorder = DischargeRecorder(engine.by_id("mass", 0.0), study.clog_time)
    tag = f"{study.discharge_hash()}-D{diameter!r}-f{frequency!r}-{filled.attrs.get('seed')}"
    ckpt = Checkpointer(out / "checkpoint.npz", checkpoint_every or study.checkpoint_interval, tag)
    writer = None
    snap_every = int(round(snaps["interval"] / study.time_step)) if want_snapshots else 0
    snap_start = int(round(snaps.get("start", 0.0) / study.time_step))
    status = FLOWING
    guard = _guard(study, f"discharge D={diameter * 1e3:.1f}mm f={frequency:g}Hz", log)
    saved = ckpt.load()
    if saved is not None:
        arrays, meta = saved
        engine.restore(arrays)
        recorder.restore(arrays)
        status = meta["status"]
        guard.max_overlap = float(meta.get("regime_max_overlap", 0.0))
        print(f"[discharge] resumed from {ckpt.path} at t = {engine.time:.4f} s", file=log)
    if want_snapshots:
        writer = _snapshot_writer(out, engine, study, diameter, frequency, resume=saved is not None)
        if saved is not None:
            writer.seek(int(saved[1]["snapshots"]))
    k_rec = max(1, int(round(study.record_interval / study.time_step)))
    total = int(round(study.duration / study.time_step))
    if saved is None:
        recorder.record(0.0, engine.ids, engine.pos[:, 2], engine.removed_ids)
    progress = Progress(f"discharge D={diameter * 1e3:.1f}mm f={frequency:g}Hz", study.duration,
                        stream=log)
    ceiling = kinetic_ceiling(study, omega)
    while status == FLOWING:
        step = engine.step_count
        nxt = min(total, (step // k_rec + 1) * k_rec)
        if writer is not None and snap_every:
            nxt = min(nxt, max(snap_start, (step // snap_every + 1) * snap_every))
        try:
            engine.run(nxt - step)
        except SimulationError as exc:   # (a list build met a NaN before the watchdog's check)
            _fail(out, study, recorder, diameter, frequency, filled, engine, writer, str(exc),
                  guard)
        progress.add_work((nxt - step) * engine.n)
        if engine.step_count % k_rec == 0 or engine.step_count == total:
            recorder.record(engine.time, engine.ids, engine.pos[:, 2], engine.removed_ids)
            problem = diagnose(engine, kinetic_ceiling=ceiling) or guard.observe(engine)
            if problem:
                _fail(out, study, recorder, diameter, frequency, filled, engine, writer, problem,
                      guard)
        if writer is not None and engine.step_count >= snap_start and \
                engine.step_count % snap_every == 0:
            _write_snapshot(writer, engine, snaps)
        if recorder.discharged_fraction >= study.stop_fraction - 1e-12:
            status = EMPTIED
        elif recorder.clogged and frequency == 0.0:
            status = CLOGGED
        elif engine.step_count >= total:
            status = FINISHED
        progress.update(engine.time, f"grains left {recorder.in_silo[-1]}  "
                                     f"M = {recorder.mass[-1]:.4f} kg")
        if status == FLOWING:
            ckpt.maybe_save(lambda: {**engine.state(), **recorder.state()},
                            {"kind": "discharge", "status": status,
                             "snapshots": writer.count if writer else 0,
                             "regime_max_overlap": guard.max_overlap},
                            before=writer.checkpoint if writer else None)
    guard.observe(engine)
    if writer is not None:
        writer.set_attrs(guard.attrs())
        writer.close()
    ds = _discharge_dataset(study, recorder, status, diameter, frequency, filled, engine, guard)
    ds.attrs["particle_steps"] = engine.particle_steps
    write_netcdf(ds, out / "discharge.nc")
    ckpt.done()
    progress.update(engine.time, f"status {status}", force=True)
    return ds


def _stand_in(study: Study, filled: xr.Dataset, diameter: float, frequency: float,
              out: Path) -> xr.Dataset:
    """discharge.nc from silostudy.synthetic instead of a simulation (discharge.stand_in)."""
    from ..reduce.fits import eq1
    from ..synthetic import synthetic_discharge
    p = study.stand_in
    q = float(eq1(diameter, p["C"], p["alpha1"], p["alpha2"])) * (
        1.0 + p.get("frequency_slope", 0.0) * frequency)
    seed = int(filled.attrs.get("seed", 0))
    ds = synthetic_discharge(
        max(q, 1e-12), study.duration, seed=seed,
        record_interval=study.record_interval, grain_mass=study.grain_mass,
        n_grains=int(p.get("grains", 10 ** 6)), correlation_time=p.get("correlation_time", 0.01),
        amplitude=p.get("amplitude", 0.3), fill_spread=p.get("fill_spread", 0.01),
        orifice_diameter=diameter, rotation_frequency=frequency, clog_time=study.clog_time,
        stop_fraction=study.stop_fraction)
    synthetic = ds.attrs["synthetic"]
    ds.attrs = _attrs(study, status=ds.attrs["status"], orifice_diameter=diameter,
                      rotation_frequency=frequency, seed=seed, total_mass=ds.attrs["total_mass"],
                      clogs=int(ds.sizes["clog"]), record_interval=study.record_interval,
                      duration=study.duration, discharge_hash=study.discharge_hash(),
                      steps=0, max_overlap=0.0, neighbour_rebuilds=0, particle_steps=0,
                      stand_in=synthetic, true_flow_rate=q,
                      inputs=filled.attrs.get("_inputs", "[]"))
    write_netcdf(ds, out / "discharge.nc")
    return ds


def kinetic_ceiling(study: Study, omega: float = 0.0) -> float:
    """Mean kinetic energy per grain (J) no sane run reaches (silostudy.regime.kinetic_ceiling at
    the protocol's a-priori impact speed)."""
    return energy_ceiling(study.grain_mass, study.impact_speed(omega))


def _guard(study: Study, label: str, log) -> RegimeGuard:
    return RegimeGuard(study.material, study.radius, study.time_step, label, log=log)


def _fail(out, study, recorder, diameter, frequency, filled, engine, writer, problem, guard):
    """Write what the run had (discharge.failed.nc, kept by Snakemake) and stop with the cause."""
    if writer is not None:
        writer.close(finish=False)
    ds = _discharge_dataset(study, recorder, "failed", diameter, frequency, filled, engine, guard)
    ds.attrs["failure"] = problem
    write_netcdf(ds, out / "discharge.failed.nc")
    raise SimulationError(problem)


def _discharge_dataset(study, recorder, status, diameter, frequency, filled, engine,
                       guard: RegimeGuard) -> xr.Dataset:
    n_clogs = len(recorder.clog_start)
    return xr.Dataset(
        {"discharged_mass": ("time", np.array(recorder.mass),
                             {"units": "kg", "long_name": "mass of grains whose centre has "
                                                         "crossed z = 0"}),
         "grains_in_silo": ("time", np.array(recorder.in_silo, dtype=np.int64),
                            {"units": "1"}),
         "clog_start": ("clog", np.array(recorder.clog_start, dtype=float), {"units": "s"}),
         "clog_end": ("clog", np.array(recorder.clog_end, dtype=float),
                      {"units": "s", "long_name": "time the clog broke (NaN: it held)"})},
        coords={"time": ("time", np.array(recorder.times), {"units": "s"})},
        attrs=_attrs(study, status=status, orifice_diameter=diameter,
                     rotation_frequency=frequency, seed=int(filled.attrs.get("seed", -1)),
                     inputs=filled.attrs.get("_inputs", "[]"),
                     total_mass=recorder.total_mass, clogs=n_clogs,
                     record_interval=study.record_interval, duration=study.duration,
                     discharge_hash=study.discharge_hash(), steps=engine.step_count,
                     contact_history=study.contact_history,
                     springs_carried=_springs_carried(filled, study),
                     springs_lost=engine.springs_lost,
                     max_overlap=engine.max_overlap(),
                     neighbour_rebuilds=engine.rebuilds, **guard.attrs()))


def _springs_carried(filled: xr.Dataset, study: Study) -> int:
    """How many of the fill's springs the discharge started with (0 with `reset`)."""
    if study.contact_history != "keep" or "pair_contact_grains" not in filled.variables:
        return 0
    return int(filled.sizes.get("pair_contact", 0) + filled.sizes.get("wall_contact", 0))


def _snapshot_writer(out: Path, engine: Engine, study: Study, diameter, frequency,
                     resume: bool) -> SnapshotWriter:
    fields = {"position": (3, "m", "grain centre"),
              "velocity": (3, "m s-1", "grain velocity"),
              "angular_velocity": (3, "rad s-1", "grain angular velocity")}
    return SnapshotWriter(out / "snapshots.nc", engine.n_total, fields,
                          _attrs(study, orifice_diameter=diameter, rotation_frequency=frequency,
                                 grain_radius=study.radius,
                                 **{f"region_{k}": study.snapshots[f"region_{k}"]
                                    for k in ("radius", "height")
                                    if f"region_{k}" in study.snapshots},
                                 contacts=int(engine.g["wall_force"].shape[0] > 0),
                                 snapshot_interval=study.snapshots["interval"],
                                 walls=engine.walls.to_docs()),
                          resume=resume)


def _write_snapshot(writer: SnapshotWriter, engine: Engine, snaps: dict) -> None:
    values = {"position": engine.by_id("pos"), "velocity": engine.by_id("vel"),
              "angular_velocity": engine.by_id("omega_full")}
    keep = np.ones(engine.n_total, dtype=bool)
    pos = values["position"]
    if "region_radius" in snaps:
        keep &= np.hypot(pos[:, 0], pos[:, 1]) <= snaps["region_radius"]
    if "region_height" in snaps:
        keep &= pos[:, 2] <= snaps["region_height"]
    keep &= np.isfinite(pos[:, 0])
    for k in values:
        values[k][~keep] = np.nan
    contacts = None
    if engine.g["wall_force"].shape[0] > 0:
        first, second, force, point = engine.contacts()
        sel = keep[first] | np.where(second >= 0, keep[np.maximum(second, 0)], False)
        contacts = (first[sel], second[sel], force[sel], point[sel])
    writer.append(engine.time, values, contacts)


def discharge_command(config: str, fill_path: str, diameter: float, frequency: float, out: str,
                      checkpoint_every: float | None = None, threads: int | None = None,
                      snapshots: str = "config", record_unstable: bool = False) -> None:
    """`silostudy discharge`. With `record_unstable`, a discharge that goes bad, or one from a
    fill recorded as unstable, writes the stand-ins of silostudy.silo.unstable in place of
    discharge.nc (and snapshots.nc if the config writes snapshots) and returns."""
    study = _with_threads(load_study(config), threads)
    if snapshots == "off":
        study = dataclasses.replace(study, snapshots={})
    problem = problem_of(fill_path) if record_unstable and Path(fill_path).is_file() else None
    if problem is None:
        try:
            discharge(study, fill_path, diameter, frequency, out, checkpoint_every)
            return
        except SimulationError as exc:
            if not record_unstable:
                raise
            problem = f"discharge: {exc}"
    else:
        problem = f"from its fill: {problem}"
    names = ["discharge.nc"] + (["snapshots.nc"] if "interval" in study.snapshots else [])
    for name in names:
        write_marker(Path(out) / name, problem, orifice_diameter=diameter,
                     rotation_frequency=frequency)
    print(f"[discharge] went bad, recorded as unstable in {out}: {problem}", file=sys.stderr)
