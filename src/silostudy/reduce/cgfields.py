"""Coarse-grained tables of one discharge run: field maps, orifice profiles, kinetic pressure.

`coarse_grain_run(snapshots.nc, discharge.nc, settings)` reads the snapshots one frame at a time
and returns three datasets:

- cg_fields: phi, |V|, V_r, V_z, v_theta and p_k on the (r, z) grid at the requested times (the
  nearest snapshot to each);
- cg_mean: the same fields averaged over the flowing frames (time average of density and momentum,
  velocity = <P> / <rho>; kinetic stress averaged as a tensor, then traced), and the profiles at
  the orifice plane z = 0: <phi(r)>, <P_z(r)>, <V_z(r)>;
- kinetic_pressure: <p_k> over the cylinder r < D/2, 0 < z < D/2 above the orifice, per flowing
  frame and its mean with a 95% Student-t interval over frames, plus the mass-flux check: the flow
  rate through the plane z = 0 from the fields, -2 pi int <P_z>(r, 0) r dr (over the whole plane:
  the kernel spreads grains crossing near the rim beyond r = D/2), over the flow rate from M(t)
  over the same time span (the paper's own consistency argument).

Flowing frames: after `skip`, before `max_fraction` of the mass has left, outside clogs (the same
rule as the flow-rate reducer). p_k = -Tr(sigma_k) >= 0 (see silostudy.cg.axisymmetric).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import stats

from ..cg.axisymmetric import AxisymmetricCG, Grid, TimeAverage


@dataclass(frozen=True)
class CGSettings:
    width: float | None = None        # m; default: the grain radius
    cutoff_widths: float = 3.0        # cutoff in units of the width
    nr: int = 40                      # radial nodes on (0, r_max]
    nz: int = 81                      # heights from z_min to z_max (z = 0 is always one of them)
    r_max: float | None = None        # m; default: the silo radius (or the snapshot region)
    z_min: float | None = None        # m; default: -D/2 (below the orifice)
    z_max: float | None = None        # m; default: the bed height (or the snapshot region)
    times: tuple[float, ...] = ()     # s; snapshot times for the maps
    skip: float = 0.1                 # s
    max_fraction: float = 0.8


def _flowing(t: float, run: xr.Dataset, settings: CGSettings) -> bool:
    total = float(run.attrs["total_mass"])
    m = float(np.interp(t, run.time.values, run.discharged_mass.values))
    if t < settings.skip or m > settings.max_fraction * total:
        return False
    for start, end in zip(run.clog_start.values, run.clog_end.values):
        if t > start and (np.isnan(end) or t < end):
            return False
    return True


def _grid(snap: xr.Dataset, run: xr.Dataset, s: CGSettings, reach: float) -> Grid:
    """The (r, z) nodes: inside the silo, and `reach` (the kernel cutoff) inside a snapshot
    region, where grains outside the region are missing."""
    D = float(run.attrs["orifice_diameter"])
    rc = float(snap.attrs["silo_radius"])
    region_r = float(snap.attrs.get("region_radius", np.inf))
    region_z = float(snap.attrs.get("region_height", np.inf))
    r_max = s.r_max if s.r_max is not None else min(rc, region_r - reach)
    z_min = -0.5 * D if s.z_min is None else s.z_min
    z_max = s.z_max
    if z_max is None:
        bed = float(np.nanquantile(snap.position.isel(time=0).values[:, 2], 0.98))
        z_max = min(bed, region_z - reach)
    # heights on a uniform grid that has z = 0 as a node
    dz = (z_max - z_min) / (s.nz - 1)
    below = int(np.ceil(-z_min / dz - 1e-9))
    z = (np.arange(s.nz) - below) * dz
    return Grid(r=(np.arange(s.nr) + 0.5) * r_max / s.nr, z=z)


def _maps(cg_fields: dict, mean: bool = False) -> dict[str, np.ndarray]:
    V = cg_fields["velocity"]
    sk = cg_fields["kinetic_stress"]
    return {"volume_fraction": cg_fields["volume_fraction"], "speed": np.linalg.norm(V, axis=-1),
            "velocity_r": V[..., 0], "velocity_theta": V[..., 1], "velocity_z": V[..., 2],
            "momentum_z": cg_fields["momentum"][..., 2],
            "kinetic_pressure": -(sk[..., 0] + sk[..., 4] + sk[..., 8])}


UNITS = {"volume_fraction": "1", "speed": "m s-1", "velocity_r": "m s-1",
         "velocity_theta": "m s-1", "velocity_z": "m s-1", "momentum_z": "kg m-2 s-1",
         "kinetic_pressure": "Pa"}


def _ci95(values: np.ndarray) -> float:
    """Half width of the Student-t 95% interval of the mean (NaN below 3 values)."""
    n = len(values)
    if n < 3:
        return np.nan
    return float(stats.t.ppf(0.975, n - 1) * np.std(values, ddof=1) / np.sqrt(n))


def coarse_grain_run(snapshots: str, discharge: str, settings: CGSettings = CGSettings(),
                     progress=None):
    """(cg_fields, cg_mean, kinetic_pressure) datasets of one run (see the module docstring)."""
    snap = xr.open_dataset(snapshots)
    run = xr.load_dataset(discharge)
    D = float(run.attrs["orifice_diameter"])
    radius = float(snap.attrs["grain_radius"])
    density = float(snap.attrs["density"])
    mass = density * 4.0 / 3.0 * np.pi * radius ** 3
    width = settings.width or radius
    grid = _grid(snap, run, settings, settings.cutoff_widths * width)
    cg = AxisymmetricCG(grid, width, settings.cutoff_widths * width, density)
    times = snap.time.values
    wanted = sorted({int(np.argmin(np.abs(times - t))) for t in settings.times}) if len(times) else []
    average = TimeAverage(cg)
    maps: dict[int, dict] = {}
    in_cyl = (grid.r[:, None] < 0.5 * D) & (grid.z[None, :] > 0.0) & (grid.z[None, :] < 0.5 * D)
    weights = np.broadcast_to(grid.r[:, None], in_cyl.shape)[in_cyl]
    pk_frames, pk_times, flux_frames = [], [], []
    z0 = int(np.argmin(np.abs(grid.z)))
    # flux through the whole plane z = 0: the kernel spreads the grains that cross near the rim
    # beyond r = D/2, so the orifice disc alone would miss part of the flux
    inside = np.ones(grid.r.shape, dtype=bool)
    dr = grid.r[1] - grid.r[0]
    for k, t in enumerate(times):
        flowing = _flowing(float(t), run, settings)
        if not flowing and k not in wanted:
            continue
        frame = snap.isel(time=k)
        pos, vel = frame.position.values, frame.velocity.values
        if flowing:
            average.add(pos, vel, mass)
            pk = average.frames[-1]["kinetic_pressure"]
            pk_frames.append(float(np.average(pk[in_cyl], weights=weights)) if in_cyl.any() else np.nan)
            pk_times.append(float(t))
            fields = cg.fields()
            flux_frames.append(float(-2.0 * np.pi * np.sum(
                fields["momentum"][inside, z0, 2] * grid.r[inside]) * dr))
        else:
            fields = cg.compute(pos, vel, mass).fields()
        if k in wanted:
            maps[k] = {name: a.copy() for name, a in _maps(fields).items()}
        if progress:
            progress(k, len(times))
    coords = {"r": ("r", grid.r, {"units": "m"}), "z": ("z", grid.z, {"units": "m"})}
    attrs = {"orifice_diameter": D, "rotation_frequency": float(run.attrs["rotation_frequency"]),
             "silo_radius": float(snap.attrs["silo_radius"]), "grain_radius": radius,
             "width": width, "cutoff": settings.cutoff_widths * width, "kernel": "truncated Gaussian",
             "kinetic_pressure_convention": "p_k = -Tr(sigma_k) = sum m |v'|^2 phi >= 0 (Pa)",
             "velocity_components": "cylindrical (r, theta, z), azimuthal averages"}
    keys = sorted(maps)
    fields_ds = xr.Dataset(
        {name: (("time", "r", "z"), np.array([maps[k][name] for k in keys]).reshape(
            len(keys), *grid.shape), {"units": UNITS[name]}) for name in UNITS},
        coords={"time": ("time", times[keys] if keys else np.zeros(0), {"units": "s"}), **coords},
        attrs=attrs)
    mean = average.conclude()
    if mean:
        m = _maps(mean)
        mean_ds = xr.Dataset({name: (("r", "z"), a, {"units": UNITS[name]}) for name, a in m.items()},
                             coords=coords, attrs={**attrs, "frames": average.n})
        mean_ds["orifice_volume_fraction"] = ("r", m["volume_fraction"][:, z0], {"units": "1"})
        mean_ds["orifice_momentum_z"] = ("r", m["momentum_z"][:, z0], {"units": "kg m-2 s-1"})
        mean_ds["orifice_velocity_z"] = ("r", m["velocity_z"][:, z0], {"units": "m s-1"})
        q_cg = float(np.mean(flux_frames))
        t0, t1 = min(pk_times), max(pk_times)
        mt = run.discharged_mass
        q_mt = float((mt.interp(time=t1) - mt.interp(time=t0)) / (t1 - t0)) if t1 > t0 else np.nan
    else:
        mean_ds = xr.Dataset(coords=coords, attrs={**attrs, "frames": 0})
        q_cg = q_mt = np.nan
    n = len(pk_frames)
    pk = np.array(pk_frames)
    ci = _ci95(pk)
    flux = np.array(flux_frames)
    kp = xr.Dataset(
        {"kinetic_pressure_frames": ("frame", pk, {"units": "Pa"}),
         "frame_time": ("frame", np.array(pk_times), {"units": "s"}),
         "kinetic_pressure": ((), float(pk.mean()) if n else np.nan,
                              {"units": "Pa", "long_name": "<p_k> in r < D/2, 0 < z < D/2"}),
         "kinetic_pressure_ci95": ((), ci, {"units": "Pa"}),
         "flux_frames": ("frame", flux, {"units": "kg s-1"}),
         "flow_rate_from_fields": ((), q_cg, {"units": "kg s-1"}),
         "flow_rate_from_fields_ci95": ((), _ci95(flux), {"units": "kg s-1"}),
         "flow_rate_from_mass": ((), q_mt, {"units": "kg s-1"}),
         "flux_ratio": ((), q_cg / q_mt if q_mt else np.nan,
                        {"units": "1", "long_name": "orifice flux of <P_z> over dM/dt"})},
        attrs=attrs)
    snap.close()
    return fields_ds, mean_ds, kp


def kinetic_pressure_table(rows: list[xr.Dataset]) -> xr.Dataset:
    """kinetic_pressure.nc: <p_k>, its CI and the flux check on the (D, f) grid."""
    diameters = sorted({float(r.attrs["orifice_diameter"]) for r in rows})
    freqs = sorted({float(r.attrs["rotation_frequency"]) for r in rows})
    names = ("kinetic_pressure", "kinetic_pressure_ci95", "flux_ratio", "flow_rate_from_fields",
             "flow_rate_from_mass")
    out = {k: np.full((len(diameters), len(freqs)), np.nan) for k in names}
    groups: dict[tuple[int, int], list[xr.Dataset]] = {}
    for r in rows:
        key = (diameters.index(float(r.attrs["orifice_diameter"])),
               freqs.index(float(r.attrs["rotation_frequency"])))
        groups.setdefault(key, []).append(r)
    for (i, j), rs in groups.items():
        frames = np.concatenate([r.kinetic_pressure_frames.values for r in rs])
        n = len(frames)
        if n:
            out["kinetic_pressure"][i, j] = frames.mean()
        out["kinetic_pressure_ci95"][i, j] = _ci95(frames)
        for k in ("flux_ratio", "flow_rate_from_fields", "flow_rate_from_mass"):
            out[k][i, j] = np.nanmean([float(r[k]) for r in rs])
    units = {"kinetic_pressure": "Pa", "kinetic_pressure_ci95": "Pa", "flux_ratio": "1",
             "flow_rate_from_fields": "kg s-1", "flow_rate_from_mass": "kg s-1"}
    return xr.Dataset({k: (("D", "f"), v, {"units": units[k]}) for k, v in out.items()},
                      coords={"D": ("D", np.array(diameters), {"units": "m"}),
                              "f": ("f", np.array(freqs), {"units": "Hz"})},
                      attrs={"convention": "p_k = -Tr(sigma_k) >= 0, averaged over r < D/2, "
                                           "0 < z < D/2 and over flowing frames"})
