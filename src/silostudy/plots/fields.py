"""Figures 6-11 of the paper, from the coarse-graining tables (cg_fields, cg_orifice, kinetic_pressure).

r and z are in units of the silo radius Rc; one colour scale per figure, with a colour bar.
A study runs several fills (replicates, attribute `seed`) of each (D, f): Figs. 6-10 draw one
row, curve or panel per f, the mean over its fills (`fill_mean`), and say how many were averaged.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..reduce.findings import PK_LARGE, PK_SMALL
from .style import diameter_colour, note, plt, save

#: map times (s) of different fills are matched when equal to this many decimals
TIME_DECIMALS = 6


def _label(ds: xr.Dataset) -> str:
    return f"f = {ds.attrs['rotation_frequency']:g} Hz"


def _by_frequency(runs: list[xr.Dataset]) -> list[list[xr.Dataset]]:
    """The runs grouped by rotation frequency (ascending), each group: the fills of one f."""
    groups: dict[float, list[xr.Dataset]] = {}
    for d in runs:
        groups.setdefault(round(float(d.attrs["rotation_frequency"]), 9), []).append(d)
    return [sorted(groups[f], key=lambda d: int(d.attrs.get("seed", -1))) for f in sorted(groups)]


def _fills(used: int, total: int | None = None) -> str:
    """'mean of 4 fills', '1 fill', 'mean of 2 of 4 fills', '1 of 4 fills'."""
    total = used if total is None else total
    if used == total:
        return "1 fill" if used == 1 else f"mean of {used} fills"
    return f"{'mean of ' if used > 1 else ''}{used} of {total} fills"


def _common_nodes(group: list[xr.Dataset], dim: str) -> np.ndarray:
    """The first fill's nodes along `dim` inside the range every fill covers."""
    lo = max(float(d[dim].min()) for d in group)
    hi = min(float(d[dim].max()) for d in group)
    x = group[0][dim].values
    tol = 1e-9 * max(abs(lo), abs(hi), 1.0)
    return x[(x >= lo - tol) & (x <= hi + tol)]


#: the volume fraction that weights each velocity's mean over fills (fill_mean)
VELOCITY_WEIGHT = {"velocity": "volume_fraction", "speed": "volume_fraction",
                   "orifice_velocity": "orifice_volume_fraction"}


def _velocity_weight(name: str) -> str | None:
    """The weight of a velocity variable in fill_mean (None: a plain mean)."""
    for prefix, weight in VELOCITY_WEIGHT.items():
        if name == prefix or name.startswith(prefix + "_"):
            return weight
    return None


