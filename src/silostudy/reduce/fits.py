"""Fits of Eq. (1), Q = C (1 - alpha1 exp(-D / alpha2)) D^(5/2), for each f; Dmin(f) and Dmin(0).

Fit. For a fixed alpha2, Eq. (1) is linear in (C, C alpha1), so the weighted least-squares fit is
a one-dimensional search over ln alpha2 (a grid, then Brent's method around its best point) with
a 2 x 2 linear solve at each point (variable projection): ~1 ms a fit, so fits can be bootstrapped.
Dmin = alpha2 ln(alpha1) is where Eq. (1) gives Q = 0. Dmin(f) over f > 0 is fitted by a straight
line and extrapolated to f = 0, as the paper does.

Intervals. With at least 2 replicates, whole replicates are resampled with replacement (the same
draw for every (D, f), which keeps the pairing by fill), the cell means recomputed and everything
refitted: the 2.5-97.5 percentiles of the refits are the 95% intervals (method
`bootstrap over replicates`), so they carry the fit's nonlinearity and the clogs (a draw in which
a size has no flowing run loses that size). With one replicate the draws are Q + N(0, sigma) from
the within-run intervals (method `parametric bootstrap, within-run`). A fit with fewer than 4
finite Q, or whose dilatancy term vanishes, is reported as `underdetermined` or `failed` with NaN
parameters: no fake curve.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar

from .intervals import bootstrap_indices, percentile_interval

PARAMS = ("C", "alpha1", "alpha2")
BOOTSTRAP = "bootstrap over replicates"
PARAMETRIC = "parametric bootstrap, within-run"
#: ln alpha2 is searched over alpha2 in [1e-4, 1] m
LN_A2 = (math.log(1e-4), 0.0)


def eq1(D, C, alpha1, alpha2):
    """Eq. (1): flow rate (kg/s) for orifice diameter D (m)."""
    return C * (1.0 - alpha1 * np.exp(-D / alpha2)) * D ** 2.5


def _linear_part(u, D, Q, w):
    """Best (a, b) of Q = a D^2.5 + b D^2.5 exp(-D / e^u) in weights w, and the weighted SSR."""
    base = D ** 2.5
    A = np.stack([base, base * np.exp(-D / math.exp(u))], axis=1) * w[:, None]
    coef, *_ = np.linalg.lstsq(A, Q * w, rcond=None)
    r = A @ coef - Q * w
    return coef, float(r @ r)


def fit_eq1(D, Q, sigma=None, grain_diameter: float = 5.8e-3) -> dict:
    """Fit Eq. (1) to Q(D); returns params, stderr, covariance, Dmin and its error, status."""
    D = np.asarray(D, dtype=float)
    Q = np.asarray(Q, dtype=float)
    ok = np.isfinite(Q) & (Q > 0)
    nan = {"params": np.full(3, np.nan), "stderr": np.full(3, np.nan),
           "cov": np.full((3, 3), np.nan), "Dmin": np.nan, "Dmin_stderr": np.nan}
    if ok.sum() < 4:
        return {**nan, "status": "underdetermined"}
    D, Q = D[ok], Q[ok]
    absolute = False
    w = np.ones_like(Q) / np.median(Q)
    if sigma is not None:
        s = np.asarray(sigma, dtype=float)[ok]
        if np.all(np.isfinite(s) & (s > 0)):
            w, absolute = 1.0 / s, True
    grid = np.linspace(*LN_A2, 61)
    ssr = [_linear_part(u, D, Q, w)[1] for u in grid]
    k = int(np.argmin(ssr))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    best = minimize_scalar(lambda u: _linear_part(u, D, Q, w)[1], bounds=(lo, hi),
                           method="bounded", options={"xatol": 1e-6})
    u = float(best.x) if best.fun <= ssr[k] else float(grid[k])
    (a, b), ssr_min = _linear_part(u, D, Q, w)
    if not (a > 0 and b < 0):
        return {**nan, "status": "failed"}
    C, a1, a2 = a, -b / a, math.exp(u)
    e = np.exp(-D / a2)
    base = D ** 2.5
    J = np.stack([(1.0 - a1 * e) * base, -C * e * base, -C * a1 * e * base * D / a2 ** 2],
                 axis=1) * w[:, None]
    try:
        cov = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        cov = np.full((3, 3), np.nan)
    dof = len(Q) - 3
    if not absolute:
        cov = cov * (ssr_min / dof) if dof > 0 else np.full((3, 3), np.nan)
    grad = np.array([0.0, a2 / a1, math.log(a1)])
    var = float(grad @ cov @ grad)
    return {"params": np.array([C, a1, a2]), "stderr": np.sqrt(np.abs(np.diag(cov))), "cov": cov,
            "Dmin": a2 * math.log(a1), "Dmin_stderr": math.sqrt(var) if var >= 0 else np.nan,
            "status": "ok"}


def linear_extrapolation(f, y, sigma=None) -> dict:
    """Straight line y = a + b f through (f, y) and its value at f = 0, with standard errors."""
    f = np.asarray(f, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return {"intercept": np.nan, "slope": np.nan, "intercept_stderr": np.nan,
                "slope_stderr": np.nan, "status": "underdetermined"}
    f, y = f[ok], y[ok]
    w = None
    if sigma is not None:
        s = np.asarray(sigma, dtype=float)[ok]
        if np.all(np.isfinite(s) & (s > 0)):
            w = 1.0 / s
    A = np.c_[np.ones_like(f), f]
    Aw, yw = (A * w[:, None], y * w) if w is not None else (A, y)
    coef, *_ = np.linalg.lstsq(Aw, yw, rcond=None)
    dof = len(y) - 2
    if w is not None:
        cov = np.linalg.inv(Aw.T @ Aw)
    elif dof > 0:
        resid = y - A @ coef
        cov = np.linalg.inv(A.T @ A) * float(resid @ resid) / dof
    else:
        cov = np.full((2, 2), np.nan)
    return {"intercept": float(coef[0]), "slope": float(coef[1]),
            "intercept_stderr": float(np.sqrt(cov[0, 0])), "slope_stderr": float(np.sqrt(cov[1, 1])),
            "status": "ok"}


def _fit_all(D, freqs, Q, sigma, d):
    """Eq. (1) per f and the Dmin line over f > 0: (params (nf, 3), Dmin (nf,), line dict, fits)."""
    fits = [fit_eq1(D, Q[:, j], None if sigma is None else sigma[:, j], d)
            for j in range(len(freqs))]
    params = np.array([r["params"] for r in fits])
    dmin = np.array([r["Dmin"] for r in fits])
    return params, dmin, fits


def _slope(x, y) -> float:
    ok = np.isfinite(y)
    if ok.sum() < 2:
        return np.nan
    return float(np.polyfit(x[ok], y[ok], 1)[0])


def _line(freqs, dmin, weights):
    pos = freqs > 0
    return linear_extrapolation(freqs[pos], dmin[pos], None if weights is None else weights[pos])


def _draws(flow: xr.Dataset, draws: int, seed: int):
    """(draws, D, f) bootstrap samples of the cell means, and the method name."""
    q_run = flow.Q_run.transpose("D", "f", "replicate").values
    reps = np.nonzero(np.isfinite(q_run).any(axis=(0, 1)))[0]
    if len(reps) >= 2:
        idx = bootstrap_indices(len(reps), draws, seed)
        sub = q_run[:, :, reps]
        with warnings.catch_warnings():   # a cell whose draws all clogged is NaN, silently
            warnings.simplefilter("ignore", RuntimeWarning)
            out = np.stack([np.nanmean(sub[:, :, k], axis=2) for k in idx])
        return out, BOOTSTRAP
    rng = np.random.default_rng(seed)
    q = flow.Q.values
    s = flow.Q_ci95.values / 1.96
    s = np.where(np.isfinite(s), s, 0.0)
    return q[None] + rng.normal(size=(draws,) + q.shape) * s[None], PARAMETRIC


def fits_table(flow: xr.Dataset, draws: int = 400, seed: int = 0) -> xr.Dataset:
    """fits.nc from flowrate.nc: Eq. (1) per f, Dmin(f), its line over f > 0 and Dmin(0), with
    bootstrap intervals (see the module docstring)."""
    d = float(flow.attrs.get("grain_diameter", 5.8e-3))
    D = flow.D.values
    freqs = flow.f.values
    nf = len(freqs)
    Q = flow.Q.transpose("D", "f").values
    sigma = flow.Q_ci95.transpose("D", "f").values / 1.96
    params, dmin, fits = _fit_all(D, freqs, Q, sigma, d)
    dmin_err = np.array([r["Dmin_stderr"] for r in fits])
    status = [r["status"] for r in fits]
    # bootstrap: refit every draw with the same weights
    method = "none"
    boot_p = np.full((draws, nf, 3), np.nan)
    boot_dmin = np.full((draws, nf), np.nan)
    if "Q_run" in flow and draws > 0:
        samples, method = _draws(flow, draws, seed)
        for b in range(draws):
            boot_p[b], boot_dmin[b], _ = _fit_all(D, freqs, samples[b], sigma, d)
    with warnings.catch_warnings():       # f without a fit in any draw: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        boot_sd = np.nanstd(boot_dmin, axis=0) if draws > 1 else np.full(nf, np.nan)
    weights = boot_sd if np.all(np.isfinite(boot_sd[freqs > 0]) & (boot_sd[freqs > 0] > 0)) \
        else None
    line = _line(freqs, dmin, weights if weights is not None else
                 (dmin_err if np.all(np.isfinite(dmin_err[freqs > 0])) else None))
    boot_line = [_line(freqs, boot_dmin[b], weights) for b in range(draws)]
    ds = xr.Dataset(coords={"f": ("f", freqs, {"units": "Hz"}),
                            "param": ("param", list(PARAMS)),
                            "param2": ("param2", list(PARAMS)),
                            "bound": ("bound", ["low", "high"])})
    units = {"C": "kg s-1 m-5/2", "alpha1": "1", "alpha2": "m"}

    def interval(samples, centre):
        lo, hi, _ = percentile_interval(samples, centre)
        return [lo, hi]

    for k, name in enumerate(PARAMS):
        ds[name] = ("f", params[:, k], {"units": units[name]})
        ds[f"{name}_stderr"] = ("f", np.array([r["stderr"][k] for r in fits]),
                                {"units": units[name], "long_name": "from the fit covariance"})
        ds[f"{name}_interval"] = (("f", "bound"), np.array(
            [interval(boot_p[:, j, k], params[j, k]) for j in range(nf)]),
            {"units": units[name], "long_name": f"95% interval ({method})"})
    ds["covariance"] = (("f", "param", "param2"), np.array([r["cov"] for r in fits]),
                        {"units": "1", "long_name": "covariance of (C, alpha1, alpha2) from the "
                                                    "fit, each entry in the product of the two "
                                                    "parameters' units"})
    ds["Dmin"] = ("f", dmin, {"units": "m", "long_name": "alpha2 ln alpha1"})
    ds["Dmin_stderr"] = ("f", dmin_err, {"units": "m", "long_name": "from the fit covariance"})
    ds["Dmin_interval"] = (("f", "bound"), np.array(
        [interval(boot_dmin[:, j], dmin[j]) for j in range(nf)]),
        {"units": "m", "long_name": f"95% interval ({method})"})
    ds["Dmin_over_d"] = ("f", dmin / d, {"units": "1"})
    ds["fit_status"] = ("f", np.array(status, dtype=object))
    ds["bootstrap_failed_fraction"] = ("f", np.mean(~np.isfinite(boot_dmin), axis=0)
                                       if draws else np.full(nf, np.nan),
                                       {"units": "1", "long_name": "draws whose fit failed "
                                                                   "(too few flowing sizes)"})
    for key, name, unit in (("slope", "Dmin_slope", "m Hz-1"),
                            ("intercept", "Dmin_at_f0", "m")):
        ds[name] = ((), line[key], {"units": unit})
        ds[f"{name}_stderr"] = ((), line[f"{key}_stderr"], {"units": unit})
        ds[f"{name}_interval"] = (("bound",), np.array(interval(
            [b[key] for b in boot_line], line[key])), {"units": unit,
                                                       "long_name": f"95% interval ({method})"})
    # claim 4 of the findings: is C constant, do alpha1 and alpha2 trend with f?
    fitted = (freqs > 0) & np.array([st == "ok" for st in status])
    trends = {"C_ratio": lambda p: p[fitted, 0][-1] / p[fitted, 0][0] - 1.0
              if fitted.sum() >= 2 else np.nan,
              "alpha1_slope": lambda p: _slope(freqs[fitted], p[fitted, 1]),
              "alpha2_slope": lambda p: _slope(freqs[fitted], p[fitted, 2])}
    long = {"C_ratio": "C(f_max) / C(f_min) - 1 over the fitted f > 0",
            "alpha1_slope": "least-squares slope of alpha1 over the fitted f > 0",
            "alpha2_slope": "least-squares slope of alpha2 over the fitted f > 0"}
    unit = {"C_ratio": "1", "alpha1_slope": "Hz-1", "alpha2_slope": "m Hz-1"}
    for name, fn in trends.items():
        v = fn(params)
        ds[name] = ((), v, {"units": unit[name], "long_name": long[name]})
        ds[f"{name}_interval"] = (("bound",), np.array(interval(
            [fn(boot_p[b]) for b in range(draws)], v)), {"units": unit[name],
                                                         "long_name": f"95% interval ({method})"})
    ds["Dmin_at_f0"].attrs["long_name"] = "linear extrapolation of Dmin(f > 0) to f = 0"
    ds["Dmin_at_f0_over_d"] = ((), line["intercept"] / d, {"units": "1"})
    ds.attrs.update({"equation": "Q = C (1 - alpha1 exp(-D/alpha2)) D^(5/2)",
                     "dmin_line_status": line["status"], "grain_diameter": d,
                     "interval_method": method, "bootstrap_draws": draws,
                     "dmin_line": "weighted straight line through Dmin(f) for f > 0",
                     **{k: v for k, v in flow.attrs.items() if k.startswith("regime_")}})
    return ds
