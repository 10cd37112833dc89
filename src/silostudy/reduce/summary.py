"""A study's results as markdown (tables/summary.md): what docs/results/default.md shows of the default study.

`summary_markdown(flow, fits, findings)` takes flowrate.nc, fits.nc and findings.nc and returns
three tables, every number with its 95% interval: Q over (D, f) (and the (D, f) that clog for good
in most fills, which have no Q: the findings' rule); the Eq. (1) fit per f with the Dmin(f) line;
the paper's claims with their statistic, interval and verdict. A line above them names the commit
and the fills that made them. `silostudy splice docs/results/default.md --block default --from
results/default/tables/summary.md` puts it into that page, so that its numbers are
the ones `make figures` wrote.
"""
from __future__ import annotations

import numpy as np
import xarray as xr

from .findings import CLOG_MAJORITY, PAPER_DMIN0
from .fits import per_f_fills_short
from .intervals import bounds_resolution


def significant_text(value: float, low: float, high: float, scale: float = 1.0,
                     digits: int = 3) -> str:
    """'v [lo, hi]' to `digits` significant figures, scaled ('-' without a value,
    'v (no interval)' without bounds)."""
    if not np.isfinite(value):
        return "-"
    v = f"{scale * value:.{digits}g}"
    if not (np.isfinite(low) and np.isfinite(high)):
        return f"{v} (no interval)"
    return f"{v} [{scale * low:.{digits}g}, {scale * high:.{digits}g}]"


def cell_text(value) -> str:
    """A table cell's text, its pipes escaped (<P_z>'s |P_z| would split the cell)."""
    return str(value).replace("|", "\\|")


def _q_cell(c: xr.Dataset) -> str:
    """Q +- its half-width in g/s; '-' with the share of fills that clogged for good, where most
    did."""
    frac = float(c.clogged_fraction)
    runs = int(c.n_runs) if np.isfinite(float(c.n_runs)) else 0
    if frac > CLOG_MAJORITY or not np.isfinite(float(c.Q)):
        stuck = int(round(frac * runs)) if np.isfinite(frac) else 0
        return f"- (clogged for good in {stuck} of {runs})" if stuck else "-"
    q, h = 1e3 * float(c.Q), 1e3 * float(c.Q_ci95)
    return f"{q:.1f} +- {h:.1f}" if np.isfinite(h) else f"{q:.1f} (no interval)"


def flow_markdown(flow: xr.Dataset) -> list[str]:
    """Q (g/s) over (D, f), rows D, columns f."""
    d = float(flow.attrs["grain_diameter"])
    lines = ["| D \\ f | " + " | ".join(f"{f:g} Hz" for f in flow.f.values) + " |",
             "|---" * (flow.sizes["f"] + 1) + "|"]
    for D in flow.D.values:
        cells = [_q_cell(flow.sel(D=D, f=f)) for f in flow.f.values]
        lines.append(f"| {D * 1e3:g} mm ({D / d:.2f} d) | " + " | ".join(cells) + " |")
    methods = sorted({str(m) for m in np.ravel(flow.Q_method.values) if str(m) != "none"})
    fills = sorted({int(n) for n in np.ravel(flow.n_runs.values) if np.isfinite(n)})
    lines += ["", f"Q in g/s, 95% intervals ({', '.join(methods) or 'none'}; fills per (D, f): "
              f"{', '.join(map(str, fills))}); '-': no flow rate (clogged for good in most "
              "fills). A within-run interval covers that fill's runs only, not the spread "
              "between fills."]
    return lines


def fits_markdown(fits: xr.Dataset, d: float) -> list[str]:
    """Eq. (1) per f (C, alpha1, alpha2, Dmin), then the straight line through Dmin(f)."""
    lines = ["| f (Hz) | C (kg s^-1 m^-5/2) | alpha1 | alpha2 (mm) | Dmin / d | fit |",
             "|---|---|---|---|---|---|"]
    for f in fits.f.values:
        r = fits.sel(f=f)

        def cell(name, scale=1.0):
            lo, hi = (float(x) for x in r[f"{name}_interval"].values)
            return significant_text(float(r[name]), lo, hi, scale)

        lines.append(f"| {f:g} | {cell('C')} | {cell('alpha1')} | {cell('alpha2', 1e3)} | "
                     f"{cell('Dmin', 1 / d)} | {r.fit_status.values} |")
    slope = float(fits.Dmin_slope)
    lo, hi = (float(x) for x in fits.Dmin_slope_interval.values)
    verdict = bounds_resolution(lo, hi)   # (a bootstrap's interval is not even about the value)
    lo0, hi0 = (float(x) for x in fits.Dmin_at_f0_interval.values)
    method = fits.attrs.get("interval_method", "")
    short = per_f_fills_short(fits)
    need = (f" The per-f intervals need {short[0]} fills ({short[1]} here), the line's "
            f"{fits.attrs.get('interval_min_fills_line')}: fewer under-cover "
            f"(benchmarks/fit_coverage.json)." if short else "")
    d0 = significant_text(float(fits.Dmin_at_f0), lo0, hi0, 1 / d)
    lines += ["", f"Intervals: 95%, {method}.{need} Dmin(f) line over the fitted f > 0: slope "
              f"{significant_text(slope, lo, hi, 1 / d)} d/Hz ({verdict}); Dmin(0) = {d0} d "
              f"(the paper: {PAPER_DMIN0} d)."]
    return lines


def findings_markdown(findings: xr.Dataset) -> list[str]:
    """One row a claim: statistic, value [95% interval], fills, verdict."""
    lines = ["| claim | statistic | value [95%] | fills | verdict |", "|---|---|---|---|---|"]
    for k in range(findings.sizes["claim"]):
        r = findings.isel(claim=k)
        flag = " (rests on a run beyond the accuracy limit)" if int(r.beyond_accuracy) else ""
        value = significant_text(float(r.value), float(r.ci95_low), float(r.ci95_high))
        lines.append(f"| {int(r.claim)}. {cell_text(r.claim_text.values)} | "
                     f"{cell_text(r.statistic.values)} | {value} ({cell_text(r.interval_method.values)}) "
                     f"| {int(r.n_fills)} | {r.verdict.values}{flag} |")
    return lines


def summary_markdown(flow: xr.Dataset, fits: xr.Dataset, findings: xr.Dataset) -> str:
    """tables/summary.md: the provenance line, then the flow-rate, fit and claim tables."""
    d = float(flow.attrs["grain_diameter"])
    commit = str(flow.attrs.get("git_commit", "unknown"))[:7]
    dirty = " (with uncommitted changes)" if int(flow.attrs.get("git_dirty", 0)) else ""
    regime = flow.attrs.get("regime_accuracy", "")
    lines = [f"Study `{flow.attrs.get('study', '')}` at commit {commit}{dirty}, "
             f"{findings.attrs.get('replicates', '?')} fill(s) a (D, f); runs {regime}.", ""]
    lines += flow_markdown(flow) + [""] + fits_markdown(fits, d) + [""]
    lines += findings_markdown(findings)
    return "\n".join(lines) + "\n"