def fill_mean(group: list[xr.Dataset], variables: list[str]) -> xr.Dataset:
    """The mean over the fills in `group` (datasets of one (D, f)) of `variables`.

    The fills' (r, z) grids differ where their beds differ in height (cg_fields' z_max): each
    fill is then interpolated (linearly) onto the first fill's nodes inside the range all cover.
    Map times are matched to TIME_DECIMALS; only the times every fill has are kept. A node that
    is NaN in some fills gets the mean of the others (xarray's skipna). A velocity (a
    coarse-grained P / rho, VELOCITY_WEIGHT) is averaged weighted by the fills' volume fraction,
    sum(phi V) / sum(phi), as the momentum and the density are averaged apart: a fill with no
    grains at a node (V = 0 there) does not pull the mean towards rest. The result's attrs: the
    first fill's (less `seed`), `fills` (how many), `seeds`, `dropped_times` (s, the times not
    in every fill) and `regridded` (1 where a fill was interpolated).
    """
    if not group:
        raise ValueError("fill_mean needs at least one dataset")
    keep = [v for v in variables if all(v in d for d in group)]
    weights = {v: w for v, w in ((v, _velocity_weight(v)) for v in keep)
               if w is not None and all(w in d for d in group)}
    parts = [d[keep + sorted(set(weights.values()) - set(keep))] for d in group]
    dims = [dim for dim in ("r", "z") if any(dim in p.dims for p in parts)]
    nodes = {dim: _common_nodes(parts, dim) for dim in dims}
    regridded = False
    moved = []
    for p in parts:
        same = all(p.sizes[dim] == len(nodes[dim])
                   and np.allclose(p[dim].values, nodes[dim], rtol=0,
                                   atol=1e-9 * max(float(np.abs(nodes[dim]).max()), 1.0))
                   for dim in dims)
        if same:
            p = p.assign_coords({dim: nodes[dim] for dim in dims})
        else:
            p = p.interp({dim: nodes[dim] for dim in dims})
            regridded = True
        moved.append(p)
    dropped: list[float] = []
    if any("time" in p.dims for p in moved):
        moved = [p.assign_coords(time=np.round(p.time.values.astype(float), TIME_DECIMALS))
                 for p in moved]
        every = set.intersection(*(set(p.time.values.tolist()) for p in moved))
        union = set.union(*(set(p.time.values.tolist()) for p in moved))
        dropped = sorted(union - every)
        moved = [p.sel(time=sorted(every)) for p in moved]
    stack = xr.concat(moved, dim="fill", coords="minimal", compat="override")
    mean = stack.mean("fill")
    for v, w in weights.items():
        phi = stack[w].where(stack[v].notnull()).fillna(0.0)
        total = phi.sum("fill")
        weighted = (stack[v].fillna(0.0) * phi).sum("fill") / total.where(total > 0)
        mean[v] = weighted.where(total > 0, mean[v])
    mean = mean[keep]
    mean.attrs = {k: v for k, v in group[0].attrs.items() if k != "seed"}
    mean.attrs.update(fills=len(group), seeds=[int(d.attrs.get("seed", -1)) for d in group],
                      dropped_times=dropped, regridded=int(regridded))
    return mean


def _map_grid(runs: list[xr.Dataset], variable: str, path, title: str, cbar: str, cmap: str,
              streamlines: bool = False, symmetric: bool = False):
    """Rows: f, each the mean over its fills (fill_mean); columns: the map times.
    `runs` are cg_fields datasets of one D (every fill of every f)."""
    wanted = [variable] + (["velocity_r", "velocity_z"] if streamlines else [])
    rows = [fill_mean(g, wanted)
            for g in _by_frequency([d for d in runs if d.sizes.get("time", 0)])]
    times = sorted(set().union(*(r.time.values.tolist() for r in rows))) if rows else []
    lost = [_label(r) for r in rows if not r.sizes["time"]]     # fills without a common time
    rows = [r for r in rows if r.sizes["time"]]
    nrow, ncol = len(rows), len(times)
    if nrow == 0 or ncol == 0:
        fig, ax = plt.subplots(figsize=(5, 3))
        note(ax, "no snapshot run with map times: set sweep.snapshot_runs and coarse_graining.times"
             if not runs or not any(d.sizes.get("time", 0) for d in runs)
             else "no map time common to the fills of any f")
        ax.set_axis_off()
        return save(fig, path)
    values = np.concatenate([d[variable].values.ravel() for d in rows])
    finite = values[np.isfinite(values)]
    vmax = float(np.quantile(np.abs(finite) if symmetric else finite, 0.995)) if finite.size else 1.0
    vmin = -vmax if symmetric else 0.0
    rc = float(rows[0].attrs["silo_radius"])
    fig, axes = plt.subplots(nrow, ncol, figsize=(2.2 * ncol + 1.4, 2.6 * nrow + 0.4),
                             squeeze=False, sharex=True, sharey=True)
    image = None
    for i, d in enumerate(rows):
        r = d.r.values / rc
        z = d.z.values / rc
        mine = d.time.values.tolist()
        for j, t in enumerate(times):
            ax = axes[i][j]
            if i == 0:
                ax.set_title(f"t = {t:.2f} s", fontsize=9)
            if j == 0:
                ax.set_ylabel(f"{_label(d)}\n{_fills(d.attrs['fills'])}\nz / Rc")
            if t not in mine:
                note(ax, "no map at this\ntime in every fill")
                ax.set_axis_off()
                continue
            k = mine.index(t)
            field = d[variable].isel(time=k).values.T
            image = ax.pcolormesh(r, z, field, vmin=vmin, vmax=vmax, cmap=cmap, shading="nearest")
            if streamlines:
                vr = d.velocity_r.isel(time=k).values.T
                vz = d.velocity_z.isel(time=k).values.T
                rr = np.linspace(r[0], r[-1], len(r))
                zz = np.linspace(z[0], z[-1], len(z))
                ax.streamplot(rr, zz, vr, vz, color="w", linewidth=0.5, density=0.8, arrowsize=0.5)
            if i == nrow - 1:
                ax.set_xlabel("r / Rc")
            ax.grid(False)
    if image is not None:
        fig.colorbar(image, ax=axes, shrink=0.85, label=cbar)
    D = rows[0].attrs["orifice_diameter"]
    lines = [f"{title}, D = {D * 1e3:g} mm",
             "each row: the mean over the fills of that f"
             + (" (velocities weighted by phi)" if _velocity_weight(variable) else "")]
    dropped = [f"{_label(d)}: t = {', '.join(f'{t:.2f}' for t in d.attrs['dropped_times'])} s"
               for d in rows if d.attrs["dropped_times"]]
    if dropped:
        lines.append("map times not in every fill left out (" + "; ".join(dropped) + ")")
    if lost:
        lines.append(f"no map time common to the fills of {', '.join(lost)}: not drawn")
    if any(d.attrs["regridded"] for d in rows):
        lines[1] += ", on one (r, z) grid"
    fig.suptitle("\n".join(lines), fontsize=10)
    return save(fig, path)


