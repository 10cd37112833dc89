"""Fits of Eq. (1), Q = C (1 - alpha1 exp(-D / alpha2)) D^(5/2), for each f; Dmin(f) and Dmin(0).

Fit. For a fixed alpha2, Eq. (1) is linear in (C, C alpha1), so the weighted least-squares fit is
a one-dimensional search over ln alpha2 (a grid, then golden-section steps around its best point)
with a 2 x 2 linear solve at each point (variable projection). `fit_rows` does it for many rows
at once in NumPy (~25 us a fit), so that the bootstrap refits (and the coverage sweeps of
benchmarks/fit_coverage.py) are cheap; `fit_eq1` is one row of it with its covariance.
Dmin = alpha2 ln(alpha1) is where Eq. (1) gives Q = 0. Dmin(f) over f > 0 is fitted by a straight
line and extrapolated to f = 0, as the paper does.

Intervals. With at least 2 replicates (fills), whole replicates are resampled with replacement
(the same draw for every (D, f), which keeps the pairing by fill), the cell means recomputed and
everything refitted; the 95% interval is the draws' 2.5-97.5% percentile range with its
distances from the value scaled by sqrt(n / (n - 1)) t(0.975, n - 1) / 1.96 for n fills
(intervals.t_scaled_percentile_interval; method `bootstrap over replicates, t-scaled
percentiles`): the bare percentiles are too narrow with few fills. The Dmin line, Dmin(0) and
claim 4's trends get such an interval from 6 fills (intervals.MIN_BOOTSTRAP_FILLS: with 3 and
4 they covered 85-91% at worst; 5 was not swept), C, alpha1, alpha2 and Dmin at each f from 8
(MIN_PER_F_FILLS: with 6 the per-f Dmin at the lowest f covered 91.6-92.0%, a point estimate
below 92% on the 7-size grid). An interval at f rests on the fewest fills run among the sizes
fitted there (fills_by_f; the line's on the fewest over f > 0): a plan that gives the large
orifices more fills does not lend them to the small ones. The point fits and every draw are weighted
by a noise model shared by all cells (noise_model_sigma: the between-fill sd a power law of Q):
weights 1 / sigma from each cell's own few fills made the bootstrap too narrow again (a cell
whose fills happen to agree gets a large weight and a small spread in the draws alike).
Coverage on synthetic studies with a known answer (benchmarks/fit_coverage.py, its result file
benchmarks/fit_coverage.json, tests/test_fits_coverage.py; 3000 studies a case): 92-97% for
every interval given, up to the estimates' Monte Carlo error of +-1 point (claim 4's alpha1
slope up to 99%, conservative), where the bare percentiles with the cells' weights covered
76-92%; the intervals are 1.2-2.4 times as wide with 6-10 fills (the median width ratios of
the result file). The intervals carry the fit's nonlinearity and the clogs (a draw in which a
size has no flowing run loses that size). With one replicate the fits are weighted by the
within-run intervals and the draws are Q + N(0, sigma) (method `parametric bootstrap,
within-run`, its percentiles). A fit with fewer than 4 finite Q, or whose dilatancy term
vanishes, is reported as `underdetermined` or `failed` with NaN parameters: no fake curve.
"""
from __future__ import annotations

import math
import warnings

import numpy as np
import xarray as xr

from .intervals import (MIN_BOOTSTRAP_FILLS, MIN_PER_F_FILLS, bootstrap_indices,
                        percentile_interval, t_scaled_percentile_interval)

PARAMS = ("C", "alpha1", "alpha2")
BOOTSTRAP = "bootstrap over replicates, t-scaled percentiles"
PARAMETRIC = "parametric bootstrap, within-run"
#: ln alpha2 is searched over alpha2 in [1e-4, 1] m
LN_A2 = (math.log(1e-4), 0.0)


def eq1(D, C, alpha1, alpha2):
    """Eq. (1): flow rate (kg/s) for orifice diameter D (m)."""
    return C * (1.0 - alpha1 * np.exp(-D / alpha2)) * D ** 2.5


