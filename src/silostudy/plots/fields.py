"""Figures 6-11 of the paper, from the coarse-graining tables (cg_fields, cg_orifice, kinetic_pressure).

r and z are in units of the silo radius Rc; one colour scale per figure, with a colour bar.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .style import diameter_colour, note, plt, save


def _label(ds: xr.Dataset) -> str:
    return f"f = {ds.attrs['rotation_frequency']:g} Hz"


def _map_grid(runs: list[xr.Dataset], variable: str, path, title: str, cbar: str, cmap: str,
              streamlines: bool = False, symmetric: bool = False):
    """Rows: runs (by f); columns: the map times. `runs` are cg_fields datasets."""
    runs = sorted(runs, key=lambda d: d.attrs["rotation_frequency"])
    ncol = max((d.sizes.get("time", 0) for d in runs), default=0)
    nrow = len(runs)
    if nrow == 0 or ncol == 0:
        fig, ax = plt.subplots(figsize=(5, 3))
        note(ax, "no snapshot run with map times: set sweep.snapshot_runs and coarse_graining.times")
        ax.set_axis_off()
        return save(fig, path)
    values = np.concatenate([d[variable].values.ravel() for d in runs])
    finite = values[np.isfinite(values)]
    vmax = float(np.quantile(np.abs(finite) if symmetric else finite, 0.995)) if finite.size else 1.0
    vmin = -vmax if symmetric else 0.0
    rc = float(runs[0].attrs["silo_radius"])
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.2 * ncol + 1.0, 2.6 * nrow), squeeze=False,
                             sharex=True, sharey=True)
    image = None
    for i, d in enumerate(runs):
        r = d.r.values / rc
        z = d.z.values / rc
        for j in range(ncol):
            ax = axes[i][j]
            if j >= d.sizes["time"]:
                ax.set_axis_off()
                continue
            field = d[variable].isel(time=j).values.T
            image = ax.pcolormesh(r, z, field, vmin=vmin, vmax=vmax, cmap=cmap, shading="nearest")
            if streamlines:
                vr = d.velocity_r.isel(time=j).values.T
                vz = d.velocity_z.isel(time=j).values.T
                rr = np.linspace(r[0], r[-1], len(r))
                zz = np.linspace(z[0], z[-1], len(z))
                ax.streamplot(rr, zz, vr, vz, color="w", linewidth=0.5, density=0.8, arrowsize=0.5)
            if i == 0:
                ax.set_title(f"t = {float(d.time[j]):.2f} s", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{_label(d)}\nz / Rc")
            if i == nrow - 1:
                ax.set_xlabel("r / Rc")
            ax.grid(False)
    fig.colorbar(image, ax=axes, shrink=0.85, label=cbar)
    D = runs[0].attrs["orifice_diameter"]
    fig.suptitle(f"{title}, D = {D * 1e3:g} mm")
    return save(fig, path)


def fig6_volume_fraction(runs, path):
    return _map_grid(runs, "volume_fraction", path, "Fig. 6: packing fraction phi(r, z, t)",
                     "volume fraction phi", "viridis")


def fig7_velocity(runs, path):
    return _map_grid(runs, "speed", path, "Fig. 7: speed |V|(r, z, t) and streamlines",
                     "|V| (m/s)", "magma", streamlines=True)


def fig8_azimuthal_velocity(runs, path):
    return _map_grid(runs, "velocity_theta", path, "Fig. 8: azimuthal velocity v_theta(r, z, t)",
                     "v_theta (m/s)", "RdBu_r", symmetric=True)


def fig9_orifice_profiles(means: list[xr.Dataset], path):
    """<phi(r)>, <P_z(r)>, <V_z(r)> at z = 0 for each f (means: cg_orifice datasets of one D)."""
    fig, axes = plt.subplots(1, 3, figsize=(11, 3.4))
    means = sorted([m for m in means if "orifice_volume_fraction" in m],
                   key=lambda d: d.attrs["rotation_frequency"])
    for m in means:
        D = m.attrs["orifice_diameter"]
        inside = m.r.values <= 0.5 * D
        x = m.r.values[inside] / (0.5 * D)
        axes[0].plot(x, m.orifice_volume_fraction.values[inside], "o-", ms=3, label=_label(m))
        axes[1].plot(x, -m.orifice_momentum_z.values[inside], "o-", ms=3, label=_label(m))
        axes[2].plot(x, -m.orifice_velocity_z.values[inside], "o-", ms=3, label=_label(m))
    for ax, lab in zip(axes, ["<phi(r)>", "-<P_z(r)> (kg m^-2 s^-1)", "-<V_z(r)> (m/s)"]):
        ax.set_xlabel("r / R  (R = D/2)")
        ax.set_ylabel(lab)
    if means:
        axes[0].legend()
        fig.suptitle(f"Fig. 9: profiles at the orifice (z = 0), D = "
                     f"{means[0].attrs['orifice_diameter'] * 1e3:g} mm, time-averaged while flowing")
    else:
        note(axes[1], "no coarse-grained run")
    return save(fig, path)


def fig10_kinetic_pressure_maps(means_by_d: dict[float, list[xr.Dataset]], path):
    """<p_k(r, z)> (time-averaged while flowing), rows: orifices, columns: f."""
    rows = sorted(means_by_d)
    ncol = max((len(v) for v in means_by_d.values()), default=0)
    if not rows or ncol == 0:
        fig, ax = plt.subplots(figsize=(5, 3))
        note(ax, "no coarse-grained run")
        ax.set_axis_off()
        return save(fig, path)
    values = np.concatenate([m.kinetic_pressure.values.ravel() for v in means_by_d.values()
                             for m in v if "kinetic_pressure" in m])
    vmax = float(np.nanquantile(values, 0.995)) if values.size else 1.0
    fig, axes = plt.subplots(len(rows), ncol, figsize=(2.3 * ncol + 1, 2.6 * len(rows)),
                             squeeze=False)
    image = None
    for i, D in enumerate(rows):
        ms = sorted(means_by_d[D], key=lambda d: d.attrs["rotation_frequency"])
        for j in range(ncol):
            ax = axes[i][j]
            if j >= len(ms):
                ax.set_axis_off()
                continue
            m = ms[j]
            if "kinetic_pressure" not in m:
                # no frame to average (frames = 0): the run did not flow while it was filmed
                ax.set_title(f"D = {D * 1e3:g} mm, {_label(m)}", fontsize=8)
                note(ax, "no snapshot while\nflowing: the run\nclogged (Fig. 4)"
                     if m.attrs.get("frames") == 0 else "no kinetic\npressure in this run")
                ax.set_xticks([])
                ax.set_yticks([])
                continue
            rc = float(m.attrs["silo_radius"])
            image = ax.pcolormesh(m.r / rc, m.z / rc, m.kinetic_pressure.values.T, vmin=0,
                                  vmax=vmax, cmap="inferno", shading="nearest")
            R = 0.5 * D / rc
            ax.plot([0, R, R], [R, R, 0], "w--", lw=0.8)   # the averaging cylinder
            ax.set_title(f"D = {D * 1e3:g} mm, {_label(m)}", fontsize=8)
            ax.set_xlabel("r / Rc")
            if j == 0:
                ax.set_ylabel("z / Rc")
            ax.grid(False)
    if image is not None:
        fig.colorbar(image, ax=axes, shrink=0.85, label="<p_k> (Pa)")
    fig.suptitle("Fig. 10: kinetic pressure <p_k(r, z)>, time-averaged while flowing")
    return save(fig, path)


def fig11_kinetic_pressure_vs_f(table: xr.Dataset, path, small=None, large=None):
    """<p_k>(f) with 95% CI: (a) small orifices, absolute; (b) large ones, over the f = 1 Hz value."""
    # one f axis for both (a frequency without a value in (a) stays on it, empty)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8), sharex=True)
    D = table.D.values
    small = D[: max(1, len(D) // 2)] if small is None else small
    large = D[len(D) // 2:] if large is None else large
    f_ref = float(table.f.values[np.argmin(np.abs(table.f.values - 1.0))])
    def colour(sel):        # (as Figs. 2 and 4: the same D, the same colour)
        return diameter_colour(int(np.argmin(np.abs(D - float(sel.D)))), len(D))

    def label(sel):         # a frequency without a value says so (clogged or not run: Fig. 10)
        missing = sel.f.values[np.isnan(sel.kinetic_pressure.values)]
        text = f"D = {float(sel.D) * 1e3:g} mm"
        if missing.size:
            text += f"\n(f = {', '.join(f'{x:g}' for x in missing)} Hz: no flowing run)"
        return text

    for d in small:
        sel = table.sel(D=d, method="nearest")
        a.errorbar(sel.f, sel.kinetic_pressure, yerr=sel.kinetic_pressure_ci95, fmt="o-", capsize=3,
                   color=colour(sel), label=label(sel))
    for d in large:
        sel = table.sel(D=d, method="nearest")
        ref = float(sel.kinetic_pressure.sel(f=f_ref))
        b.errorbar(sel.f, sel.kinetic_pressure / ref, yerr=sel.kinetic_pressure_ci95 / ref,
                   fmt="o-", capsize=3, color=colour(sel), label=label(sel))
    a.set_ylabel("<p_k> (Pa)")
    b.set_ylabel(f"<p_k> / <p_k>(f = {f_ref:g} Hz)")
    for ax, t in ((a, "a) small orifices"), (b, "b) large orifices, normalised")):
        ax.set_xlabel("rotation frequency f (Hz)")
        ax.set_title(t, fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 11: mean kinetic pressure in r < D/2, 0 < z < D/2 (95% CI)")
    return save(fig, path)
