"""The speed-accuracy figure: error against the reference rung versus cost, one panel per lever."""
from __future__ import annotations

import numpy as np
import xarray as xr

from .style import plt, save

LABELS = {"youngs_modulus": "Young's modulus Y (Pa), dt scaled",
          "dt_fraction": "time step dt / t_collision", "size": "silo size Rc / d (N ~ (Rc/d)^3)",
          "cg_width": "coarse-graining width / grain radius"}


def error_vs_cost(table: xr.Dataset, path):
    levers = list(dict.fromkeys(table.lever.values.tolist()))
    ncol = 2 if len(levers) > 1 else 1
    nrow = -(-len(levers) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.0 * ncol, 4.2 * nrow), squeeze=False)
    markers = ["o", "s", "^", "v"]
    for ax, lever in zip(axes.ravel(), levers):
        sel = table.where(table.lever == lever, drop=True)
        # a width changes no simulation: plot its errors against the width itself
        cost = sel.wall_time if lever != "cg_width" else sel.value.broadcast_like(sel.wall_time)
        for k, case in enumerate(sel.case.values):
            c = sel.sel(case=case)
            x = cost.sel(case=case).values
            keep = ~c.reference.values
            for name, color in (("Q_error", "C0"), ("phi_profile_error", "C1"),
                                ("vz_profile_error", "C2"), ("kinetic_pressure_error", "C3")):
                y = np.abs(c[name].values)
                yerr = c.Q_error_ci95.values if name == "Q_error" else None
                ax.errorbar(x[keep], y[keep], yerr=None if yerr is None else yerr[keep],
                            fmt=markers[k % 4], color=color, capsize=2, ls="-" if k == 0 else "--",
                            label=f"{name.replace('_error', '')} ({case})")
            for xi, yi, v in zip(x[keep], np.abs(c.Q_error.values)[keep], c.value.values[keep]):
                ax.annotate(f"{v:g}", (xi, yi), fontsize=6, textcoords="offset points",
                            xytext=(3, 3))
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost: wall time of the discharge (s)" if lever != "cg_width"
                      else "width / grain radius (one simulation; fields only)")
        ax.set_ylabel("|relative error| vs the reference rung")
        ax.set_title(LABELS.get(lever, lever), fontsize=9)
    for ax in axes.ravel()[len(levers):]:
        ax.set_axis_off()
    axes[0][0].legend(fontsize=6, ncol=2)
    fig.suptitle("Speed-accuracy trade: error versus cost per lever (95% CI on Q)")
    return save(fig, path)
