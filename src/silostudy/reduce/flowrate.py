"""Flow rate Q(D, f) from discharged-mass records, over flowing intervals only, with 95% CIs.

Method (batch means): for each run, the record M(t) is cut to its flowing part: after an initial
transient `skip` (s), before the discharged fraction reaches `max_fraction` (the end of the run,
when the bed is too shallow to flow steadily), and outside every clog (from the last grain before
it until the next grain after it, or the end). That part is split into consecutive windows of
`window` seconds that lie wholly in one flowing stretch; each window gives a rate
Q_w = Delta M / Delta t. Windows longer than the correlation time of the flow fluctuations are
nearly independent, so Q is the mean of the Q_w of all windows of all replicates (equal length,
so equal weights) and its 95% interval is the Student-t interval of that mean,
t(0.975, n - 1) s / sqrt(n). With fewer than 3 windows the interval is NaN (reported, not
hidden); with none, Q is NaN.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr
from scipy import stats


@dataclass(frozen=True)
class FlowRateSettings:
    window: float = 0.1        # s
    skip: float = 0.1          # s
    max_fraction: float = 0.8  # of the total mass


def flowing_windows(run: xr.Dataset, settings: FlowRateSettings) -> np.ndarray:
    """Rates (kg/s) of the whole flowing windows of one discharge record."""
    t = run.time.values
    m = run.discharged_mass.values
    total = float(run.attrs["total_mass"])
    ok = (t >= settings.skip) & (m <= settings.max_fraction * total)
    for start, end in zip(run.clog_start.values, run.clog_end.values):
        stop = t[-1] if np.isnan(end) else end
        ok &= ~((t > start) & (t < stop))
    rates = []
    i = 0
    n = len(t)
    while i < n:
        if not ok[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and ok[j + 1]:
            j += 1
        # stretch [i, j] flows; cut it into whole windows
        k = i
        while True:
            end = np.searchsorted(t, t[k] + settings.window - 1e-12, side="left")
            if end > j:
                break
            rates.append((m[end] - m[k]) / (t[end] - t[k]))
            k = end
        i = j + 1
    return np.asarray(rates, dtype=float)


def flow_rate(runs: list[xr.Dataset], settings: FlowRateSettings = FlowRateSettings()) -> dict:
    """Q (kg/s) with 95% CI from replicate runs of one (D, f)."""
    windows = np.concatenate([flowing_windows(r, settings) for r in runs]) if runs else np.array([])
    n = len(windows)
    q = float(windows.mean()) if n else np.nan
    if n >= 3:
        half = float(stats.t.ppf(0.975, n - 1) * windows.std(ddof=1) / np.sqrt(n))
    else:
        half = np.nan
    clogged = [r.attrs.get("status") == "clogged" for r in runs]
    return {"Q": q, "Q_ci95": half, "n_windows": n,
            "clogged_fraction": float(np.mean(clogged)) if runs else np.nan,
            "n_runs": len(runs)}


def flowrate_table(runs: list[xr.Dataset], settings: FlowRateSettings = FlowRateSettings()
                   ) -> xr.Dataset:
    """flowrate.nc: Q on the (D, f) grid from every run (grouped by their attributes)."""
    groups: dict[tuple[float, float], list[xr.Dataset]] = {}
    for r in runs:
        key = (float(r.attrs["orifice_diameter"]), float(r.attrs["rotation_frequency"]))
        groups.setdefault(key, []).append(r)
    diameters = sorted({k[0] for k in groups})
    freqs = sorted({k[1] for k in groups})
    shape = (len(diameters), len(freqs))
    out = {k: np.full(shape, np.nan) for k in ("Q", "Q_ci95", "n_windows", "clogged_fraction",
                                              "n_runs")}
    for (d, f), rs in groups.items():
        res = flow_rate(rs, settings)
        i, j = diameters.index(d), freqs.index(f)
        for k, v in res.items():
            out[k][i, j] = v
    grain_mass = float(runs[0].attrs["total_mass"]) / int(runs[0].attrs["n_grains"]) if runs else np.nan
    dims = ("D", "f")
    ds = xr.Dataset(
        {"Q": (dims, out["Q"], {"units": "kg s-1", "long_name": "mean flow rate over flowing windows"}),
         "Q_ci95": (dims, out["Q_ci95"], {"units": "kg s-1", "long_name": "half width of the 95% CI of Q"}),
         "Q_grains": (dims, out["Q"] / grain_mass, {"units": "s-1", "long_name": "flow rate in grains per second"}),
         "Q_grains_ci95": (dims, out["Q_ci95"] / grain_mass, {"units": "s-1"}),
         "n_windows": (dims, out["n_windows"], {"units": "1", "long_name": "flowing windows averaged"}),
         "clogged_fraction": (dims, out["clogged_fraction"], {"units": "1", "long_name": "fraction of runs that ended clogged"}),
         "n_runs": (dims, out["n_runs"], {"units": "1"})},
        coords={"D": ("D", np.array(diameters), {"units": "m", "long_name": "orifice diameter"}),
                "f": ("f", np.array(freqs), {"units": "Hz", "long_name": "bottom rotation frequency"})},
        attrs={"method": "batch means over flowing windows; see silostudy.reduce.flowrate",
               "window": settings.window, "skip": settings.skip,
               "max_fraction": settings.max_fraction, "grain_mass": grain_mass,
               "grain_diameter": float(runs[0].attrs["grain_diameter"]) if runs else np.nan})
    return ds