#: the grid of ln alpha2 searched first, and the golden-section steps that refine its best point
GRID = np.linspace(*LN_A2, 61)
GOLDEN_STEPS = 30
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0
OK, UNDERDETERMINED, FAILED = 0, 1, 2
STATUS = ("ok", "underdetermined", "failed")
#: rows fitted at once (memory: rows x 61 x sizes doubles)
CHUNK = 4096


def _projection(u, D, Q, W2):
    """Variable projection at ln alpha2 = u: the best (a, b) of Q = a D^2.5 + b D^2.5 exp(-D /
    e^u) in the weights W2 (= w^2; 0 leaves a size out) and the weighted SSR.

    u (B, K); D (n,); Q, W2 (B, n), Q finite (0 where W2 = 0). Returns a, b, ssr, each (B, K).
    The second column is orthogonalised against the first and the residuals are formed
    explicitly, so that the SSR has no cancellation; a second column numerically in the span of
    the first (its orthogonal part below n eps of the first's norm, e.g. alpha2 -> 0) is
    dropped, as lstsq (rcond = n eps) would."""
    base = D ** 2.5
    x = base * np.exp(-D / np.exp(u)[..., None])                    # (B, K, n)
    W = W2[:, None, :]
    s11 = np.sum(W2 * base * base, axis=-1)[:, None]                # (B, 1)
    a1 = np.sum(W2 * base * Q, axis=-1)[:, None] / s11
    res1 = Q[:, None, :] - a1[..., None] * base                     # (B, 1, n)
    c = np.sum(W * base * x, axis=-1) / s11                         # (B, K)
    g = x - c[..., None] * base
    g2 = np.sum(W * g * g, axis=-1)
    keep = g2 > (np.finfo(float).eps * len(D)) ** 2 * s11      # lstsq's rcond, squared
    beta = np.where(keep, np.sum(W * g * res1, axis=-1) / np.where(keep, g2, 1.0), 0.0)
    r = res1 - beta[..., None] * g
    return a1 - beta * c, beta, np.sum(W * r * r, axis=-1)


def _grid_ssr(D, Q, W2):
    """The weighted SSR of the variable projection at every ln alpha2 of GRID, (B, len(GRID)):
    the same sums as _projection's, as matrix products (the grid's columns are shared by all
    rows), g2 from its expansion Sum W x^2 - c^2 s11 (exact enough to bracket the minimum,
    which _projection then refines)."""
    base = D ** 2.5
    x = base * np.exp(-D / np.exp(GRID)[:, None])                   # (K, n)
    s11 = W2 @ (base * base)                                        # (B,)
    a1 = ((W2 * Q) @ base) / s11
    res1 = Q - a1[:, None] * base
    t1 = np.sum(W2 * res1 * res1, axis=1)
    c = (W2 * base) @ x.T / s11[:, None]                            # (B, K)
    g2 = W2 @ (x * x).T - c * c * s11[:, None]
    num = (W2 * res1) @ x.T
    keep = g2 > (np.finfo(float).eps * len(D)) ** 2 * s11[:, None]
    return t1[:, None] - np.where(keep, num * num / np.where(keep, g2, 1.0), 0.0)


def _search(D, Q, W2):
    """ln alpha2 of the least weighted SSR for each row: the grid GRID, then golden-section
    steps between the best grid point's neighbours (to ~2e-7 in ln alpha2); (a, b, u, ssr)."""
    B = Q.shape[0]
    ssr = _grid_ssr(D, Q, W2)
    ssr = np.where(np.isfinite(ssr), ssr, np.inf)
    k = np.argmin(ssr, axis=1)
    lo, hi = GRID[np.maximum(k - 1, 0)], GRID[np.minimum(k + 1, len(GRID) - 1)]

    def f(u):
        return _projection(u[:, None], D, Q, W2)[2][:, 0]
    c, d = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    fc, fd = f(c), f(d)
    for _ in range(GOLDEN_STEPS):
        left = fc < fd                     # the minimum lies in [lo, d]
        hi = np.where(left, d, hi)
        lo = np.where(left, lo, c)
        new = np.where(left, hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo))
        fn = f(new)
        d, fd, c, fc = (np.where(left, c, new), np.where(left, fc, fn),
                        np.where(left, new, d), np.where(left, fn, fd))
    u = 0.5 * (lo + hi)
    a, b, s = (v[:, 0] for v in _projection(u[:, None], D, Q, W2))
    a2, b2, s2 = (v[:, 0] for v in _projection(GRID[k][:, None], D, Q, W2))
    worse = ~(s <= s2)                     # the refinement did not beat the grid: keep the grid's
    if worse.any():
        u, a, b, s = (np.where(worse, x, y) for x, y in ((GRID[k], u), (a2, a), (b2, b), (s2, s)))
    return a, b, u, s


