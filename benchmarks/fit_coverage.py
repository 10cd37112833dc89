"""Coverage of the Eq. (1) fit intervals (silostudy.reduce.fits), on synthetic studies with a known
answer: 3000 ensembles (by default) each of 3, 4, 6, 8 and 10 fills.

    python benchmarks/fit_coverage.py [--ensembles 3000] [--draws 400] [--fills 3 4 6 8 10]
                                      [--design reproduce dense dense-cv3] [--procedures ...]
                                      [--out FILE.json]

A synthetic study is Q_run(D, f, fill) = Q(D, f) X_r(D, f) (1 + delta_r): Q(D, f) from Eq. (1)
with C = 1900 kg s^-1 m^-5/2, alpha2 = 4 mm and Dmin(f) = (1.52 - 0.62 f) d (the paper's Dmin(0),
falling linearly, so that the line through Dmin(f > 0) has a known slope and value at 0;
alpha1 = exp(Dmin / alpha2)); X a gamma variable of mean 1 whose coefficient of variation is the
between-fill sd the runs show (the 6-7 fills a cell of a config/reproduce.yaml run: 0.9-1.5% at
6.2 and 7.9 d, 4-42% at 2.07-3.45 d for f > 0; here 1.2%, 2% at 4.8 d, and 8-40% falling with D
and f, cv()), skewed as intermittent flow is (on the grid "dense-cv3": 3% everywhere); delta_r ~ N(0, 1%) the fill's own
offset, shared by all its (D, f) (the pairing the bootstrap keeps); the small orifices
(D < 3 d) at the lowest f > 0 lose a fill's rate with probability 0.15 (a run that clogged
before it flowed for min_flowing_time), and every D < 4.8 d clogs for good at f = 0 (no rate).
The cells' sigma (the fit weights) are what flowrate.nc gives: t(0.975, n - 1) s / sqrt(n) / 1.96
of the cell's fills with a rate (n >= 2), else a within-run half-width of 2 cv / 1.96.

The truth of every interval: C, alpha1, alpha2 and Dmin at each f > 0, the Dmin line's slope
and value at f = 0, claim 4's C(f_max) / C(f_min) - 1 (0) and the slopes of alpha1 (the
least-squares slope of the true alpha1 over the fitted f) and alpha2 (0). An interval that is
NaN (no draws fitted) counts as a miss. The procedures (PROCEDURES) pair fit weights with an
interval method, all on the same draws of each study:

- weights "cells": 1 / sigma of each cell from its own fills (what fits_table used before the
  noise model); "noise model": fits.noise_model_sigma, a power law of the between-fill sd in Q shared by
  all cells (what it uses now); "noise model, prior dof 4" pools each cell's own variance in;
- percentile: the 2.5-97.5% range of the refits ("before" = cells + percentile);
- t-scaled percentile: the percentile range's distances from the value times
  sqrt(n / (n - 1)) t(0.975, n - 1) / 1.96 ("after" = noise model + this, through
  intervals.t_scaled_percentile_interval; Hesterberg 2015, The American Statistician 69, 371:
  the bootstrap's narrowness bias, sqrt((n - 1) / n), and Student's t for the normal quantile;
  for a mean of normal values it is the t interval exactly);
- BCa: bias-corrected and accelerated percentiles (acceleration from the leave-one-fill-out
  jackknife; Efron and Tibshirani 1993, ch. 14);
- jackknife-t: value +- t(0.975, n - 1) times the jackknife standard error;
- bootstrap-t SE: value +- sqrt(n / (n - 1)) t(0.975, n - 1) sd(refits);
- symmetric t-scaled: the t-scaled percentiles' larger distance on both sides;
- basic t-scaled: the t-scaled distances swapped (the "basic" or reverse-percentile interval);
- BC t-scaled: bias-corrected percentiles (z0 from the share of refits below the value, no
  acceleration), their distances t-scaled.

Not among the procedures, so without figures in the result file: a studentized bootstrap
(each draw's t = (refit - value) / its fit-covariance standard error, the draw's own noise model
re-fitted), whose Dmin intervals on the 4-size grid came out wider and yet covered less (with 4
sizes and 3 parameters the covariance's standard error is too noisy a pivot), and the noise
model re-fitted in every draw, which moved no coverage beyond the sweep's scatter.

The sweep writes a JSON file (benchmarks/fit_coverage.json is the committed run: the sweep at
the top level, and with --section precise independent studies of the cases nearest 92%) and
prints a table: coverage per procedure and quantity (for the per-f quantities the lowest and highest over
the f > 0), the median width of "after" relative to "before", and the time.
"""
from __future__ import annotations

