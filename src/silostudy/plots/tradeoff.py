"""The speed-accuracy figure: the paired error against the lever's reference rung versus cost,
one panel per lever, with 95% intervals."""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..tradeoff import finite_mean
from .style import plt, save

LABELS = {"youngs_modulus": "Young's modulus Y (Pa), dt / t_c kept",
          "dt_fraction": "time step dt / t_collision", "size": "silo size Rc / d (N ~ (Rc/d)^3)",
          "duration": "discharge duration (s): statistics only", "combined": "levers combined",
          "cg_width": "coarse-graining width / grain radius",
          "flow_skip": "start of Q's averaging window (s): statistics only"}
#: levers drawn against their rung values (all rungs cost the same: the base runs)
BY_VALUE = {"cg_width": "width / grain radius (fields of the base runs)",
            "flow_skip": "start of Q's averaging window, skip (s) (Q of the base runs)"}


#: the widest error axis (%) of a lever's panel
CLIP = 30.0


def _label(lever: str, table: xr.Dataset) -> str:
    text = LABELS.get(table.attrs.get(f"kind_{lever}", lever), lever)
    e = table.attrs.get(f"restitution_{lever}")
    y = table.attrs.get(f"youngs_modulus_{lever}")
    return (text + (f", e = {e}" if e is not None else "")
            + (f", Y = {float(y):.3g} Pa" if y is not None else ""))


def _steps_or_estimate(sel: xr.Dataset) -> np.ndarray:
    """Particle-steps per run of each rung; for a rung whose runs all went bad (no count), its
    measured core-seconds at the rate of the lever's other rungs (where to draw its mark)."""
    steps = finite_mean(sel.particle_steps.values, axis=1)
    secs = finite_mean(sel.core_seconds.values, axis=1)
    ok = np.isfinite(steps) & np.isfinite(secs) & (secs > 0)
    rate = float(np.median(steps[ok] / secs[ok])) if ok.any() else np.nan
    return np.where(np.isfinite(steps), steps, secs * rate)