def fit_rows(D, Q, w) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (1) fitted to every row of Q (..., n) over the sizes D (n,) in the weights w (the
    same shape, or broadcast): a size whose Q is not finite and positive is left out of its row.
    Returns (params (..., 3), weighted SSR (...), status (...): OK, UNDERDETERMINED (fewer than
    4 sizes) or FAILED (no dilatancy term: C <= 0 or alpha1 <= 0)); params NaN where not OK.
    Vectorised over rows (~10 us a fit), so that bootstraps and coverage sweeps are cheap."""
    D = np.asarray(D, dtype=float)
    Q = np.asarray(Q, dtype=float)
    shape = Q.shape[:-1]
    Q = Q.reshape(-1, len(D))
    w = np.broadcast_to(np.asarray(w, dtype=float), shape + (len(D),)).reshape(-1, len(D))
    ok = np.isfinite(Q) & (Q > 0) & np.isfinite(w) & (w > 0)
    params = np.full((len(Q), 3), np.nan)
    ssr = np.full(len(Q), np.nan)
    status = np.where(ok.sum(axis=1) < 4, UNDERDETERMINED, OK)
    rows = np.nonzero(status == OK)[0]
    for start in range(0, len(rows), CHUNK):
        r = rows[start:start + CHUNK]
        W2 = np.where(ok[r], w[r] ** 2, 0.0)
        a, b, u, s = _search(D, np.where(ok[r], Q[r], 0.0), W2)
        good = (a > 0) & (b < 0)
        status[r[~good]] = FAILED
        params[r[good]] = np.stack([a, -b / a, np.exp(u)], axis=1)[good]
        ssr[r[good]] = s[good]
    return params.reshape(shape + (3,)), ssr.reshape(shape), status.reshape(shape)


def fit_weights(Q, sigma=None):
    """The weights fit_eq1 fits each row of Q (..., n) with: 1 / sigma where every size that
    counts (Q finite and positive) has a finite positive sigma (absolute weights), else the same
    weight 1 / median(Q) for all (relative); and whether they are absolute (...)."""
    Q = np.asarray(Q, dtype=float)
    ok = np.isfinite(Q) & (Q > 0)
    with warnings.catch_warnings():       # a row without a flowing size: no weight needed
        warnings.simplefilter("ignore", RuntimeWarning)
        rel = 1.0 / np.nanmedian(np.where(ok, Q, np.nan), axis=-1)
    rel = np.where(np.isfinite(rel), rel, 1.0)[..., None] * np.ones_like(Q)
    if sigma is None:
        return rel, np.zeros(Q.shape[:-1], dtype=bool)
    s = np.broadcast_to(np.asarray(sigma, dtype=float), Q.shape)
    absolute = np.all(~ok | (np.isfinite(s) & (s > 0)), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        w = np.where(absolute[..., None], 1.0 / s, rel)
    return w, absolute


def noise_model_sigma(q_run, prior_dof: float | None = None) -> np.ndarray:
    """The sigma of each cell mean for the fit weights, from a noise model shared by all cells:
    the between-fill sd s of a cell as a power law of its mean, s = exp(a) Q^b, fitted by least
    squares of ln s on ln Q over the cells with >= 2 fills and s > 0; sigma = exp(a) Q^b /
    sqrt(n) for a cell of n fills with a rate. q_run (..., D, f, R); returns (..., D, f), NaN
    where a study has fewer than 3 such cells (fit_weights then weights its sizes alike).

    A cell's own s from a few fills is too noisy a weight: a cell whose fills happen to agree
    gets a large weight and a small spread in every bootstrap draw alike, and the intervals
    came out too narrow (benchmarks/fit_coverage.py). The power law covers both a constant
    relative scatter (b = 1) and a constant absolute one (b = 0). With `prior_dof` the cell's
    own variance is pooled with the model's as with that many degrees of freedom (s^2 =
    ((n - 1) s_cell^2 + prior_dof s_model^2) / (n - 1 + prior_dof)): better weights for a cell
    noisier than its Q says, but 4 degrees of freedom already took 2-4 points of coverage with
    6-10 fills (300-ensemble sweep), so the tables use the model alone."""
    q = np.asarray(q_run, dtype=float)
    n = np.isfinite(q).sum(axis=-1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(q, axis=-1)
        sd = np.nanstd(q, axis=-1, ddof=1)
    use = (n >= 2) & np.isfinite(sd) & (sd > 0) & (mean > 0)
    shape = mean.shape[:-2]
    cells = mean.shape[-2] * mean.shape[-1]
    x = np.where(use, np.log(np.where(use, mean, 1.0)), np.nan).reshape(-1, cells)
    y = np.where(use, np.log(np.where(use, sd, 1.0)), np.nan).reshape(-1, cells)
    a, b = _lines_rows(x, y)
    enough = use.reshape(-1, cells).sum(axis=-1) >= 3
    a = np.where(enough, a, np.nan).reshape(shape)
    b = np.where(enough, b, np.nan).reshape(shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        model = np.exp(a[..., None, None] + b[..., None, None] * np.log(mean))
        if prior_dof is None:
            return model / np.sqrt(n)
        own = np.where(n >= 2, np.where(np.isfinite(sd), sd, 0.0), 0.0)
        dof = np.maximum(n - 1, 0)
        var = (dof * own ** 2 + prior_dof * model ** 2) / (dof + prior_dof)
        return np.sqrt(var) / np.sqrt(n)


def _lines_rows(x, y):
    """lines() with x varying by row: (intercept, slope) of y on x per row."""
    ok = np.isfinite(x) & np.isfinite(y)
    w = ok.astype(float)
    xz, yz = np.where(ok, x, 0.0), np.where(ok, y, 0.0)
    s0 = w.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        xm, ym = (w * xz).sum(axis=-1) / s0, (w * yz).sum(axis=-1) / s0
        dx = np.where(ok, xz - xm[..., None], 0.0)
        slope = (dx * yz).sum(axis=-1) / (dx * dx).sum(axis=-1)
    enough = ok.sum(axis=-1) >= 2
    return np.where(enough, ym - slope * xm, np.nan), np.where(enough, slope, np.nan)


def fit_eq1(D, Q, sigma=None, grain_diameter: float = 5.8e-3) -> dict:
    """Fit Eq. (1) to Q(D); returns params, stderr, covariance, Dmin and its error, status.

    Weights 1 / sigma when every flowing size has a finite positive sigma (the covariance is
    then absolute), else equal weights (the covariance scaled by SSR / dof)."""
    D = np.asarray(D, dtype=float)
    Q = np.asarray(Q, dtype=float)
    nan = {"params": np.full(3, np.nan), "stderr": np.full(3, np.nan),
           "cov": np.full((3, 3), np.nan), "Dmin": np.nan, "Dmin_stderr": np.nan}
    w, absolute = fit_weights(Q, sigma)
    params, ssr_min, status = fit_rows(D, Q, w)
    if status != OK:
        return {**nan, "status": STATUS[int(status)]}
    ok = np.isfinite(Q) & (Q > 0)
    D, w = D[ok], w[ok]
    C, a1, a2 = params
    e = np.exp(-D / a2)
    base = D ** 2.5
    J = np.stack([(1.0 - a1 * e) * base, -C * e * base, -C * a1 * e * base * D / a2 ** 2],
                 axis=1) * w[:, None]
    try:
        cov = np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        cov = np.full((3, 3), np.nan)
    dof = int(ok.sum()) - 3
    if not absolute:
        cov = cov * (float(ssr_min) / dof) if dof > 0 else np.full((3, 3), np.nan)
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


#: what the bootstrap refits, per f and for the whole table
PER_F = ("C", "alpha1", "alpha2", "Dmin")
SCALARS = ("Dmin_slope", "Dmin_at_f0", "C_ratio", "alpha1_slope", "alpha2_slope")


def lines(x, y, sigma=None) -> tuple[np.ndarray, np.ndarray]:
    """(intercept, slope) of the straight line through the finite y of each row (..., k) over x
    (k,), weighted 1 / sigma where every such point has a finite positive sigma, else
    unweighted (linear_extrapolation's rule); NaN below 2 points. Vectorised over rows."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    ok = np.isfinite(y)
    w2 = ok.astype(float)
    if sigma is not None:
        s = np.broadcast_to(np.asarray(sigma, dtype=float), y.shape)
        good = np.all(~ok | (np.isfinite(s) & (s > 0)), axis=-1, keepdims=True)
        with np.errstate(divide="ignore", invalid="ignore"):
            w2 = np.where(ok & good, 1.0 / s ** 2, w2)
    w2 = np.where(ok, w2, 0.0)
    yz = np.where(ok, y, 0.0)
    s0 = w2.sum(axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        xm = (w2 * x).sum(axis=-1) / s0
        ym = (w2 * yz).sum(axis=-1) / s0
        dx = x - xm[..., None]
        slope = (w2 * dx * yz).sum(axis=-1) / (w2 * dx * dx).sum(axis=-1)
    enough = ok.sum(axis=-1) >= 2
    return np.where(enough, ym - slope * xm, np.nan), np.where(enough, slope, np.nan)


def per_f(D, Q, sigma=None):
    """Eq. (1) at each f of Q (..., D, f) with the cells' sigma (the same shape, or None):
    (params (..., f, 3), status (..., f), Dmin (..., f))."""
    Qt = np.moveaxis(np.asarray(Q, dtype=float), -2, -1)
    st = None if sigma is None else np.moveaxis(
        np.broadcast_to(np.asarray(sigma, dtype=float), np.shape(Q)), -2, -1)
    w, _ = fit_weights(Qt, st)
    params, _, status = fit_rows(D, Qt, w)
    with np.errstate(invalid="ignore", divide="ignore"):
        dmin = params[..., 2] * np.log(params[..., 1])
    return params, status, dmin


def derived(freqs, params, dmin, line_sigma, fitted) -> dict:
    """What the table derives from the per-f fits (vectorised over leading dims): the Dmin line
    over f > 0 (weights 1 / line_sigma, or unweighted with None) with its slope and value at
    f = 0, and claim 4's trends over the `fitted` f > 0 (a boolean (..., f)): C(f_max) /
    C(f_min) - 1 and the least-squares slopes of alpha1 and alpha2."""
    freqs = np.asarray(freqs, dtype=float)
    pos = freqs > 0
    intercept, slope = lines(freqs[pos], dmin[..., pos],
                             None if line_sigma is None else np.asarray(line_sigma)[..., pos])
    fitted = np.broadcast_to(fitted, dmin.shape)
    nf = len(freqs)
    first = np.argmax(fitted, axis=-1)[..., None]
    last = (nf - 1 - np.argmax(fitted[..., ::-1], axis=-1))[..., None]
    C = params[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        ratio = (np.take_along_axis(C, last, -1) / np.take_along_axis(C, first, -1))[..., 0] - 1.0
    unit = np.where(fitted, 1.0, np.nan)
    return {"Dmin_slope": slope, "Dmin_at_f0": intercept,
            "C_ratio": np.where(fitted.sum(axis=-1) >= 2, ratio, np.nan),
            "alpha1_slope": lines(freqs, params[..., 1] * unit)[1],
            "alpha2_slope": lines(freqs, params[..., 2] * unit)[1]}


def resampled_means(q_run, counts):
    """Cell means of resampled replicates: q_run (E, D, f, R), counts (E, B, R) (how often each
    replicate is drawn in each of B draws) -> (E, B, D, f), the mean over the drawn replicates
    whose value is finite (NaN where none is: that size is lost in the draw)."""
    finite = np.isfinite(q_run)
    num = np.einsum("ebr,edfr->ebdf", counts, np.where(finite, q_run, 0.0))
    den = np.einsum("ebr,edfr->ebdf", counts, finite.astype(float))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / den, np.nan)


def _estimates(freqs, params, dmin, line_sigma, fitted) -> dict:
    out = {name: params[..., k] for k, name in enumerate(PARAMS)}
    out["Dmin"] = dmin
    out.update(derived(freqs, params, dmin, line_sigma, fitted))
    return out


def refits(D, freqs, Q, sigma, samples):
    """The estimates of E studies and of their draws, vectorised: Q, sigma (E, D, f) the cell
    values and the sigma of the fit weights (the same in every draw), samples (E, B, D, f) the
    drawn cell values. Returns (point, boot, status, line_sigma, fitted): dicts of the estimates
    (PER_F: (E, f), SCALARS: (E,)) and of their refits ((E, B, ...)), the point fits' status
    (E, f), the sigma the Dmin line is weighted with (the draws' sd of Dmin(f) when every
    f > 0 has one, else NaN: unweighted) and the f > 0 whose point fit is OK (claim 4's trends
    run over them)."""
    freqs = np.asarray(freqs, dtype=float)
    params, status, dmin = per_f(D, Q, sigma)
    fitted = (freqs > 0) & (status == OK)
    bp, _bs, bd = per_f(D, samples, np.asarray(sigma, dtype=float)[:, None])
    with warnings.catch_warnings():       # an f without a fit in any draw: no sd
        warnings.simplefilter("ignore", RuntimeWarning)
        sd = np.nanstd(bd, axis=1) if samples.shape[1] > 1 else np.full(dmin.shape, np.nan)
    usable = np.all(np.isfinite(sd[:, freqs > 0]) & (sd[:, freqs > 0] > 0), axis=-1)
    line_sigma = np.where(usable[:, None], sd, np.nan)
    point = _estimates(freqs, params, dmin, line_sigma, fitted)
    boot = _estimates(freqs, bp, bd, line_sigma[:, None], fitted[:, None])
    return point, boot, status, line_sigma, fitted


def bootstrap_over_fills(D, freqs, q_run, sigma, draws: int, rng, jackknife: bool = False):
    """The fits of E studies and their refits over resampled fills, vectorised.

    q_run (E, D, f, R): each fill's rate (NaN: no rate); sigma (E, D, f): the cells' sigma for
    the fit weights. Every draw resamples whole fills with replacement, the same draw for every
    cell (`rng`: a Generator, or the (E, draws, R) indices themselves); the cell values are the
    means over the fills (drawn) with a rate. Returns (point, boot, jack, status) as refits()
    does, jack being the refits over the R leave-one-fill-out sets ((E, R, ...)) with
    `jackknife`, else None."""
    q_run = np.asarray(q_run, dtype=float)
    E, _nd, _nf, R = q_run.shape
    idx = rng if isinstance(rng, np.ndarray) else rng.integers(0, R, size=(E, draws, R))
    counts = (idx[..., None] == np.arange(R)).sum(axis=-2).astype(float)
    with warnings.catch_warnings():       # a cell without a rate in any fill: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        Q = np.nanmean(q_run, axis=-1)
    sigma = np.asarray(sigma, dtype=float)
    point, boot, status, line_sigma, fitted = refits(D, freqs, Q, sigma,
                                                     resampled_means(q_run, counts))
    jack = None
    if jackknife:
        loo = np.broadcast_to(1.0 - np.eye(R), (E, R, R))
        jp, _js, jd = per_f(D, resampled_means(q_run, loo), sigma[:, None])
        jack = _estimates(np.asarray(freqs, dtype=float), jp, jd, line_sigma[:, None],
                          fitted[:, None])
    return point, boot, jack, status


def fills_of(flow: xr.Dataset) -> int:
    """The fills (replicates) with a flow rate somewhere: what the bootstrap resamples."""
    if "Q_run" not in flow:
        return 0
    return int(np.isfinite(flow.Q_run.transpose("D", "f", "replicate").values).any(
        axis=(0, 1)).sum())


def fills_by_f(flow: xr.Dataset) -> np.ndarray:
    """(f,) the fills an interval at each f rests on: the fewest run (`n_runs`) among the sizes
    with a flow rate there, as a fit at that f uses them; fills_of() where flowrate.nc has no
    n_runs or no size flows. A Stein plan that gives the large orifices more fills than the
    small ones must not lend the small ones its count."""
    every = fills_of(flow)
    if "n_runs" not in flow:
        return np.full(flow.sizes["f"], every)
    runs = flow.n_runs.transpose("D", "f").values
    flowing = np.isfinite(flow.Q.transpose("D", "f").values)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        fewest = np.nanmin(np.where(flowing, runs, np.nan), axis=0)
    return np.where(np.isfinite(fewest), np.minimum(fewest, every), every).astype(int)


def per_f_fills_short(fits: xr.Dataset) -> tuple[int, int] | None:
    """(fills the per-f intervals need, the fewest a fitted f had) where a bootstrap over fills
    withheld them for too few fills (MIN_PER_F_FILLS), else None; from fits.nc's attributes and
    `interval_fills` (older files: `bootstrap_fills`)."""
    need = fits.attrs.get("interval_min_fills_per_f")
    if fits.attrs.get("interval_method") != BOOTSTRAP or not need:
        return None
    fitted = np.isfinite(fits.Dmin.values)
    have = (fits.interval_fills.values[fitted].min() if "interval_fills" in fits and fitted.any()
            else fits.attrs.get("bootstrap_fills"))
    return (int(need), int(have)) if have is not None and int(have) < int(need) else None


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
    q = flow.Q.transpose("D", "f").values
    s = flow.Q_ci95.transpose("D", "f").values / 1.96
    s = np.where(np.isfinite(s), s, 0.0)
    return q[None] + rng.normal(size=(draws,) + q.shape) * s[None], PARAMETRIC


def fits_table(flow: xr.Dataset, draws: int = 400, seed: int = 0) -> xr.Dataset:
    """fits.nc from flowrate.nc: Eq. (1) per f, Dmin(f), its line over f > 0 and Dmin(0), with
    bootstrap intervals (see the module docstring)."""
    d = float(flow.attrs.get("grain_diameter", 5.8e-3))
    D = flow.D.values
    freqs = flow.f.values
    nf = len(freqs)
    pos = freqs > 0
    Q = flow.Q.transpose("D", "f").values
    sigma = flow.Q_ci95.transpose("D", "f").values / 1.96
    fills = fills_of(flow)
    if fills >= 2:           # the noise model's weights (module docstring)
        sigma = noise_model_sigma(flow.Q_run.transpose("D", "f", "replicate").values)
    fits = [fit_eq1(D, Q[:, j], sigma[:, j], d) for j in range(nf)]
    params = np.array([r["params"] for r in fits])
    dmin = np.array([r["Dmin"] for r in fits])
    dmin_err = np.array([r["Dmin_stderr"] for r in fits])
    status = [r["status"] for r in fits]
    # the draws: whole fills resampled (>= 2 fills), else the parametric within-run draws
    method = "none"
    boot = {name: np.full((draws, nf), np.nan) for name in PER_F}
    boot.update({name: np.full(draws, np.nan) for name in SCALARS})
    line_sigma = np.full(nf, np.nan)
    if "Q_run" in flow and draws > 0:
        samples, method = _draws(flow, draws, seed)
        _point, b, _status, ls, _fitted = refits(D, freqs, Q[None], sigma[None], samples[None])
        boot = {k: v[0] for k, v in b.items()}
        line_sigma = ls[0]
    weights = line_sigma if np.all(np.isfinite(line_sigma[pos])) else (
        dmin_err if np.all(np.isfinite(dmin_err[pos])) else None)
    line = linear_extrapolation(freqs[pos], dmin[pos], None if weights is None else weights[pos])
    fitted = pos & np.array([st == "ok" for st in status])
    trends = derived(freqs, params, dmin, None, fitted)
    ds = xr.Dataset(coords={"f": ("f", freqs, {"units": "Hz"}),
                            "param": ("param", list(PARAMS)),
                            "param2": ("param2", list(PARAMS)),
                            "bound": ("bound", ["low", "high"])})
    units = {"C": "kg s-1 m-5/2", "alpha1": "1", "alpha2": "m"}

    n_f = fills_by_f(flow)                     # per f: the fewest fills of its fitted sizes
    n_line = int(n_f[pos].min()) if pos.any() else fills

    def interval(samples, centre, n=n_line, min_fills=MIN_BOOTSTRAP_FILLS):
        if method == BOOTSTRAP:
            return list(t_scaled_percentile_interval(samples, centre, n, min_fills))
        lo, hi, _ = percentile_interval(samples, centre)
        return [lo, hi]

    for k, name in enumerate(PARAMS):
        ds[name] = ("f", params[:, k], {"units": units[name]})
        ds[f"{name}_stderr"] = ("f", np.array([r["stderr"][k] for r in fits]),
                                {"units": units[name], "long_name": "from the fit covariance"})
        ds[f"{name}_interval"] = (("f", "bound"), np.array(
            [interval(boot[name][:, j], params[j, k], n_f[j], MIN_PER_F_FILLS)
             for j in range(nf)]),
            {"units": units[name], "long_name": f"95% interval ({method})"})
    ds["covariance"] = (("f", "param", "param2"), np.array([r["cov"] for r in fits]),
                        {"units": "1", "long_name": "covariance of (C, alpha1, alpha2) from the "
                                                    "fit, each entry in the product of the two "
                                                    "parameters' units"})
    ds["Dmin"] = ("f", dmin, {"units": "m", "long_name": "alpha2 ln alpha1"})
    ds["Dmin_stderr"] = ("f", dmin_err, {"units": "m", "long_name": "from the fit covariance"})
    ds["Dmin_interval"] = (("f", "bound"), np.array(
        [interval(boot["Dmin"][:, j], dmin[j], n_f[j], MIN_PER_F_FILLS) for j in range(nf)]),
        {"units": "m", "long_name": f"95% interval ({method})"})
    ds["Dmin_over_d"] = ("f", dmin / d, {"units": "1"})
    ds["interval_fills"] = ("f", n_f, {"units": "1", "long_name": "fills the intervals at this f "
                                       "rest on: the fewest run among its flowing sizes"})
    ds["fit_status"] = ("f", np.array(status, dtype=object))
    ds["bootstrap_failed_fraction"] = ("f", np.mean(~np.isfinite(boot["Dmin"]), axis=0)
                                       if draws else np.full(nf, np.nan),
                                       {"units": "1", "long_name": "draws whose fit failed "
                                                                   "(too few flowing sizes)"})
    for key, name, unit in (("slope", "Dmin_slope", "m Hz-1"),
                            ("intercept", "Dmin_at_f0", "m")):
        ds[name] = ((), line[key], {"units": unit})
        ds[f"{name}_stderr"] = ((), line[f"{key}_stderr"], {"units": unit})
        ds[f"{name}_interval"] = (("bound",), np.array(interval(boot[name], line[key])),
                                  {"units": unit, "long_name": f"95% interval ({method})"})
    # claim 4 of the findings: is C constant, do alpha1 and alpha2 trend with f?
    long = {"C_ratio": "C(f_max) / C(f_min) - 1 over the fitted f > 0",
            "alpha1_slope": "least-squares slope of alpha1 over the fitted f > 0",
            "alpha2_slope": "least-squares slope of alpha2 over the fitted f > 0"}
    unit = {"C_ratio": "1", "alpha1_slope": "Hz-1", "alpha2_slope": "m Hz-1"}
    for name in long:
        v = float(trends[name])
        ds[name] = ((), v, {"units": unit[name], "long_name": long[name]})
        ds[f"{name}_interval"] = (("bound",), np.array(interval(boot[name], v)),
                                  {"units": unit[name], "long_name": f"95% interval ({method})"})
    ds["Dmin_at_f0"].attrs["long_name"] = "linear extrapolation of Dmin(f > 0) to f = 0"
    ds["Dmin_at_f0_over_d"] = ((), line["intercept"] / d, {"units": "1"})
    ds.attrs.update({"equation": "Q = C (1 - alpha1 exp(-D/alpha2)) D^(5/2)",
                     "dmin_line_status": line["status"], "grain_diameter": d,
                     "interval_method": method, "bootstrap_draws": draws,
                     "interval_min_fills_per_f": MIN_PER_F_FILLS,
                     "interval_min_fills_line": MIN_BOOTSTRAP_FILLS,
                     "interval_fills_line": n_line,
                     "bootstrap_fills": fills,
                     "dmin_line": "weighted straight line through Dmin(f) for f > 0",
                     **{k: v for k, v in flow.attrs.items() if k.startswith("regime_")}})
    return ds
