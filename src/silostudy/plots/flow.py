"""Figures 2-5 of the paper, from the tables (discharge.nc records, flowrate.nc, fits.nc)."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..reduce.findings import CLOG_MAJORITY
from ..reduce.fits import eq1, per_f_fills_short
from .style import diameter_colour, note, plt, save


def _nearest(values, targets):
    values = np.asarray(values)
    return sorted({float(values[np.argmin(np.abs(values - t))]) for t in targets})


def fig2_discharged_mass(runs: list[xr.Dataset], path, max_curves: int = 12) -> list:
    """Fig. 2: M(t) for several D and f; the right panel zooms on the smaller orifices."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    runs = sorted(runs, key=lambda r: (r.attrs["orifice_diameter"], r.attrs["rotation_frequency"]))
    if len(runs) > max_curves:
        runs = [runs[i] for i in np.linspace(0, len(runs) - 1, max_curves).astype(int)]
    d = float(runs[0].attrs["grain_diameter"]) if runs else 1.0
    diameters = sorted({r.attrs["orifice_diameter"] for r in runs})
    small = diameters[: max(1, len(diameters) // 2)]
    styles = ["-", "--", ":", "-."]
    freqs = sorted({r.attrs["rotation_frequency"] for r in runs})
    for r in runs:
        D, f = r.attrs["orifice_diameter"], r.attrs["rotation_frequency"]
        c = diameter_colour(diameters.index(D), len(diameters))
        style = dict(color=c, ls=styles[freqs.index(f) % 4],
                     label=f"D = {D * 1e3:.1f} mm ({D / d:.1f} d), f = {f:g} Hz")
        axes[0].plot(r.time, r.discharged_mass, **style)
        if D in small:
            axes[1].plot(r.time, r.discharged_mass * 1e3, **style)
    axes[0].set_ylabel("discharged mass M (kg)")
    axes[1].set_ylabel("discharged mass M (g)")
    axes[1].set_title("the smaller orifices", fontsize=9)
    for ax in axes:
        ax.set_xlabel("time t (s)")
    axes[0].set_title(f"{len(runs)} runs", fontsize=9)
    fig.suptitle("Fig. 2: discharged mass versus time")
    axes[0].legend(fontsize=6, loc="upper left")
    return save(fig, path)


def fig3_flow_rate_vs_diameter(flow: xr.Dataset, fits: xr.Dataset, path,
                               frequencies=(0.1, 0.3, 1.0)) -> list:
    """Fig. 3: Q versus D for three frequencies with the Eq. (1) fits; inset Dmin(f)."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    d = float(flow.attrs["grain_diameter"])
    chosen = _nearest(flow.f.values, frequencies)
    Dgrid = np.linspace(flow.D.values.min() * 0.9, flow.D.values.max() * 1.05, 200)
    for k, f in enumerate(chosen):
        sel = flow.sel(f=f)
        c = f"C{k}"
        ax.errorbar(flow.D * 1e3, sel.Q * 1e3, yerr=sel.Q_ci95 * 1e3, fmt="o", color=c, capsize=3,
                    label=f"f = {f:g} Hz")
        fit = fits.sel(f=f)
        if str(fit.fit_status.values) == "ok":
            q = eq1(Dgrid, float(fit.C), float(fit.alpha1), float(fit.alpha2))
            pos = q >= 0  # Eq. (1) is negative below Dmin: no flow there
            ax.plot(Dgrid[pos] * 1e3, q[pos] * 1e3, color=c, lw=1, label=f"Eq. (1) fit, f = {f:g} Hz")
        else:
            ax.plot([], [], " ", label=f"f = {f:g} Hz: fit {fit.fit_status.values}")
    ax.set_xlabel("orifice diameter D (mm)")
    ax.set_ylabel("flow rate Q (g/s)")
    ax.set_title("Fig. 3: flow rate versus orifice diameter")
    ax.legend(loc="lower right")
    ins = ax.inset_axes([0.1, 0.55, 0.32, 0.32])
    ok = np.isfinite(fits.Dmin.values)
    if ok.any():
        dmin = fits.Dmin.values[ok] / d
        bounds = fits.Dmin_interval.values[ok] / d
        err = np.abs(np.stack([dmin - bounds[:, 0], bounds[:, 1] - dmin]))
        ins.errorbar(fits.f[ok], dmin, yerr=np.where(np.isfinite(err), err, 0.0), fmt="s", ms=3,
                     capsize=2, color="k")
        short = per_f_fills_short(fits)    # the per-f intervals need more fills than the line's
        if short:
            ins.text(0.98, 0.95, f"no bars below {short[0]} fills", transform=ins.transAxes,
                     ha="right", va="top", fontsize=6)
        if np.isfinite(float(fits.Dmin_at_f0)):
            ff = np.linspace(0, float(fits.f.max()), 20)
            ins.plot(ff, (float(fits.Dmin_at_f0) + float(fits.Dmin_slope) * ff) / d, "k-", lw=0.8)
            lo, hi = fits.Dmin_at_f0_interval.values / d
            ins.set_title(f"Dmin(0) = {float(fits.Dmin_at_f0_over_d):.2f} d [{lo:.2f}, {hi:.2f}]",
                          fontsize=7)
    else:
        note(ins, "no Eq. (1) fit")
    ins.set_xlabel("f (Hz)", fontsize=7)
    ins.set_ylabel("Dmin / d (95%)", fontsize=7)
    ins.tick_params(labelsize=6)
    return save(fig, path)


def _ratio(contrasts: xr.Dataset, D: float, f_ref: float = 1.0):
    """(1 + c(f), its 95% half-width, the interval methods) at D against f_ref."""
    sel = contrasts.sel(f_ref=f_ref, D=D)
    return (1.0 + sel.Q_contrast.values, sel.Q_contrast_ci95.values,
            sorted(set(sel.Q_contrast_method.values.tolist()) - {"none"}))


def _method_note(contrasts: xr.Dataset) -> str:
    n = int(np.nanmax(contrasts.Q_contrast_n_pairs.values)) if contrasts.sizes["D"] else 0
    methods = sorted(set(contrasts.Q_contrast_method.values.ravel().tolist()) - {"none"})
    return (f"95% intervals of the ratio, paired by fill (up to {n} fill{'s' * (n != 1)}; "
            f"{', '.join(methods) or 'no interval'})")


def fig4_normalised_flow_rate(flow: xr.Dataset, contrasts: xr.Dataset, path) -> list:
    """Fig. 4: Q / Q(f = 1 Hz) versus f for every D, with the paired 95% interval of the ratio."""
    fig, ax = plt.subplots(figsize=(6.5, 4.3))
    d = float(flow.attrs["grain_diameter"])
    nd = flow.sizes["D"]
    any_stuck = False
    for i, D in enumerate(flow.D.values):
        ratio, err, _ = _ratio(contrasts, D)
        colour = diameter_colour(i, nd)
        # a (D, f) that clogs for good in most fills has no steady Q (claim 1's rule): its
        # pre-clog rate is not drawn as a flow rate; it is marked at Q = 0 instead
        sel = flow.sel(D=D)
        stuck = sel.clogged_fraction.values > CLOG_MAJORITY
        ratio = np.where(stuck, np.nan, ratio)
        err = np.where(stuck, np.nan, err)
        ax.errorbar(flow.f, ratio, yerr=err, fmt="o-", capsize=3, color=colour,
                    label=f"D = {D * 1e3:.1f} mm ({D / d:.2f} d)")
        # several orifices clog at the same f: their marks are set apart a little in f
        shift = 0.025 * (float(flow.f.max()) - float(flow.f.min()) or 1.0) * (i - (nd - 1) / 2)
        ax.plot(sel.f.values[stuck] + shift, np.zeros(int(stuck.sum())), "x", color=colour,
                ms=9, mew=2)
        any_stuck |= bool(stuck.any())
    if any_stuck:
        ax.plot([], [], "x", color="0.3", ms=9, mew=2,
                label=f"clogged for good in > {CLOG_MAJORITY:.0%} of fills (set apart in f)")
    ax.set_xlabel("rotation frequency f (Hz)")
    ax.set_ylabel("Q / Q(f = 1 Hz)")
    ax.set_title("Fig. 4: normalised flow rate versus rotation frequency\n"
                 + _method_note(contrasts), fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return save(fig, path)


def fig5_large_orifices(contrasts: xr.Dataset, path, diameters=None) -> list:
    """Fig. 5: Fig. 4 zoomed, one panel per large orifice, to show the shallow minimum."""
    d = float(contrasts.attrs["grain_diameter"])
    if diameters is None:
        diameters = contrasts.D.values[-min(4, contrasts.sizes["D"]):]
    diameters = _nearest(contrasts.D.values, diameters)
    fig, axes = plt.subplots(1, len(diameters), figsize=(3.2 * len(diameters), 3.4), squeeze=False)
    for ax, D in zip(axes[0], diameters):
        ratio, err, _ = _ratio(contrasts, D)
        ax.errorbar(contrasts.f, ratio, yerr=err, fmt="o-", capsize=3)
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.axhline(0.95, color="C3", lw=0.8, ls=":", label="the paper's 5% dip")
        ax.set_title(f"D = {D * 1e3:.1f} mm ({D / d:.2f} d)")
        ax.set_xlabel("f (Hz)")
    axes[0][0].set_ylabel("Q / Q(f = 1 Hz)")
    axes[0][0].legend(fontsize=7, loc="lower right")
    fig.suptitle("Fig. 5: normalised flow rate for the large orifices; "
                 + _method_note(contrasts), fontsize=9)
    return save(fig, path)


def fig5_by_size(contrasts: dict[str, xr.Dataset], path, diameters: dict[str, list]) -> list:
    """Fig. 5 of several studies: one panel per orifice any of them ran (`diameters` per study,
    in m), each study's Q / Q(1 Hz) with its paired 95% interval (its label: the dict key)."""
    d = float(next(iter(contrasts.values())).attrs["grain_diameter"])
    every = sorted({round(float(D), 6) for ds in diameters.values() for D in ds})
    fig, axes = plt.subplots(1, len(every), figsize=(3.6 * len(every), 3.6), squeeze=False,
                             sharey=True)
    for k, (label, ds) in enumerate(contrasts.items()):
        mine = _nearest(ds.D.values, diameters[label])
        shift = 0.012 * (k - (len(contrasts) - 1) / 2)
        for D in mine:
            ax = axes[0][every.index(min(every, key=lambda x: abs(x - float(D))))]
            ratio, err, _ = _ratio(ds, D)
            n = int(np.nanmax(ds.sel(D=D).Q_contrast_n_pairs.values))
            ax.errorbar(ds.f.values + shift, ratio, yerr=err, fmt="os"[k % 2] + "-", capsize=3,
                        color=f"C{k}", label=f"{label} ({n} fills)")
    for ax, D in zip(axes[0], every):
        ax.axhline(1.0, color="0.6", lw=0.8)
        ax.axhline(0.95, color="C3", lw=0.8, ls=":", label="the paper's 5% dip")
        ax.set_title(f"D = {D * 1e3:.0f} mm ({D / d:.2f} d)", fontsize=10)
        ax.set_xlabel("rotation frequency f (Hz)")
        ax.legend(fontsize=7, loc="lower right")
    axes[0][0].set_ylabel("Q / Q(f = 1 Hz)")
    fig.suptitle("Fig. 5 at each silo size: normalised flow rate of the large orifices\n"
                 "95% intervals of the ratio, paired by fill (points set apart in f)",
                 fontsize=9)
    return save(fig, path)