def error_vs_cost(table: xr.Dataset, path):
    """Signed paired errors (%) with their 95% intervals against the particle-steps of a run (log;
    the machine's core-seconds wander with its load, the steps do not),
    the bands of the certified tolerances 1, 2, 5% shaded. The CG-width panel shows the field
    quantities against the width (one simulation)."""
    from matplotlib.ticker import ScalarFormatter
    levers = list(dict.fromkeys(table.lever.values.tolist()))
    ncol = 2 if len(levers) > 1 else 1
    nrow = -(-len(levers) // ncol)
    # the tight layout (not the style's constrained one) leaves the shared legend and the title
    # above the panels, where bbox_inches="tight" keeps them
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.0 * nrow), squeeze=False,
                             layout="tight")
    cases = list(table.case.values)
    shared = None
    for ax, lever in zip(axes.ravel(), levers):
        kind = table.attrs.get(f"kind_{lever}", lever)
        sel = table.isel(rung=np.nonzero((table.lever == lever).values)[0])
        keep = ~sel.reference.values
        for tol, shade in ((0.05, "0.93"), (0.02, "0.86"), (0.01, "0.78")):
            ax.axhspan(-100 * tol, 100 * tol, color=shade, zorder=0)
        if kind == "cg_width":
            series = [(q, c) for q in ("kinetic_pressure", "orifice_volume_fraction_mean",
                                       "orifice_velocity_z_mean") for c in cases[-1:]]
        elif kind == "flow_skip":
            series = [("Q", c) for c in cases]
        else:
            series = [("Q", c) for c in cases] + [("kinetic_pressure", cases[-1])]
        centres = []
        for k, (name, case) in enumerate(series):
            x = (sel.value.values if kind in BY_VALUE
                 else sel.particle_steps.sel(case=case).values)[keep]
            y = 100 * sel[f"{name}_error"].sel(case=case).values[keep]
            centres.extend(y[np.isfinite(y)])
            e = 100 * sel[f"{name}_error_ci95"].sel(case=case).values[keep]
            ax.errorbar(x * (1 + 0.03 * k), y, yerr=np.where(np.isfinite(e), e, 0.0),
                        fmt="os^v<>"[k % 6] + "-", capsize=2,
                        label=f"{name.replace('_mean', '')} {case}")
        if kind not in ("cg_width",):
            for c in sel.contrast.values:
                x = (sel.value.values if kind in BY_VALUE
                     else np.nansum(sel.particle_steps.values, axis=1))[keep]
                y = 100 * sel.contrast_error.sel(contrast=c).values[keep]
                e = 100 * sel.contrast_error_ci95.sel(contrast=c).values[keep]
                how = "" if kind in BY_VALUE else "; cost of both runs"
                ax.errorbar(x, y, yerr=np.where(np.isfinite(e), e, 0.0), fmt="D:", capsize=2,
                            color="k", label=f"contrast {c} (difference{how})")
                centres.extend(y[np.isfinite(y)])
            steps = sel.particle_steps.isel(case=0).values[keep]
            for xi, v in zip(steps if kind not in BY_VALUE else [], sel.value.values[keep]):
                ax.annotate(f"{v:g}", (xi, 0), fontsize=7, textcoords="offset points",
                            xytext=(2, -10))
        title = _label(lever, table)
        if "unstable_runs" in sel and kind != "cg_width":
            bad = sel.unstable_runs.values.sum(axis=1)
            cost = _steps_or_estimate(sel)
            for xi, v, nb, ref in zip(cost, sel.value.values, bad, sel.reference.values):
                if nb > 0 and np.isfinite(xi):
                    ax.plot(xi, 0.0, "x", color="tab:red", ms=10, mew=2, zorder=5)
                    ax.annotate(f"{v:g}: went bad in {int(nb)} runs", (xi, 0.0), fontsize=7,
                                color="tab:red", textcoords="offset points", xytext=(0, 8),
                                ha="center")
                if nb > 0 and ref:
                    title += f"\nreference went bad in {int(nb)} runs: not certified there"
        if kind != "cg_width":
            # the small orifice's intervals (+-50-150% with a few fills) would flatten the rest:
            # the axis spans the central values, longer bars run off it (said in the panel)
            lim = min(CLIP, max(10.0, 1.5 * max(np.abs(centres), default=0.0)))
            ax.set_ylim(-lim, lim)
            ax.text(0.99, 0.02, f"axis cut at +-{lim:.0f}%: longer bars run off", fontsize=6,
                    ha="right", va="bottom", transform=ax.transAxes, color="0.3")
        ax.set_xscale("log")
        if kind in BY_VALUE:
            ax.xaxis.set_major_formatter(ScalarFormatter())
            ax.xaxis.set_minor_formatter(ScalarFormatter())
        ax.tick_params(axis="x", which="minor", labelsize=6)
        ax.set_xlabel(BY_VALUE.get(kind, "cost: particle-steps per run (rung values annotated)"))
        ax.set_ylabel("error vs the reference rung (%)")
        ax.set_title(title, fontsize=9)
        if kind in BY_VALUE:             # its own series: its own legend
            ax.legend(fontsize=6, loc="best")
        elif shared is None:              # the same series in every other panel: one legend
            shared = ax.get_legend_handles_labels()
    for ax in axes.ravel()[len(levers):]:
        ax.set_axis_off()
    fig.suptitle("Speed-accuracy trade: paired errors (95% intervals) versus cost; grey bands: "
                 "within 5%, 2%, 1%; red x: a rung whose runs went bad (no error)", fontsize=10,
                 y=1.0 + 0.14 / nrow)            # above the shared legend
    if shared is not None:
        fig.legend(*shared, loc="lower center", bbox_to_anchor=(0.5, 0.99), ncol=3, fontsize=8,
                   frameon=False)
    return save(fig, path)