def fig6_volume_fraction(runs, path):
    return _map_grid(runs, "volume_fraction", path, "Fig. 6: packing fraction phi(r, z, t)",
                     "volume fraction phi", "viridis")


def fig7_velocity(runs, path):
    return _map_grid(runs, "speed", path,
                     "Fig. 7: speed |V|(r, z, t) and streamlines of (V_r, V_z)", "|V| (m/s)",
                     "magma", streamlines=True)


def fig8_azimuthal_velocity(runs, path):
    return _map_grid(runs, "velocity_theta", path, "Fig. 8: azimuthal velocity v_theta(r, z, t)",
                     "v_theta (m/s)", "RdBu_r", symmetric=True)


ORIFICE_PROFILES = ["orifice_volume_fraction", "orifice_momentum_z", "orifice_velocity_z"]


def _not_flowing(group: list[xr.Dataset], variables: list[str]) -> str:
    """Why the fills of a group without `variables` are not in its mean ('2 clogged': frames =
    0, no frame while flowing); '' when every fill is in it."""
    rest = [m for m in group if not all(v in m for v in variables)]
    if not rest:
        return ""
    clogged = all(m.attrs.get("frames") == 0 for m in rest)
    return f"{len(rest)} {'clogged' if clogged else 'without data'}"


def fig9_orifice_profiles(means: list[xr.Dataset], path):
    """<phi(r)>, <P_z(r)>, <V_z(r)> at z = 0 for each f, each the mean over the fills of that f
    that flowed while filmed (means: cg_orifice datasets of one D)."""
    fig, axes = plt.subplots(1, 3, figsize=(11.5, 3.6))
    drawn = []
    for k, group in enumerate(_by_frequency(means)):
        flowing = [m for m in group if all(v in m for v in ORIFICE_PROFILES)]
        colour = f"C{k}"
        if not flowing:        # no frame to average in any fill: keep the f in the legend
            axes[0].plot([], [], " ", label=f"{_label(group[0])}: no fill flowed while filmed")
            continue
        m = fill_mean(flowing, ORIFICE_PROFILES)
        D = m.attrs["orifice_diameter"]
        inside = m.r.values <= 0.5 * D
        x = m.r.values[inside] / (0.5 * D)
        why = _not_flowing(group, ORIFICE_PROFILES)
        label = f"{_label(m)}, {_fills(len(flowing), len(group))}" + (f" ({why})" if why else "")
        axes[0].plot(x, m.orifice_volume_fraction.values[inside], "o-", ms=3, color=colour,
                     label=label)
        axes[1].plot(x, -m.orifice_momentum_z.values[inside], "o-", ms=3, color=colour)
        axes[2].plot(x, -m.orifice_velocity_z.values[inside], "o-", ms=3, color=colour)
        drawn.append(m)
    for ax, lab in zip(axes, ["<phi(r)>", "-<P_z(r)> (kg m^-2 s^-1)", "-<V_z(r)> (m/s)"]):
        ax.set_xlabel("r / R  (R = D/2)")
        ax.set_ylabel(lab)
    if means:
        axes[0].legend()
    if drawn:
        fig.suptitle(f"Fig. 9: profiles at the orifice (z = 0), D = "
                     f"{drawn[0].attrs['orifice_diameter'] * 1e3:g} mm, time-averaged while "
                     "flowing\neach curve: the mean over the fills of that f", fontsize=10)
    else:
        note(axes[1], "no coarse-grained run that flowed while filmed" if means
             else "no coarse-grained run")
    return save(fig, path)


