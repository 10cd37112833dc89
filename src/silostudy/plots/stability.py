"""The stability map: where the integration holds, per restitution and dt / t_collision."""
from __future__ import annotations

import numpy as np
import xarray as xr

from .style import plt, save


def stability_figure(ds: xr.Dataset, path):
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8))
    x = ds.dt_over_tc.values
    for k, e in enumerate(ds.restitution.values):
        err = ds.restitution_error.sel(restitution=e).values
        stable = ds.stable.sel(restitution=e).values
        a.plot(x, np.where(stable, err, np.nan), "o-", color=f"C{k}", label=f"e = {e:g}")
        a.plot(x, np.where(~stable, np.minimum(err, 10), np.nan), "x", color=f"C{k}")
    a.axhline(0.01, color="0.5", lw=0.8, ls="--")
    a.set_xscale("log")
    a.set_yscale("log")
    a.set_xlabel("dt / t_collision (Hertz, 1 m/s)")
    a.set_ylabel("|restitution error| / e")
    a.set_title("head-on collision (x: unstable)", fontsize=9)
    a.legend(fontsize=7)
    e = ds.restitution.values
    b.plot(e, ds.limit.values, "o-", label="stable (energy and overlaps bounded)")
    b.plot(e, ds.accurate_limit.values, "s-", label="restitution within 1%")
    b.set_xlabel("restitution e")
    b.set_ylabel("largest dt / t_collision")
    b.set_yscale("log")
    b.set_title("measured limits", fontsize=9)
    b.legend(fontsize=7)
    fig.suptitle("Stability of the time integration (Hertz-Mindlin, velocity Verlet + leap-frog)")
    return save(fig, path)