import argparse
import json
import math
import platform
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
from scipy import stats

from silostudy.reduce.fits import (PER_F, SCALARS, bootstrap_over_fills, eq1, lines,
                                   noise_model_sigma)
from silostudy.reduce.intervals import t_scaled_percentile_interval

d = 5.8e-3
C_TRUE, ALPHA2_TRUE, DMIN0, DMIN_SLOPE = 1900.0, 4e-3, 1.52 * d, -0.62 * d
FILL_OFFSET = 0.01
CLOG_PROBABILITY = 0.15
DESIGNS = {
    # config/reproduce.yaml's grid: 2.07, 2.93, 6.21, 7.93 d; f = 0, 0.3, 1 Hz
    "reproduce": ([2.07, 2.93, 6.21, 7.93], [0.0, 0.3, 1.0]),
    # a denser grid, the default study's f: 2.07-7.93 d, f = 0, 0.3, 0.6, 1 Hz
    "dense": ([2.07, 2.5, 2.93, 3.45, 4.83, 6.21, 7.93], [0.0, 0.3, 0.6, 1.0]),
    # the dense grid with a constant relative scatter of 3% (the findings tests' synthetic runs:
    # the absolute scatter grows with Q, so equal weights would swamp the small sizes)
    "dense-cv3": ([2.07, 2.5, 2.93, 3.45, 4.83, 6.21, 7.93], [0.0, 0.3, 0.6, 1.0]),
}


def cv(D_over_d: float, f: float, design: str = "dense") -> float:
    """The between-fill coefficient of variation of one run's Q at D / d and f > 0."""
    if design == "dense-cv3":
        return 0.03
    if D_over_d >= 6.0:
        return 0.012
    if D_over_d >= 4.5:
        return 0.02
    # 2.07 d: 40% at 0.3 Hz falling to 20% at 1 Hz; 3.45 d: 8% to 4%
    small = np.interp(D_over_d, [2.07, 2.5, 2.93, 3.45], [0.40, 0.26, 0.16, 0.08])
    return float(small * np.interp(f, [0.3, 1.0], [1.0, 0.5]))


def truth(design: str) -> dict:
    sizes, freqs = DESIGNS[design]
    f = np.array(freqs)
    dmin = DMIN0 + DMIN_SLOPE * f
    return {"D": np.array(sizes) * d, "f": f, "C": np.full(len(f), C_TRUE),
            "alpha1": np.exp(dmin / ALPHA2_TRUE), "alpha2": np.full(len(f), ALPHA2_TRUE),
            "Dmin": dmin, "Dmin_slope": DMIN_SLOPE, "Dmin_at_f0": DMIN0, "C_ratio": 0.0,
            "alpha2_slope": 0.0}


