"""Paired contrasts c(f) = X(D, f) / X(D, f_ref) - 1, paired by fill.

Every frequency of replicate r starts from the same fill, so the ratio is taken per replicate and
then averaged over replicates, with the replicate t interval of those ratios: the fill's own effect
cancels. With a single replicate the contrast is the ratio of the two runs with the within-run
intervals propagated (method `within-run blocking`: it covers those two runs' rates only).

`contrasts(values, within, f_refs)` works for any per-replicate quantity on (D, f, replicate):
the flow rate (tables/contrasts.nc), <p_k> and the orifice profile means.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from ..regime import worst_regime
from .intervals import (NAN_ESTIMATE, NONE, Estimate, paired_contrast, ratio_within,
                        replicate_interval)

#: the paper's normalisation (1 Hz) and the dip's reference (f = 0)
DEFAULT_REFERENCES = (1.0, 0.0)


def contrast_of(num: np.ndarray, den: np.ndarray, num_within: np.ndarray | None = None,
                den_within: np.ndarray | None = None, kind: str = "ratio") -> Estimate:
    """One contrast from per-replicate values (and their within-run half-widths, optional).

    kind "ratio": num / den - 1; "difference": num - den (for quantities that may be near 0)."""
    pairs = np.isfinite(num) & np.isfinite(den) & ((den != 0) | (kind == "difference"))
    if kind == "difference":
        return replicate_interval(num[pairs] - den[pairs]) if pairs.sum() >= 2 else NAN_ESTIMATE
    if pairs.sum() >= 2:
        return paired_contrast(num, den)
    if pairs.sum() == 1 and num_within is not None and den_within is not None:
        k = int(np.nonzero(pairs)[0][0])
        return ratio_within(Estimate(float(num[k]), float(num_within[k]), 1, NONE),
                            Estimate(float(den[k]), float(den_within[k]), 1, NONE))
    return NAN_ESTIMATE


def contrasts(values: xr.DataArray, within: xr.DataArray | None = None,
              f_refs=DEFAULT_REFERENCES, name: str = "contrast", kind: str = "ratio",
              units: str = "1") -> xr.Dataset:
    """Dataset over (f_ref, D, f): `name`, `name`_ci95, n_pairs, `name`_method, `name`_resolved.

    `values` has dims (D, f, replicate); references missing from its f axis are left out.
    """
    refs = [float(r) for r in f_refs if float(r) in set(values.f.values.tolist())]
    nd, nf = values.sizes["D"], values.sizes["f"]
    shape = (len(refs), nd, nf)
    c, ci, n = (np.full(shape, np.nan) for _ in range(3))
    method = np.full(shape, NONE, dtype=object)
    v = values.transpose("D", "f", "replicate").values
    w = within.transpose("D", "f", "replicate").values if within is not None else None
    fs = values.f.values.tolist()
    for a, ref in enumerate(refs):
        jr = fs.index(ref)
        for i in range(nd):
            for j in range(nf):
                if j == jr:   # the reference against itself: exactly 0
                    n_ref = int(np.isfinite(v[i, jr]).sum())
                    c[a, i, j], ci[a, i, j], n[a, i, j] = (0.0, 0.0, n_ref) if n_ref else (
                        np.nan, np.nan, 0)
                    method[a, i, j] = "reference"
                    continue
                est = contrast_of(v[i, j], v[i, jr], None if w is None else w[i, j],
                                  None if w is None else w[i, jr], kind)
                c[a, i, j], ci[a, i, j], n[a, i, j], method[a, i, j] = (
                    est.value, est.half_width, est.n, est.method)
    resolved = np.isfinite(ci) & ((c - ci > 0) | (c + ci < 0))
    dims = ("f_ref", "D", "f")
    x = values.name or "X"
    long_name = (f"{x}(D, f) / {x}(D, f_ref) - 1, mean over fills of the per-fill ratio"
                 if kind == "ratio" else f"{x}(D, f) - {x}(D, f_ref), mean over fills")
    unit = "1" if kind == "ratio" else units
    return xr.Dataset(
        {name: (dims, c, {"units": unit, "long_name": long_name}),
         f"{name}_ci95": (dims, ci, {"units": unit, "long_name": "half-width of the 95% interval"}),
         f"{name}_n_pairs": (dims, n, {"units": "1", "long_name": "fills with both runs"}),
         f"{name}_method": (dims, method.astype(str), {"long_name": "interval method"}),
         f"{name}_resolved": (dims, resolved.astype(np.int8),
                              {"units": "1", "long_name": "1: the 95% interval excludes 0"})},
        coords={"f_ref": ("f_ref", np.array(refs), {"units": "Hz",
                                                    "long_name": "reference frequency"}),
                "D": values.D, "f": values.f})


#: the coarse-grained quantities of tables/kinetic_pressure.nc that get contrasts, and how
CG_CONTRASTS = {"kinetic_pressure": "ratio", "orifice_volume_fraction_mean": "ratio",
                "orifice_momentum_z_mean": "ratio", "orifice_velocity_z_mean": "ratio",
                "mass_flow_index": "difference"}


def study_contrasts(flow: xr.Dataset, cg: xr.Dataset | None = None,
                    f_refs=DEFAULT_REFERENCES) -> xr.Dataset:
    """tables/contrasts.nc: Q (from flowrate.nc) and the coarse-grained scalars (from
    kinetic_pressure.nc, when given) against f_ref, paired by fill. Variables are named
    `Q_contrast`, `kinetic_pressure_contrast`, ..., `mass_flow_index_difference`."""
    parts = [contrasts(flow.Q_run.rename("Q"), flow.Q_run_ci95, f_refs, "Q_contrast")]
    if cg is not None:
        for k, kind in CG_CONTRASTS.items():
            within = cg["kinetic_pressure_run_ci95"] if k == "kinetic_pressure" else None
            suffix = "contrast" if kind == "ratio" else "difference"
            parts.append(contrasts(cg[f"{k}_run"].rename(k), within, f_refs, f"{k}_{suffix}",
                                   kind, cg[k].attrs.get("units", "1")))
    ds = xr.merge(parts, join="outer", combine_attrs="drop_conflicts")
    ds.attrs.update({"pairing": "by fill seed (replicate): each f of replicate r starts from "
                                "the same fill",
                     "grain_diameter": flow.attrs.get("grain_diameter", np.nan)})
    ds.attrs.update(worst_regime([t.attrs for t in (flow, cg) if t is not None]))
    return ds
