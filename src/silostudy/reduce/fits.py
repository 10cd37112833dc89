"""Fits of Eq. (1), Q = C (1 - alpha1 exp(-D / alpha2)) D^(5/2), for each f; Dmin(f) and Dmin(0).

Dmin = alpha2 ln(alpha1) is where Eq. (1) gives Q = 0; its error follows from the fit covariance
(gradient (ln alpha1, alpha2 / alpha1) in (alpha2, alpha1)). Dmin(f) is then fitted by a straight
line (weighted by 1/sigma^2 when the errors are finite) and extrapolated to f = 0. A fit with fewer
than 4 finite Q values, or one that does not converge, is reported with status `underdetermined`
or `failed` and NaN parameters: no fake curve.
"""
from __future__ import annotations

import warnings

import numpy as np
import xarray as xr
from scipy.optimize import curve_fit

PARAMS = ("C", "alpha1", "alpha2")


def eq1(D, C, alpha1, alpha2):
    """Eq. (1): flow rate (kg/s) for orifice diameter D (m)."""
    return C * (1.0 - alpha1 * np.exp(-D / alpha2)) * D ** 2.5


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
    s = None
    if sigma is not None:
        s = np.asarray(sigma, dtype=float)[ok]
        if not np.all(np.isfinite(s) & (s > 0)):
            s = None
    big = np.argmax(D)
    p0 = (Q[big] / D[big] ** 2.5, 2.0, grain_diameter)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            p, cov = curve_fit(eq1, D, Q, p0=p0, sigma=s, absolute_sigma=s is not None,
                               bounds=([0.0, 0.0, 1e-6], [np.inf, 1e6, 1.0]), maxfev=20000)
    except (RuntimeError, ValueError):
        return {**nan, "status": "failed"}
    if not np.all(np.isfinite(cov)):
        return {**nan, "params": p, "status": "failed"}
    C, a1, a2 = p
    dmin = a2 * np.log(a1) if a1 > 0 else np.nan
    grad = np.array([0.0, a2 / a1, np.log(a1)])
    var = float(grad @ cov @ grad)
    return {"params": p, "stderr": np.sqrt(np.diag(cov)), "cov": cov, "Dmin": dmin,
            "Dmin_stderr": np.sqrt(var) if var >= 0 else np.nan, "status": "ok"}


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


def fits_table(flow: xr.Dataset) -> xr.Dataset:
    """fits.nc from flowrate.nc: Eq. (1) per f, Dmin(f), its line and Dmin(0)."""
    d = float(flow.attrs.get("grain_diameter", 5.8e-3))
    freqs = flow.f.values
    nf = len(freqs)
    params = np.full((nf, 3), np.nan)
    stderr = np.full((nf, 3), np.nan)
    cov = np.full((nf, 3, 3), np.nan)
    dmin = np.full(nf, np.nan)
    dmin_err = np.full(nf, np.nan)
    status = []
    for j, _f in enumerate(freqs):
        q = flow.Q.isel(f=j).values
        ci = flow.Q_ci95.isel(f=j).values / 1.96
        res = fit_eq1(flow.D.values, q, ci, d)
        params[j], stderr[j], cov[j] = res["params"], res["stderr"], res["cov"]
        dmin[j], dmin_err[j] = res["Dmin"], res["Dmin_stderr"]
        status.append(res["status"])
    line = linear_extrapolation(freqs, dmin, dmin_err)
    ds = xr.Dataset(coords={"f": ("f", freqs, {"units": "Hz"}),
                            "param": ("param", list(PARAMS)),
                            "param2": ("param2", list(PARAMS))})
    units = {"C": "kg s-1 m-5/2", "alpha1": "1", "alpha2": "m"}
    for k, name in enumerate(PARAMS):
        ds[name] = ("f", params[:, k], {"units": units[name]})
        ds[f"{name}_stderr"] = ("f", stderr[:, k], {"units": units[name]})
    ds["covariance"] = (("f", "param", "param2"), cov, {"long_name": "covariance of (C, alpha1, alpha2)"})
    ds["Dmin"] = ("f", dmin, {"units": "m", "long_name": "alpha2 ln alpha1"})
    ds["Dmin_stderr"] = ("f", dmin_err, {"units": "m"})
    ds["Dmin_over_d"] = ("f", dmin / d, {"units": "1"})
    ds["fit_status"] = ("f", np.array(status, dtype=object))
    ds["Dmin_slope"] = ((), line["slope"], {"units": "m Hz-1"})
    ds["Dmin_slope_stderr"] = ((), line["slope_stderr"], {"units": "m Hz-1"})
    ds["Dmin_at_f0"] = ((), line["intercept"], {"units": "m", "long_name": "linear extrapolation of Dmin(f) to f = 0"})
    ds["Dmin_at_f0_stderr"] = ((), line["intercept_stderr"], {"units": "m"})
    ds["Dmin_at_f0_over_d"] = ((), line["intercept"] / d, {"units": "1"})
    ds.attrs.update({"equation": "Q = C (1 - alpha1 exp(-D/alpha2)) D^(5/2)",
                     "dmin_line_status": line["status"], "grain_diameter": d})
    return ds