def fig10_kinetic_pressure_maps(means_by_d: dict[float, list[xr.Dataset]], path):
    """<p_k(r, z)> (time-averaged while flowing), rows: orifices, columns: f, each panel the
    mean over the fills of that (D, f) that flowed while filmed."""
    rows = sorted(means_by_d)
    groups = {D: _by_frequency(means_by_d[D]) for D in rows}
    ncol = max((len(g) for g in groups.values()), default=0)
    if not rows or ncol == 0:
        fig, ax = plt.subplots(figsize=(5, 3))
        note(ax, "no coarse-grained run")
        ax.set_axis_off()
        return save(fig, path)
    maps = {}
    for D in rows:
        for j, group in enumerate(groups[D]):
            flowing = [m for m in group if "kinetic_pressure" in m]
            if flowing:
                maps[D, j] = fill_mean(flowing, ["kinetic_pressure"])
    values = np.concatenate([m.kinetic_pressure.values.ravel() for m in maps.values()]
                            or [np.zeros(0)])
    finite = values[np.isfinite(values)]
    vmax = float(np.quantile(finite, 0.995)) if finite.size else 1.0
    fig, axes = plt.subplots(len(rows), ncol, figsize=(2.3 * ncol + 1, 2.8 * len(rows) + 0.3),
                             squeeze=False)
    image = None
    for i, D in enumerate(rows):
        for j in range(ncol):
            ax = axes[i][j]
            if j >= len(groups[D]):
                ax.set_axis_off()
                continue
            group = groups[D][j]
            head = f"D = {D * 1e3:g} mm, {_label(group[0])}"
            if (D, j) not in maps:
                # no frame to average (frames = 0): no fill flowed while it was filmed
                ax.set_title(f"{head}\n{_fills(len(group))}", fontsize=8)
                clogged = all(m.attrs.get("frames") == 0 for m in group)
                who = "the run" if len(group) == 1 else f"all {len(group)} fills"
                note(ax, f"no snapshot while\nflowing: {who}\nclogged (Fig. 4)" if clogged
                     else "no kinetic\npressure in this run")
                ax.set_xticks([])
                ax.set_yticks([])
                continue
            m = maps[D, j]
            used = m.attrs["fills"]
            why = _not_flowing(group, ["kinetic_pressure"])
            rc = float(m.attrs["silo_radius"])
            image = ax.pcolormesh(m.r / rc, m.z / rc, m.kinetic_pressure.values.T, vmin=0,
                                  vmax=vmax, cmap="inferno", shading="nearest")
            R = 0.5 * D / rc
            ax.plot([0, R, R], [R, R, 0], "w--", lw=0.8)   # the averaging cylinder
            ax.set_title(f"{head}\n{_fills(used, len(group))}" + (f" ({why})" if why else ""),
                         fontsize=8)
            ax.set_xlabel("r / Rc")
            if j == 0:
                ax.set_ylabel("z / Rc")
            ax.grid(False)
    if image is not None:
        fig.colorbar(image, ax=axes, shrink=0.85, label="<p_k> (Pa)")
    fig.suptitle("Fig. 10: kinetic pressure <p_k(r, z)>, time-averaged while flowing\n"
                 "each panel: the mean over the fills of that (D, f); dashed: r < D/2, z < D/2",
                 fontsize=10)
    return save(fig, path)


