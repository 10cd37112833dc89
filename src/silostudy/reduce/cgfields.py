"""Coarse-grained tables of one discharge run, and the (D, f, replicate) table of the study.

`RunFields(snapshots, discharge, settings).compute(progress)` reads the snapshots one frame at a
time (prepare / single frame / conclude, as MDAnalysis' AnalysisBase) and its results are three
datasets, as properties (a read before `compute()` names the missing call):

- `fields`: phi, |V|, V_r, V_z, v_theta and p_k on the (r, z) grid at the requested times (the
  nearest snapshot to each);
- `mean`: the same fields averaged over the flowing frames (time average of density and momentum,
  velocity = <P> / <rho>; kinetic stress averaged as a tensor, then traced), and the profiles at
  the orifice plane z = 0: <phi(r)>, <P_z(r)>, <V_z(r)>;
- `summary`: the run's scalars: <p_k> over the cylinder r < D/2, 0 < z < D/2 above the orifice
  per flowing frame and its mean with a within-run interval (blocking over frames); the orifice
  means of <phi>, <P_z> and <V_z> over r < D/2 at z = 0 (area-weighted; V_z = P_z / (rho_p phi)
  there, so that the relative changes add up: dln P_z = dln phi + dln V_z); the mass-flow index;
  and the mass-flux check, the flow rate through z = 0 from the fields, -2 pi int <P_z>(r, 0) r dr
  (over the whole plane: the kernel spreads grains crossing near the rim beyond r = D/2), over the
  flow rate from M(t) over the same time span (the paper's own consistency argument).

Flowing frames follow silostudy.reduce.intervals.flowing_at, the flow-rate reducer's rule.
p_k = -Tr(sigma_k) >= 0 (see silostudy.cg.axisymmetric).

Mass-flow index: in the band of heights MASS_FLOW_BAND (in units of Rc above the orifice plane),
the mean downward velocity of the grains near the wall (r / Rc in WALL_BAND) over that of the
grains on the axis (r / Rc in CORE_BAND), both density-weighted from the time-averaged maps:
close to 1 for mass flow (the whole bed moves down together), close to 0 for funnel flow (a
stagnant zone at the wall).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from ..cg.axisymmetric import AxisymmetricCG, Grid, TimeAverage
from ..regime import worst_regime
from .intervals import (NAN_ESTIMATE, WITHIN_RUN, Estimate, FlowingRule, blocking_interval,
                        ensemble, flowing_at)

#: heights (z / Rc) and radii (r / Rc) of the mass-flow index
MASS_FLOW_BAND = (0.5, 1.0)
WALL_BAND = (0.7, 0.9)
CORE_BAND = (0.0, 0.3)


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

    @property
    def rule(self) -> FlowingRule:
        return FlowingRule(skip=self.skip, max_fraction=self.max_fraction)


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


def _maps(cg_fields: dict) -> dict[str, np.ndarray]:
    V = cg_fields["velocity"]
    sk = cg_fields["kinetic_stress"]
    return {"volume_fraction": cg_fields["volume_fraction"], "speed": np.linalg.norm(V, axis=-1),
            "velocity_r": V[..., 0], "velocity_theta": V[..., 1], "velocity_z": V[..., 2],
            "momentum_z": cg_fields["momentum"][..., 2],
            "kinetic_pressure": -(sk[..., 0] + sk[..., 4] + sk[..., 8])}


UNITS = {"volume_fraction": "1", "speed": "m s-1", "velocity_r": "m s-1",
         "velocity_theta": "m s-1", "velocity_z": "m s-1", "momentum_z": "kg m-2 s-1",
         "kinetic_pressure": "Pa"}


def _band_mean(grid: Grid, values: np.ndarray, weights: np.ndarray, r_band, z_band) -> float:
    """sum(values r) / sum(weights r) over the rings of the band (r, z in m)."""
    sel = ((grid.r[:, None] >= r_band[0]) & (grid.r[:, None] <= r_band[1])
           & (grid.z[None, :] >= z_band[0]) & (grid.z[None, :] <= z_band[1]))
    r = np.broadcast_to(grid.r[:, None], sel.shape)
    den = float(np.sum(weights[sel] * r[sel]))
    return float(np.sum(values[sel] * r[sel]) / den) if den > 0 else np.nan


def mass_flow_index(grid: Grid, density: np.ndarray, momentum_z: np.ndarray, rc: float) -> float:
    """-<P_z> / <rho> near the wall over the same on the axis, in MASS_FLOW_BAND (see above)."""
    z = (MASS_FLOW_BAND[0] * rc, MASS_FLOW_BAND[1] * rc)
    wall = _band_mean(grid, -momentum_z, density, tuple(b * rc for b in WALL_BAND), z)
    core = _band_mean(grid, -momentum_z, density, tuple(b * rc for b in CORE_BAND), z)
    return wall / core if np.isfinite(core) and core > 0 else np.nan


class RunFields:
    """The coarse-grained tables of one snapshot run (see the module docstring)."""

    def __init__(self, snapshots: str, discharge: str, settings: CGSettings = CGSettings()) -> None:
        self.snapshots_path = snapshots
        self.discharge_path = discharge
        self.settings = settings
        self._results: dict[str, xr.Dataset] = {}

    # prepare / single frame / conclude ---------------------------------------------------------
    def _prepare(self) -> None:
        s = self.settings
        self.snap = xr.open_dataset(self.snapshots_path)
        self.run = xr.load_dataset(self.discharge_path)
        self.D = float(self.run.attrs["orifice_diameter"])
        self.radius = float(self.snap.attrs["grain_radius"])
        self.density = float(self.snap.attrs["density"])
        self.mass = self.density * 4.0 / 3.0 * np.pi * self.radius ** 3
        self.width = s.width or self.radius
        self.grid = _grid(self.snap, self.run, s, s.cutoff_widths * self.width)
        self.cg = AxisymmetricCG(self.grid, self.width, s.cutoff_widths * self.width, self.density)
        times = self.snap.time.values
        self.times = times
        self.flowing = flowing_at(self.run, times, s.rule) if len(times) else np.zeros(0, bool)
        self.wanted = sorted({int(np.argmin(np.abs(times - t))) for t in s.times}) \
            if len(times) else []
        self.average = TimeAverage(self.cg)
        self.maps: dict[int, dict] = {}
        g = self.grid
        self.in_cylinder = ((g.r[:, None] < 0.5 * self.D) & (g.z[None, :] > 0.0)
                            & (g.z[None, :] < 0.5 * self.D))
        self.cyl_weights = np.broadcast_to(g.r[:, None], self.in_cylinder.shape)[self.in_cylinder]
        self.z0 = int(np.argmin(np.abs(g.z)))
        self.pk_frames: list[float] = []
        self.pk_times: list[float] = []
        self.flux_frames: list[float] = []

    def _single_frame(self, k: int) -> None:
        flowing = bool(self.flowing[k])
        if not flowing and k not in self.wanted:
            return
        frame = self.snap.isel(time=k)
        pos, vel = frame.position.values, frame.velocity.values
        if flowing:
            self.average.add(pos, vel, self.mass)
            pk = self.average.frames[-1]["kinetic_pressure"]
            self.pk_frames.append(float(np.average(pk[self.in_cylinder], weights=self.cyl_weights))
                                  if self.in_cylinder.any() else np.nan)
            self.pk_times.append(float(self.times[k]))
            fields = self.cg.fields()
            dr = self.grid.r[1] - self.grid.r[0]
            self.flux_frames.append(float(-2.0 * np.pi * np.sum(
                fields["momentum"][:, self.z0, 2] * self.grid.r) * dr))
        else:
            fields = self.cg.compute(pos, vel, self.mass).fields()
        if k in self.wanted:
            self.maps[k] = {name: a.copy() for name, a in _maps(fields).items()}

    def _conclude(self) -> None:
        g, run, snap = self.grid, self.run, self.snap
        coords = {"r": ("r", g.r, {"units": "m", "long_name": "distance from the silo axis"}),
                  "z": ("z", g.z, {"units": "m", "long_name": "height above the orifice plane"})}
        rc = float(snap.attrs["silo_radius"])
        attrs = {"orifice_diameter": self.D, "rotation_frequency": float(
            run.attrs["rotation_frequency"]), "seed": int(run.attrs.get("seed", -1)),
            "silo_radius": rc, "grain_radius": self.radius,
            "width": self.width, "cutoff": self.settings.cutoff_widths * self.width,
            "kernel": "truncated Gaussian",
            "kinetic_pressure_convention": "p_k = -Tr(sigma_k) = sum m |v'|^2 phi >= 0 (Pa)",
            "velocity_components": "cylindrical (r, theta, z), azimuthal averages",
            **{k: v for k, v in run.attrs.items() if k.startswith("regime_")}}
        keys = sorted(self.maps)
        self._results["fields"] = xr.Dataset(
            {name: (("time", "r", "z"), np.array([self.maps[k][name] for k in keys]).reshape(
                len(keys), *g.shape), {"units": UNITS[name]}) for name in UNITS},
            coords={"time": ("time", self.times[keys] if keys else np.zeros(0), {"units": "s"}),
                    **coords}, attrs=attrs)
        mean = self.average.conclude()
        scalars = {"orifice_volume_fraction_mean": np.nan, "orifice_momentum_z_mean": np.nan,
                   "orifice_velocity_z_mean": np.nan, "mass_flow_index": np.nan}
        if mean:
            m = _maps(mean)
            mean_ds = xr.Dataset({name: (("r", "z"), a, {"units": UNITS[name]})
                                  for name, a in m.items()},
                                 coords=coords, attrs={**attrs, "frames": self.average.n})
            z0 = self.z0
            mean_ds["orifice_volume_fraction"] = ("r", m["volume_fraction"][:, z0], {"units": "1"})
            mean_ds["orifice_momentum_z"] = ("r", m["momentum_z"][:, z0], {"units": "kg m-2 s-1"})
            mean_ds["orifice_velocity_z"] = ("r", m["velocity_z"][:, z0], {"units": "m s-1"})
            inside = g.r < 0.5 * self.D
            if inside.any():
                w = g.r[inside]
                phi = float(np.average(m["volume_fraction"][inside, z0], weights=w))
                pz = float(np.average(m["momentum_z"][inside, z0], weights=w))
                scalars.update(orifice_volume_fraction_mean=phi, orifice_momentum_z_mean=pz,
                               orifice_velocity_z_mean=pz / (self.density * phi) if phi > 0
                               else np.nan)
            scalars["mass_flow_index"] = mass_flow_index(g, mean["density"],
                                                         mean["momentum"][..., 2], rc)
            q_cg = float(np.mean(self.flux_frames))
            t0, t1 = min(self.pk_times), max(self.pk_times)
            mt = run.discharged_mass
            q_mt = float((mt.interp(time=t1) - mt.interp(time=t0)) / (t1 - t0)) if t1 > t0 \
                else np.nan
        else:
            mean_ds = xr.Dataset(coords=coords, attrs={**attrs, "frames": 0})
            q_cg = q_mt = np.nan
        self._results["mean"] = mean_ds
        pk = blocking_interval(self.pk_frames)
        flux = blocking_interval(self.flux_frames)
        self._results["summary"] = xr.Dataset(
            {"kinetic_pressure_frames": ("frame", np.array(self.pk_frames), {"units": "Pa"}),
             "frame_time": ("frame", np.array(self.pk_times), {"units": "s"}),
             "kinetic_pressure": ((), pk.value, {"units": "Pa",
                                                 "long_name": "<p_k> in r < D/2, 0 < z < D/2"}),
             "kinetic_pressure_ci95": ((), pk.half_width, {
                 "units": "Pa", "long_name": "within-run 95% half-width (blocking over frames)"}),
             "flux_frames": ("frame", np.array(self.flux_frames), {"units": "kg s-1"}),
             "flow_rate_from_fields": ((), q_cg, {"units": "kg s-1"}),
             "flow_rate_from_fields_ci95": ((), flux.half_width, {"units": "kg s-1"}),
             "flow_rate_from_mass": ((), q_mt, {"units": "kg s-1"}),
             "flux_ratio": ((), q_cg / q_mt if q_mt else np.nan,
                            {"units": "1", "long_name": "orifice flux of <P_z> over dM/dt"}),
             "orifice_volume_fraction_mean": ((), scalars["orifice_volume_fraction_mean"], {
                 "units": "1", "long_name": "<phi> over r < D/2 at z = 0 (area-weighted)"}),
             "orifice_momentum_z_mean": ((), scalars["orifice_momentum_z_mean"], {
                 "units": "kg m-2 s-1", "long_name": "<P_z> over r < D/2 at z = 0"}),
             "orifice_velocity_z_mean": ((), scalars["orifice_velocity_z_mean"], {
                 "units": "m s-1", "long_name": "<P_z> / (rho_p <phi>) over r < D/2 at z = 0"}),
             "mass_flow_index": ((), scalars["mass_flow_index"], {
                 "units": "1", "long_name": "downward velocity near the wall over that on the "
                                            f"axis, z / Rc in {MASS_FLOW_BAND}"})},
            attrs=attrs)
        self.snap.close()

    def compute(self, progress=None) -> "RunFields":
        """Coarse-grain every frame that is flowing or wanted for a map; returns self.
        `progress(k, n)` is called after each frame."""
        self._prepare()
        n = len(self.times)
        for k in range(n):
            self._single_frame(k)
            if progress:
                progress(k, n)
        self._conclude()
        return self

    # results -----------------------------------------------------------------------------------
    def _result(self, name: str) -> xr.Dataset:
        if name not in self._results:
            raise RuntimeError(f"RunFields.{name} is read before compute(): call "
                               "RunFields(...).compute() first")
        return self._results[name]

    @property
    def fields(self) -> xr.Dataset:
        return self._result("fields")

    @property
    def mean(self) -> xr.Dataset:
        return self._result("mean")

    @property
    def summary(self) -> xr.Dataset:
        return self._result("summary")


#: the per-run scalars the study table collects (name, units)
RUN_SCALARS = {"kinetic_pressure": "Pa", "orifice_volume_fraction_mean": "1",
               "orifice_momentum_z_mean": "kg m-2 s-1", "orifice_velocity_z_mean": "m s-1",
               "mass_flow_index": "1", "flux_ratio": "1", "flow_rate_from_fields": "kg s-1",
               "flow_rate_from_mass": "kg s-1"}


def kinetic_pressure_table(rows: list[xr.Dataset]) -> xr.Dataset:
    """tables/kinetic_pressure.nc from the runs' summaries: every scalar per (D, f, replicate)
    (`X_run`), and per (D, f) its mean over replicates with the interval between fills (>= 2),
    else the one run's within-run interval (`X_ci95`, `X_method`), as flowrate.nc does for Q."""
    diameters = sorted({float(r.attrs["orifice_diameter"]) for r in rows})
    freqs = sorted({float(r.attrs["rotation_frequency"]) for r in rows})
    seeds = sorted({int(r.attrs.get("seed", -1)) for r in rows})
    shape3 = (len(diameters), len(freqs), len(seeds))
    values = {k: np.full(shape3, np.nan) for k in RUN_SCALARS}
    pk_within = np.full(shape3, np.nan)
    for r in rows:
        key = (diameters.index(float(r.attrs["orifice_diameter"])),
               freqs.index(float(r.attrs["rotation_frequency"])),
               seeds.index(int(r.attrs.get("seed", -1))))
        for k in RUN_SCALARS:
            values[k][key] = float(r[k])
        pk_within[key] = float(r["kinetic_pressure_ci95"])
    dims, dims3 = ("D", "f"), ("D", "f", "replicate")
    ds = xr.Dataset(coords={"D": ("D", np.array(diameters), {"units": "m",
                                                             "long_name": "orifice diameter"}),
                            "f": ("f", np.array(freqs), {"units": "Hz",
                                                         "long_name": "bottom rotation frequency"}),
                            "replicate": ("replicate", np.array(seeds),
                                          {"units": "1", "long_name": "fill seed"})})
    for k, unit in RUN_SCALARS.items():
        cell = np.full(shape3[:2], np.nan)
        ci = np.full(shape3[:2], np.nan)
        method = np.full(shape3[:2], "none", dtype=object)
        for i in range(shape3[0]):
            for j in range(shape3[1]):
                within = [Estimate(values[k][i, j, s], pk_within[i, j, s], 1, WITHIN_RUN)
                          if k == "kinetic_pressure" else NAN_ESTIMATE for s in range(shape3[2])]
                est = ensemble(values[k][i, j], within)
                cell[i, j], ci[i, j], method[i, j] = est.value, est.half_width, est.method
        ds[k] = (dims, cell, {"units": unit})
        ds[f"{k}_ci95"] = (dims, ci, {"units": unit, "long_name": "95% half-width"})
        ds[f"{k}_method"] = (dims, method.astype(str))
        ds[f"{k}_run"] = (dims3, values[k], {"units": unit, "long_name": "per replicate"})
    ds["kinetic_pressure_run_ci95"] = (dims3, pk_within, {"units": "Pa",
                                                          "long_name": "within-run half-width"})
    ds["n_replicates"] = (dims, np.isfinite(values["kinetic_pressure"]).sum(axis=2).astype(float),
                          {"units": "1"})
    ds.attrs["convention"] = ("p_k = -Tr(sigma_k) >= 0, averaged over r < D/2, 0 < z < D/2 and "
                              "over flowing frames")
    radii = {float(r.attrs["grain_radius"]) for r in rows if "grain_radius" in r.attrs}
    if len(radii) == 1:       # Fig. 11 sorts the orifices into small and large by D / d
        ds.attrs["grain_diameter"] = 2.0 * radii.pop()
    ds.attrs.update(worst_regime([r.attrs for r in rows]))
    return ds
