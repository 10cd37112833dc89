"""Flow rate Q(D, f): one value per replicate, then the ensemble mean with its 95% interval.

A replicate is one fill (its seed) and its discharge. Each run's own flow rate is the mass that
left over its flowing part divided by the flowing time (silostudy.reduce.intervals.flowing_at:
after `skip`, before `max_fraction` of the mass has left, outside every clog), i.e. the mean of
the record-interval rates dM/dt there. A run that flowed less than `min_flowing_time` has none.

The cell Q(D, f) is the mean over the replicates that have a rate. Its 95% interval comes from
the spread between those replicates whenever there are at least 2 (method `replicates`); with
a single one, from the within-run series by automated blocking (method `within-run blocking`,
which covers that fill's rate only, not the spread between fills). Every cell records its
method and how many replicates it holds; the per-replicate rates stay in the table (dims D, f,
replicate) so that contrasts and fits can pair runs by fill.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..regime import worst_regime
from .intervals import (NAN_ESTIMATE, NONE, REPLICATES, WITHIN_RUN, Estimate, FlowingRule,
                        blocking_interval, clopper_pearson, ensemble, flowing_increments)


def run_flow_rate(run: xr.Dataset, rule: FlowingRule) -> tuple[Estimate, float]:
    """(Q of this run with its within-run interval (kg/s), flowing time (s))."""
    dm, dt = flowing_increments(run, rule)
    flowing = float(dt.sum())
    if flowing < rule.min_flowing_time or flowing == 0.0:
        return NAN_ESTIMATE, flowing
    return blocking_interval(dm / dt), flowing


def clogged_for_good(run: xr.Dataset) -> bool:
    """The run's last clog held until the run ended."""
    end = run.clog_end.values
    return bool(len(end) and np.isnan(end[-1]))


def _grid(runs: list[xr.Dataset]):
    diameters = sorted({float(r.attrs["orifice_diameter"]) for r in runs})
    freqs = sorted({float(r.attrs["rotation_frequency"]) for r in runs})
    seeds = sorted({int(r.attrs.get("seed", -1)) for r in runs})
    return diameters, freqs, seeds


def flowrate_table(runs: list[xr.Dataset], rule: FlowingRule = FlowingRule()) -> xr.Dataset:
    """flowrate.nc from every discharge record of a study (grouped by D, f and fill seed)."""
    if not runs:
        raise ValueError("flowrate_table: no discharge records")
    diameters, freqs, seeds = _grid(runs)
    shape3 = (len(diameters), len(freqs), len(seeds))
    q_run = np.full(shape3, np.nan)
    q_run_ci = np.full(shape3, np.nan)
    flowing = np.full(shape3, np.nan)
    clogged = np.full(shape3, np.nan)
    within: dict[tuple[int, int, int], Estimate] = {}
    for r in runs:
        key = (diameters.index(float(r.attrs["orifice_diameter"])),
               freqs.index(float(r.attrs["rotation_frequency"])),
               seeds.index(int(r.attrs.get("seed", -1))))
        if key in within:
            raise ValueError(f"two discharge records for D = {diameters[key[0]]} m, "
                             f"f = {freqs[key[1]]} Hz, seed {seeds[key[2]]}")
        est, t_flow = run_flow_rate(r, rule)
        within[key] = est
        q_run[key], q_run_ci[key], flowing[key] = est.value, est.half_width, t_flow
        clogged[key] = float(clogged_for_good(r))
    shape = shape3[:2]
    q = np.full(shape, np.nan)
    q_ci = np.full(shape, np.nan)
    method = np.full(shape, NONE, dtype=object)
    n_rep = np.zeros(shape)
    n_runs = np.zeros(shape)
    frac, frac_lo, frac_hi = (np.full(shape, np.nan) for _ in range(3))
    for i in range(shape[0]):
        for j in range(shape[1]):
            present = np.isfinite(clogged[i, j])
            n_runs[i, j] = present.sum()
            if not present.any():
                continue
            est = ensemble(q_run[i, j], [within.get((i, j, k), NAN_ESTIMATE)
                                         for k in range(len(seeds))])
            q[i, j], q_ci[i, j], method[i, j] = est.value, est.half_width, est.method
            n_rep[i, j] = np.isfinite(q_run[i, j]).sum()
            k = int(np.nansum(clogged[i, j]))
            frac[i, j] = k / n_runs[i, j]
            frac_lo[i, j], frac_hi[i, j] = clopper_pearson(k, int(n_runs[i, j]))
    first = runs[0]
    grain_mass = float(first.attrs["total_mass"]) / int(first.attrs["n_grains"])
    dims, dims3 = ("D", "f"), ("D", "f", "replicate")
    kg_s = {"units": "kg s-1"}
    ds = xr.Dataset(
        {"Q": (dims, q, {**kg_s, "long_name": "flow rate: mean over replicates of each run's "
                                              "rate over its flowing part"}),
         "Q_ci95": (dims, q_ci, {**kg_s, "long_name": "half-width of the 95% interval of Q"}),
         "Q_method": (dims, method.astype(str),
                      {"long_name": f"interval method: '{REPLICATES}' (spread between fills), "
                                    f"'{WITHIN_RUN}' (one run; covers that fill only), "
                                    f"'{NONE}'"}),
         "Q_grains": (dims, q / grain_mass, {"units": "s-1", "long_name": "Q in grains per second"}),
         "Q_grains_ci95": (dims, q_ci / grain_mass, {"units": "s-1"}),
         "n_replicates": (dims, n_rep, {"units": "1", "long_name": "replicates with a flow rate"}),
         "n_runs": (dims, n_runs, {"units": "1", "long_name": "replicates run"}),
         "clogged_fraction": (dims, frac, {"units": "1", "long_name": "fraction of runs clogged "
                                                                     "for good at their end"}),
         "clogged_fraction_low": (dims, frac_lo, {"units": "1", "long_name": "Clopper-Pearson 95%"}),
         "clogged_fraction_high": (dims, frac_hi, {"units": "1", "long_name": "Clopper-Pearson 95%"}),
         "Q_run": (dims3, q_run, {**kg_s, "long_name": "flow rate of each run (one fill each)"}),
         "Q_run_ci95": (dims3, q_run_ci, {**kg_s, "long_name": "within-run 95% half-width "
                                                               "(automated blocking)"}),
         "flowing_time": (dims3, flowing, {"units": "s", "long_name": "flowing time of the run"}),
         "clogged_run": (dims3, clogged, {"units": "1", "long_name": "1: clogged for good, "
                                                                     "0: not, NaN: not run"})},
        coords={"D": ("D", np.array(diameters), {"units": "m", "long_name": "orifice diameter"}),
                "f": ("f", np.array(freqs), {"units": "Hz",
                                             "long_name": "bottom rotation frequency"}),
                "replicate": ("replicate", np.array(seeds),
                              {"units": "1", "long_name": "fill seed of the replicate"})},
        attrs={"method": "per-run rate over the flowing part; replicate mean with a t interval "
                         "between fills (>= 2), else within-run automated blocking; see "
                         "silostudy.reduce.flowrate",
               "skip": rule.skip, "max_fraction": rule.max_fraction,
               "min_flowing_time": rule.min_flowing_time, "grain_mass": grain_mass,
               "grain_diameter": float(first.attrs["grain_diameter"]),
               **worst_regime([r.attrs for r in runs])})
    return ds