def _grain_diameter(table: xr.Dataset, grain_diameter: float | None) -> float | None:
    if grain_diameter is not None:
        return float(grain_diameter)
    if "grain_diameter" in table.attrs:
        return float(table.attrs["grain_diameter"])
    if "grain_radius" in table.attrs:
        return 2.0 * float(table.attrs["grain_radius"])
    return None


def _sizes(diameters, d: float | None) -> str:
    """'small orifices (D/d < 4): D = 14.5 mm (2.50 d)': the class (claim 7's, the paper's
    Fig. 11: small D/d < PK_SMALL, large D/d >= PK_LARGE) only when every D is in it."""
    ds = sorted(float(D) for D in diameters)
    if len(ds) <= 3:
        mm = "D = " + ", ".join(f"{D * 1e3:g}" for D in ds) + " mm"
    else:
        mm = f"D = {ds[0] * 1e3:g} to {ds[-1] * 1e3:g} mm"
    if not d:
        return mm
    x = [D / d for D in ds]
    mm += f" ({x[0]:.2f} d)" if len(x) == 1 else f" ({x[0]:.2f} to {x[-1]:.2f} d)"
    if all(v < PK_SMALL for v in x):
        return f"small orifices (D/d < {PK_SMALL:g}): {mm}"
    if all(v >= PK_LARGE for v in x):
        return f"large orifices (D/d >= {PK_LARGE:g}): {mm}"
    return mm


def fig11_kinetic_pressure_vs_f(table: xr.Dataset, path, small=None, large=None,
                                grain_diameter: float | None = None):
    """<p_k>(f) with 95% CI: (a) absolute, (b) over the f = 1 Hz value.

    As the paper, (a) holds the small orifices (D/d < PK_SMALL) and (b) the others, when the
    study has both (grain_diameter, else the table's grain_diameter or grain_radius attrs);
    otherwise the lower half of the diameters is in (a), the upper half in (b). `small` and
    `large` (m) choose them by hand. A panel's title names its sizes, and calls them small or
    large only when every one of them is (findings.PK_SMALL, PK_LARGE)."""
    # one f axis for both (a frequency without a value in (a) stays on it, empty)
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.0), sharex=True)
    D = table.D.values
    d = _grain_diameter(table, grain_diameter)
    if small is None and large is None:
        below = D[D / d < PK_SMALL] if d else D[:0]
        if d and 0 < len(below) < len(D):
            small, large = below, D[D / d >= PK_SMALL]
        else:
            small, large = D[: max(1, len(D) // 2)], D[len(D) // 2:]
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

    shown = {"a": [], "b": []}
    for d_ in small:
        sel = table.sel(D=d_, method="nearest")
        shown["a"].append(float(sel.D))
        a.errorbar(sel.f, sel.kinetic_pressure, yerr=sel.kinetic_pressure_ci95, fmt="o-", capsize=3,
                   color=colour(sel), label=label(sel))
    for d_ in large:
        sel = table.sel(D=d_, method="nearest")
        shown["b"].append(float(sel.D))
        ref = float(sel.kinetic_pressure.sel(f=f_ref))
        b.errorbar(sel.f, sel.kinetic_pressure / ref, yerr=sel.kinetic_pressure_ci95 / ref,
                   fmt="o-", capsize=3, color=colour(sel), label=label(sel))
    a.set_ylabel("<p_k> (Pa)")
    b.set_ylabel(f"<p_k> / <p_k>(f = {f_ref:g} Hz)")
    for ax, key, what in ((a, "a", "absolute"), (b, "b", f"over the f = {f_ref:g} Hz value")):
        ax.set_xlabel("rotation frequency f (Hz)")
        ax.set_title(f"{key}) {what}\n{_sizes(shown[key], d)}", fontsize=9)
        ax.legend(fontsize=8)
    fig.suptitle("Fig. 11: mean kinetic pressure in r < D/2, 0 < z < D/2 (95% CI)")
    return save(fig, path)