def synthetic_studies(design: str, fills: int, ensembles: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """(q_run (E, D, f, R), sigma (E, D, f)) of `ensembles` synthetic studies (module docstring)."""
    t = truth(design)
    D, f = t["D"], t["f"]
    q = np.stack([eq1(D, C_TRUE, a1, ALPHA2_TRUE) for a1 in t["alpha1"]], axis=1)   # (D, f)
    c = np.array([[cv(x / d, y if y > 0 else 0.3, design) for y in f] for x in D])
    shape = (ensembles, len(D), len(f), fills)
    k = 1.0 / c[None, :, :, None] ** 2                       # gamma of mean 1 and cv c
    x = rng.gamma(np.broadcast_to(k, shape), 1.0 / k)
    offset = 1.0 + rng.normal(0.0, FILL_OFFSET, (ensembles, 1, 1, fills))
    q_run = q[None, :, :, None] * x * offset
    small = D < 3.0 * d
    low = np.argmax(f > 0)
    lost = rng.uniform(size=(ensembles, int(small.sum()), fills)) < CLOG_PROBABILITY
    q_run[:, np.nonzero(small)[0], low, :] = np.where(lost, np.nan,
                                                      q_run[:, np.nonzero(small)[0], low, :])
    q_run[:, D < 4.8 * d, 0, :] = np.nan                      # clogged for good at f = 0
    n = np.isfinite(q_run).sum(axis=-1)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = np.nanmean(q_run, axis=-1)
        s = np.nanstd(q_run, axis=-1, ddof=1)
    tq = np.where(n >= 2, stats.t.ppf(0.975, np.maximum(n - 1, 1)), np.nan)
    half = np.where(n >= 2, tq * s / np.sqrt(np.maximum(n, 1)), 1.96 * 2 * c[None] * mean)
    return q_run, half / 1.96


def row_quantile(x, p):
    """The p[e]-quantile of each row x[e] (its finite values; linear interpolation, as
    np.percentile)."""
    srt = np.sort(x, axis=1)                                   # NaN last
    m = np.isfinite(x).sum(axis=1)
    pos = np.clip(p, 0.0, 1.0) * (m - 1)
    k = np.clip(np.floor(pos).astype(int), 0, np.maximum(m - 1, 0))
    k1 = np.minimum(k + 1, np.maximum(m - 1, 0))
    rows = np.arange(len(x))
    lo, hi = srt[rows, k], srt[rows, k1]
    return np.where(m > 0, lo + (pos - k) * (hi - lo), np.nan)


def intervals(method: str, value, boot, jack, n: int):
    """(low, high) of `method` from the point values (E, ...), the refits (E, B, ...) and the
    jackknife (E, n, ...)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        enough = np.isfinite(boot).sum(axis=1) >= 10
        k = math.sqrt(n / (n - 1)) * stats.t.ppf(0.975, n - 1)
        if method == "percentile":
            lo, hi = np.nanpercentile(boot, [2.5, 97.5], axis=1)
        elif method == "t-scaled percentile":
            lo, hi = np.nanpercentile(boot, [2.5, 97.5], axis=1)
            z = stats.norm.ppf(0.975)        # as intervals.t_scaled_percentile_interval
            lo = value - k / z * np.maximum(value - lo, 0.0)
            hi = value + k / z * np.maximum(hi - value, 0.0)
        elif method == "basic t-scaled":
            lo, hi = np.nanpercentile(boot, [2.5, 97.5], axis=1)
            z = stats.norm.ppf(0.975)
            lo, hi = (value - k / z * np.maximum(hi - value, 0.0),
                      value + k / z * np.maximum(value - lo, 0.0))
        elif method == "BC t-scaled":
            finite = np.isfinite(boot)
            below = np.sum((boot < value[:, None]) & finite, axis=1) / finite.sum(axis=1)
            z0 = stats.norm.ppf(np.clip(below, 1e-6, 1 - 1e-6))
            z = stats.norm.ppf(0.975)
            lo, hi = (row_quantile(boot, stats.norm.cdf(2 * z0 + zz)) for zz in (-z, z))
            lo = value - k / z * np.maximum(value - lo, 0.0)
            hi = value + k / z * np.maximum(hi - value, 0.0)
        elif method == "symmetric t-scaled":
            lo, hi = np.nanpercentile(boot, [2.5, 97.5], axis=1)
            half = k / stats.norm.ppf(0.975) * np.maximum(np.maximum(value - lo, hi - value), 0.0)
            lo, hi = value - half, value + half
        elif method == "bootstrap-t SE":
            half = k * np.nanstd(boot, axis=1, ddof=1)
            lo, hi = value - half, value + half
        elif method == "jackknife-t":
            jm = np.nanmean(jack, axis=1)
            se = np.sqrt((n - 1) / n * np.nansum((jack - jm[:, None]) ** 2, axis=1))
            half = stats.t.ppf(0.975, n - 1) * se
            lo, hi = value - half, value + half
            enough = np.isfinite(jack).all(axis=1)
        elif method == "BCa":
            finite = np.isfinite(boot)
            below = np.sum((boot < value[:, None]) & finite, axis=1) / finite.sum(axis=1)
            z0 = stats.norm.ppf(np.clip(below, 1e-6, 1 - 1e-6))
            jm = np.nanmean(jack, axis=1)
            dev = jm[:, None] - jack
            a = np.nansum(dev ** 3, axis=1) / (6.0 * np.nansum(dev ** 2, axis=1) ** 1.5)
            a = np.where(np.isfinite(a), a, 0.0)
            lo, hi = (row_quantile(boot, stats.norm.cdf(z0 + (z0 + z) / (1.0 - a * (z0 + z))))
                      for z in (stats.norm.ppf(0.025), stats.norm.ppf(0.975)))
        else:
            raise ValueError(method)
    bad = ~(enough & np.isfinite(value))
    return np.where(bad, np.nan, lo), np.where(bad, np.nan, hi)


#: what is compared: (fit weights, interval method); "cells": 1 / sigma of each cell from its
#: own fills (flowrate.nc's Q_ci95 / 1.96, what fits_table used before eb8758d); "noise
#: model": fits.noise_model_sigma (what it uses now)
WEIGHTS = {"noise model": {}, "noise model, prior dof 4": {"prior_dof": 4.0}}
PROCEDURES = {
    "before": ("cells", "percentile"),
    "cells, t-scaled": ("cells", "t-scaled percentile"),
    "noise model, percentile": ("noise model", "percentile"),
    "after": ("noise model", "t-scaled percentile"),
    "noise model, BCa": ("noise model", "BCa"),
    "noise model, jackknife-t": ("noise model", "jackknife-t"),
    "noise model, bootstrap-t SE": ("noise model", "bootstrap-t SE"),
    "noise model, symmetric t-scaled": ("noise model", "symmetric t-scaled"),
    "noise model, basic t-scaled": ("noise model", "basic t-scaled"),
    "noise model, BC t-scaled": ("noise model", "BC t-scaled"),
    "prior dof 4, t-scaled": ("noise model, prior dof 4", "t-scaled percentile"),
}
#: what main() runs unless told (the moderated weights cost a third pass: run them on request)
DEFAULT_PROCEDURES = tuple(p for p in PROCEDURES if p != "prior dof 4, t-scaled")


def library_interval(value, boot, n):
    """intervals.t_scaled_percentile_interval, row by row (what fits_table does)."""
    out = np.array([t_scaled_percentile_interval(b, v, n, min_fills=2) for v, b in zip(value, boot)])
    return out[:, 0], out[:, 1]


def sweep(design: str, fills: int, ensembles: int, draws: int, seed: int = 0,
          procedures=tuple(PROCEDURES), chunk: int = 250) -> dict:
    """Coverage of every procedure and quantity over `ensembles` studies of `fills` fills."""
    t = truth(design)
    freqs = t["f"]
    pos = freqs > 0
    rng = np.random.default_rng([seed, fills, len(freqs), len(t["D"])])
    hits = {p: {} for p in procedures}
    width = {p: {} for p in procedures}
    seconds = {}
    for start in range(0, ensembles, chunk):
        E = min(chunk, ensembles - start)
        q_run, cell_sigma = synthetic_studies(design, fills, E, rng)
        idx = rng.integers(0, fills, size=(E, draws, fills))      # the same draws for all
        for weights in sorted({PROCEDURES[p][0] for p in procedures}):
            t0 = time.perf_counter()
            sigma = cell_sigma if weights == "cells" else noise_model_sigma(
                q_run, **WEIGHTS.get(weights, {}))
            point, boot, jack, status = bootstrap_over_fills(t["D"], freqs, q_run, sigma, draws,
                                                             idx, jackknife=True)
            seconds[weights] = seconds.get(weights, 0.0) + time.perf_counter() - t0
            fitted = pos & (status == 0)
            a1_slope = lines(freqs, np.where(fitted, t["alpha1"], np.nan))[1]
            for name in PER_F + SCALARS:
                true = a1_slope if name == "alpha1_slope" else t[name]
                cols = [(f"{name}@{freqs[jf]:g}Hz", jf) for jf in np.nonzero(pos)[0]] \
                    if name in PER_F else [(name, None)]
                for key, jf in cols:
                    v, b, j = ((point[name], boot[name], jack[name]) if jf is None else
                               (point[name][:, jf], boot[name][:, :, jf], jack[name][:, :, jf]))
                    tr = true if jf is None else true[jf]
                    for p in procedures:
                        w, m = PROCEDURES[p]
                        if w != weights:
                            continue
                        lo, hi = (library_interval(v, b, fills) if p == "after"
                                  else intervals(m, v, b, j, fills))
                        hits[p].setdefault(key, []).extend((lo <= tr) & (tr <= hi))
                        width[p].setdefault(key, []).extend(hi - lo)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        rel = {p: {k: float(np.nanmedian(np.array(width[p][k]) / np.array(width["before"][k])))
                   for k in width[p]} for p in procedures} if "before" in procedures else {}
    return {"design": design, "sizes_over_d": DESIGNS[design][0], "frequencies": list(freqs),
            "fills": fills, "ensembles": ensembles, "draws": draws, "seed": seed,
            "seconds_per_ensemble": {w: round(x / ensembles, 4) for w, x in seconds.items()},
            "coverage": {p: {k: float(np.mean(v)) for k, v in hits[p].items()}
                         for p in procedures},
            "no_interval": {p: {k: float(np.mean(~np.isfinite(width[p][k]))) for k in width[p]}
                            for p in procedures},
            "median_width_vs_before": rel}


def table(results: list[dict], procedures=tuple(PROCEDURES)) -> str:
    """A markdown table: per design, fills and quantity, the coverage (%) of each procedure (the
    lowest-highest over the f > 0 for the per-f quantities) and the after / before width."""
    rows = []
    for r in results:
        groups = {}
        for key in r["coverage"][procedures[0]]:
            groups.setdefault(key.split("@")[0], []).append(key)
        for name, keys in groups.items():
            cells = []
            for p in procedures:
                c = [100 * r["coverage"][p][k] for k in keys]
                cells.append(f"{min(c):.1f}" if len(c) == 1 else f"{min(c):.1f}-{max(c):.1f}")
            w = [r["median_width_vs_before"].get("after", {}).get(k, np.nan) for k in keys]
            rows.append(f"| {r['design']} | {r['fills']} | {name} | " + " | ".join(cells)
                        + f" | {np.nanmedian(w):.2f} |")
    head = "| design | fills | quantity | " + " | ".join(procedures) + " | width after / before |"
    return "\n".join([head, "|" + "---|" * (len(procedures) + 4)] + rows)


#: over-covers (up to 99.2% with 6-10 fills, above 98% on the 7-size grid of the measured
#: scatter): alpha1 = exp(Dmin / alpha2) has a heavy upper tail, which the percentiles
#: stretch; conservative, so shown apart
CONSERVATIVE = ("alpha1_slope",)


def pooled(result: dict, design: str, fills: int, key: str, procedure: str = "after"):
    """(coverage, studies) of `key` over every run of (design, fills) in a result file, the
    sweep's and the independent checks' ("precise"), weighted by their studies."""
    runs = [r for r in result["results"] + result.get("precise", {}).get("results", [])
            if r["design"] == design and r["fills"] == fills and key in r["coverage"].get(
                procedure, {})]
    n = sum(r["ensembles"] for r in runs)
    return sum(r["coverage"][procedure][key] * r["ensembles"] for r in runs) / n, n


def _provenance(section: dict) -> str:
    """'Run <start> to <end> UTC on commit <c>: `<command>`; ...' of a result file's section."""
    commands = section.get("commands", [section["command"]] if "command" in section else [])
    dirty = " (with uncommitted changes)" if section.get("dirty") else ""
    return (f"Run {section.get('started', '?')} to {section.get('finished', '?')}, commit "
            f"{section.get('commit', '?')}{dirty}: " + "; ".join(f"`{c}`" for c in commands) + ".")


def summary_markdown(result: dict) -> str:
    """The docs' table of a result file: per number of fills, the range of coverage (%) over
    the grids and quantities of the earlier method ("before") and of the code's ("after"),
    the latter apart for the line and trends (SCALARS), the per-f parameters (PER_F) and
    claim 4's alpha1 slope (CONSERVATIVE), and which intervals the code gives."""
    from silostudy.reduce.intervals import MIN_BOOTSTRAP_FILLS, MIN_PER_F_FILLS

    def span(rows, procedure, keep):
        c = [100 * v for r in rows for k, v in r["coverage"][procedure].items()
             if keep(k.split("@")[0])]
        return f"{min(c):.1f}-{max(c):.1f}" if c else "-"

    lines = ["| fills | earlier: bare percentiles, each cell's own weights | now: the Dmin line, "
             "Dmin(0), C ratio, alpha2 slope | now: C, alpha1, alpha2, Dmin per f | now: claim "
             "4's alpha1 slope | intervals given |", "|---|---|---|---|---|---|"]
    for n in sorted({r["fills"] for r in result["results"]}):
        rows = [r for r in result["results"] if r["fills"] == n]
        given = ("all" if n >= MIN_PER_F_FILLS else "the line and trends"
                 if n >= MIN_BOOTSTRAP_FILLS else "none")
        lines.append(f"| {n} | {span(rows, 'before', lambda k: True)} | "
                     f"{span(rows, 'after', lambda k: k in SCALARS and k not in CONSERVATIVE)} | "
                     f"{span(rows, 'after', lambda k: k in PER_F)} | "
                     f"{span(rows, 'after', lambda k: k in CONSERVATIVE)} | {given} |")
    checks = []
    precise = result.get("precise", {})
    for r in precise.get("results", []):
        lowest = min((k for k in r["coverage"]["after"] if not k.startswith(CONSERVATIVE)),
                     key=lambda k: r["coverage"]["after"][k])
        c, n = pooled(result, r["design"], r["fills"], lowest)
        own = r["coverage"]["after"][lowest]
        checks.append(f"{lowest} on {r['design']} with {r['fills']} fills {100 * own:.1f}% "
                      f"(+-{196 * math.sqrt(own * (1 - own) / r['ensembles']):.1f}; pooled "
                      f"with the sweep {100 * c:.1f}% +-{196 * math.sqrt(c * (1 - c) / n):.1f})")
    if checks:
        sizes = sorted({r["ensembles"] for r in precise["results"]})
        seeds = sorted({r.get("seed", 0) for r in precise["results"]})
        lines += ["", f"Independent studies of the cases nearest 92% ({'/'.join(map(str, sizes))} "
                  f"each, seed {'/'.join(map(str, seeds))}), the lowest coverage of each: "
                  + "; ".join(checks) + f". {_provenance(precise)}"]

    grids = sorted({r["design"] for r in result["results"]})
    ens = sorted({r["ensembles"] for r in result["results"]})
    lines += ["", f"Grids {', '.join(grids)}; {'/'.join(map(str, ens))} synthetic studies "
              f"per grid and number of fills, {result['results'][0]['draws']} draws. "
              f"{_provenance(result)}"]
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ensembles", type=int, default=3000)
    ap.add_argument("--draws", type=int, default=400)
    ap.add_argument("--fills", type=int, nargs="+", default=[3, 4, 6, 8, 10])
    ap.add_argument("--design", nargs="+", default=list(DESIGNS))
    ap.add_argument("--procedures", nargs="+", default=list(DEFAULT_PROCEDURES))
    ap.add_argument("--seed", type=int, default=0,
                    help="the synthetic studies' seed (another seed: independent studies)")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--section", default="results", choices=["results", "precise"],
                    help="the part of --out this run writes: the sweep, or independent "
                         "studies of chosen cases (another --seed) that pin them down")
    ap.add_argument("--summary-of", type=Path, metavar="JSON",
                    help="print the docs' summary table of a result file and stop")
    args = ap.parse_args()
    if args.summary_of:
        print(summary_markdown(json.loads(args.summary_of.read_text())))
        return
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    # uncommitted changes to anything but the result file itself
    exclude = [f":(exclude){args.out}"] if args.out else []
    dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                 "."] + exclude, capture_output=True, text=True).stdout.strip())
    command = " ".join(["python", "benchmarks/fit_coverage.py"] + sys.argv[1:])
    # the file's sections: "results" (the sweep, at the top level) and "precise" (independent
    # studies of chosen cases); a run writes its own section and keeps the others
    whole = json.loads(args.out.read_text()) if args.out and args.out.exists() else {}
    done = whole if args.section == "results" else whole.get(args.section, {})
    # a stopped sweep resumes: the (design, fills) already in the section are kept, not rerun
    results = [r for r in done.get("results", [])
               if r["ensembles"] == args.ensembles and r["draws"] == args.draws
               and r.get("seed", 0) == args.seed and set(args.procedures) <= set(r["coverage"])]
    kept = [r for r in done.get("results", []) if r not in results]
    commands = [c for c in done.get("commands", [done["command"]] if "command" in done else [])
                if c != command] + [command]
    started = done.get("started", time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()))
    for design in args.design:
        for fills in args.fills:
            if any(r["design"] == design and r["fills"] == fills for r in results):
                continue
            r = sweep(design, fills, args.ensembles, args.draws, seed=args.seed,
                      procedures=tuple(args.procedures))
            print(f"{design}, {fills} fills: {r['seconds_per_ensemble']} s an ensemble", flush=True)
            results.append(r)
            if args.out:      # after every (design, fills), atomically
                section = {**{k: v for k, v in done.items() if k != "command"},
                           "commit": commit, "dirty": dirty,
                           "machine": platform.processor() or platform.machine(),
                           "started": started,
                           "finished": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                           "commands": commands, "results": kept + results}
                out = section if args.section == "results" else {**whole, args.section: section}
                tmp = args.out.with_suffix(".tmp")
                tmp.write_text(json.dumps(out, indent=1) + "\n")
                tmp.replace(args.out)
    print(table(results, tuple(args.procedures)))


if __name__ == "__main__":
    main()
